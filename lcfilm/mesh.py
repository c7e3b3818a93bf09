"""gmsh meshes of thin films: a planar shape extruded through the thickness.

The film is meshed in thickness-fraction coordinates (z from 0 to 1, one
gmsh volume per ply, so no cell straddles a ply boundary) and then mapped to
z = ζ h(x, y), which gives thickness tapers without remeshing. Meshes are
cached on disk by a hash of everything that defines them.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mpi4py import MPI

from . import _compat
from .scene import Geometry

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class MeshSpec:
    """Everything that defines a film mesh in thickness-fraction coordinates."""

    geometry: Geometry
    ply_fractions: tuple[float, ...]
    size: float  # in-plane cell size, mm
    cells_per_ply: tuple[int, ...]
    cell: str = "hexahedron"  # hexahedron | tetrahedron
    size_across: float | None = None  # rectangles: cell size across the width (default: size)

    def __post_init__(self):
        if self.size_across is not None and self.size_across <= 0:
            raise ValueError(f"model.size_across: expected a positive cell size, got {self.size_across}")
        if self.size <= 0:
            raise ValueError(f"model.size: expected a positive in-plane cell size, got {self.size}")
        if len(self.cells_per_ply) != len(self.ply_fractions):
            raise ValueError("cells_per_ply: expected one count per ply")
        if any(n < 1 for n in self.cells_per_ply):
            raise ValueError(f"model.cells_through_thickness: expected >= 1, got {self.cells_per_ply}")
        if self.cell not in ("hexahedron", "tetrahedron"):
            raise ValueError(f"model.cell: expected 'hexahedron' or 'tetrahedron', got {self.cell!r}")

    def key(self) -> str:
        payload = json.dumps(
            {
                "outline": self.geometry.mesh_key(),
                "plies": [round(f, 12) for f in self.ply_fractions],
                "size": self.size,
                "cells": list(self.cells_per_ply),
                "cell": self.cell,
                "across": self.size_across,
                "version": 2,
            },
            sort_keys=True,
        )
        return hashlib.sha1(payload.encode()).hexdigest()[:16]


@dataclass
class FilmMesh:
    mesh: object  # dolfinx.mesh.Mesh
    ply_tags: object  # dolfinx MeshTags: cell → ply index + 1
    spec: MeshSpec


def cache_dir() -> Path:
    root = os.environ.get("LCFILM_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "lcfilm"
    )
    path = Path(root) / "meshes"
    path.mkdir(parents=True, exist_ok=True)
    return path


def _add_outline(gmsh, geometry: Geometry, size: float) -> int:
    """Add the planar outline at z = 0 to gmsh's OCC kernel; return its surface tag."""
    occ = gmsh.model.occ
    shape = geometry.shape
    if shape == "rectangle":
        surface = occ.addRectangle(0.0, -geometry.width / 2, 0.0, geometry.length, geometry.width)
    elif shape == "disk":
        surface = occ.addDisk(0.0, 0.0, 0.0, geometry.radius, geometry.radius)
    elif shape == "sector":
        angle = math.radians(geometry.angle)
        origin = occ.addPoint(0.0, 0.0, 0.0)
        first = occ.addPoint(geometry.radius, 0.0, 0.0)
        last = occ.addPoint(geometry.radius * math.cos(angle), geometry.radius * math.sin(angle), 0.0)
        arc = occ.addCircleArc(first, origin, last)
        loop = occ.addCurveLoop([occ.addLine(origin, first), arc, occ.addLine(last, origin)])
        surface = occ.addPlaneSurface([loop])
    elif shape == "polygon":
        points = [occ.addPoint(x, y, 0.0) for x, y in geometry.vertices]
        lines = [occ.addLine(points[i], points[(i + 1) % len(points)]) for i in range(len(points))]
        surface = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    else:  # validated in Geometry
        raise ValueError(f"geometry.shape: unknown shape {shape!r}")
    occ.synchronize()
    return surface


def _mesh_planar(gmsh, geometry: Geometry, surface: int, size: float, size_across: float, quads: bool) -> None:
    """Settings for the 2D mesh: structured quads on rectangles, all-quad elsewhere."""
    if geometry.shape == "rectangle" and quads:
        nx = max(1, math.ceil(geometry.length / size - 1e-9))
        ny = max(1, math.ceil(geometry.width / size_across - 1e-9))
        for _, curve in gmsh.model.getBoundary([(2, surface)], oriented=False):
            xmin, ymin, _, xmax, ymax, _ = gmsh.model.getBoundingBox(1, curve)
            along_x = (xmax - xmin) > (ymax - ymin)
            gmsh.model.mesh.setTransfiniteCurve(curve, (nx if along_x else ny) + 1)
        gmsh.model.mesh.setTransfiniteSurface(surface)
        gmsh.model.mesh.setRecombine(2, surface)
        return
    if quads:
        # Subdivision splits every element into quads of half the size.
        gmsh.option.setNumber("Mesh.MeshSizeMax", 2.0 * size)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 1.0 * size)
        gmsh.option.setNumber("Mesh.Algorithm", 8)
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)
        gmsh.model.mesh.setRecombine(2, surface)
    else:
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.5 * size)


def _build_msh(spec: MeshSpec, filename: str) -> None:
    import gmsh

    # gmsh's signal handler would swallow Ctrl-C from the solver afterwards.
    gmsh.initialize(interruptible=False) if _gmsh_takes_interruptible(gmsh) else gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(f"lcfilm-{spec.key()}")
        quads = spec.cell == "hexahedron"
        surface = _add_outline(gmsh, spec.geometry, spec.size)
        _mesh_planar(gmsh, spec.geometry, surface, spec.size, spec.size_across or spec.size, quads)
        base = [(2, surface)]
        volumes = []
        for fraction, cells in zip(spec.ply_fractions, spec.cells_per_ply):
            out = gmsh.model.occ.extrude(base, 0, 0, fraction, numElements=[cells], recombine=quads)
            gmsh.model.occ.synchronize()
            top = [e for e in out if e[0] == 2][0]
            volume = [e for e in out if e[0] == 3][0]
            volumes.append(volume[1])
            base = [top]
        gmsh.model.occ.synchronize()
        for index, volume in enumerate(volumes):
            gmsh.model.addPhysicalGroup(3, [volume], index + 1)
        gmsh.model.mesh.generate(3)
        gmsh.write(filename)
        gmsh.model.remove()
    finally:
        gmsh.finalize()


def _gmsh_takes_interruptible(gmsh) -> bool:
    import inspect

    try:
        return "interruptible" in inspect.signature(gmsh.initialize).parameters
    except (TypeError, ValueError):
        return False


def build_mesh(spec: MeshSpec, comm: MPI.Comm = MPI.COMM_WORLD) -> FilmMesh:
    """Build (or load from the cache) the film mesh and map it to the physical thickness."""
    path = cache_dir() / f"{spec.key()}.msh"
    if comm.rank == 0 and not path.exists():
        logger.info("meshing %s (size %.3g mm, plies %s)", spec.geometry.shape, spec.size, spec.cells_per_ply)
        fd, tmp = tempfile.mkstemp(suffix=".msh", dir=path.parent)
        os.close(fd)
        try:
            _build_msh(spec, tmp)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    comm.barrier()
    mesh, cell_tags, _ = _compat.read_msh(str(path), comm, 0, gdim=3)
    apply_thickness(mesh, spec.geometry)
    return FilmMesh(mesh=mesh, ply_tags=cell_tags, spec=spec)


def apply_thickness(mesh, geometry: Geometry) -> None:
    """Map the reference z ∈ [0, 1] (thickness fraction) to z = ζ h(x, y)."""
    x = mesh.geometry.x
    x[:, 2] = x[:, 2] * geometry.thickness.evaluate(x[:, 0], x[:, 1])


def mesh_size_estimate(spec: MeshSpec) -> dict:
    """Rough counts for `lcfilm check` without meshing."""
    area = spec.geometry.area()
    cells_2d = area / spec.size**2
    layers = sum(spec.cells_per_ply)
    return {"cells": int(round(cells_2d * layers * (6 if spec.cell == "tetrahedron" else 1)))}


def ply_index_per_cell(film: FilmMesh) -> np.ndarray:
    """Ply index (0-based) of every local cell, ghosts included."""
    mesh = film.mesh
    tdim = mesh.topology.dim
    imap = mesh.topology.index_map(tdim)
    n = imap.size_local + imap.num_ghosts
    plies = np.full(n, -1, dtype=np.int32)
    plies[film.ply_tags.indices] = film.ply_tags.values - 1
    if np.any(plies[: imap.size_local] < 0):
        raise RuntimeError("mesh: some cells carry no ply tag")
    return plies
