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
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mpi4py import MPI

from .. import _compat
from ..parallel import on_rank_zero
from ..scene import Geometry, SceneError
from ..scene.geometry import without_collinear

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
    # Ply fractions that vary with the local thickness: h (N,) → fractions (plies, N). The mesh is built
    # with ``ply_fractions`` and each ply's nodes are then mapped to its local share.
    local_fractions: Callable | None = None
    # "3d": the whole film; "half": the part y >= 0 of a film mirror-symmetric about y = 0; "section":
    # the x–z section of a rectangle or a polygon symmetric about y = 0 (quadrilaterals in (x, z)).
    model: str = "3d"

    def __post_init__(self):
        if self.model not in ("3d", "half", "section", "shell"):
            raise ValueError(f"model.kind: expected '3d', 'half', 'section' or 'shell', got {self.model!r}")
        if self.model == "section" and self.geometry.shape not in ("rectangle", "polygon", "ring"):
            raise ValueError("model.kind = 'section': expected a rectangle, a polygon or a ring")
        if self.size_across is not None and self.size_across <= 0:
            raise ValueError(f"model.size_across: expected a positive cell size, got {self.size_across}")
        if self.size <= 0:
            raise ValueError(f"model.size: expected a positive in-plane cell size, got {self.size}")
        if self.model == "shell":  # the outline's triangles alone: the plies are in the shell's integrals
            if self.cell != "triangle":
                raise ValueError(f"model.kind = 'shell': expected triangles, got {self.cell!r}")
            return
        if len(self.cells_per_ply) != len(self.ply_fractions):
            raise ValueError("cells_per_ply: expected one count per ply")
        if any(n < 1 for n in self.cells_per_ply):
            raise ValueError(f"model.cells_through_thickness: expected >= 1, got {self.cells_per_ply}")
        if self.cell not in ("hexahedron", "tetrahedron"):
            raise ValueError(f"model.cell: expected 'hexahedron' or 'tetrahedron', got {self.cell!r}")

    def key(self) -> str:
        """Hash of what the cached planar mesh depends on (not the plies or the thickness)."""
        payload = json.dumps({"outline": self.geometry.mesh_key(), "size": self.size, "across": self.size_across,
                              "cell": self.cell, "model": self.model, "version": 9}, sort_keys=True)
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


def _add_outline(gmsh, geometry: Geometry, half: bool = False, centerline_nodes: bool = False) -> int:
    """Add the planar outline at z = 0 to gmsh's OCC kernel (its part y >= 0 when ``half``); return its
    surface tag. ``centerline_nodes``: the curved outlines' arcs split where the default centerline ends (a
    disk's circle as four arcs, through (±R, 0); a sector's arc at its middle angle), so that those ends are
    nodes: on triangles an arc's chords may otherwise cut the end off the mesh (an odd number of them round
    a disk)."""
    occ = gmsh.model.occ
    shape = geometry.shape
    if shape == "rectangle":
        width = geometry.width / 2 if half else geometry.width
        surface = occ.addRectangle(0.0, 0.0 if half else -width / 2, 0.0, geometry.length, width)
        half = False  # already cut
    elif shape == "disk" and centerline_nodes and not half:
        origin = occ.addPoint(0.0, 0.0, 0.0)
        r = geometry.radius  # quarter arcs: a half circle's ends and centre are collinear, no plane for OCC
        ends = [occ.addPoint(x, y, 0.0) for x, y in ((r, 0.0), (0.0, r), (-r, 0.0), (0.0, -r))]
        arcs = [occ.addCircleArc(ends[i], origin, ends[(i + 1) % 4]) for i in range(4)]
        surface = occ.addPlaneSurface([occ.addCurveLoop(arcs)])
        occ.remove([(0, origin)])
    elif shape == "disk":
        surface = occ.addDisk(0.0, 0.0, 0.0, geometry.radius, geometry.radius)
    elif shape == "sector":
        angle = math.radians(geometry.angle)
        origin = occ.addPoint(0.0, 0.0, 0.0)
        first = occ.addPoint(geometry.radius, 0.0, 0.0)
        last = occ.addPoint(geometry.radius * math.cos(angle), geometry.radius * math.sin(angle), 0.0)
        arcs = [occ.addCircleArc(first, origin, last)]
        if centerline_nodes:
            middle = occ.addPoint(geometry.radius * math.cos(angle / 2), geometry.radius * math.sin(angle / 2), 0.0)
            arcs = [occ.addCircleArc(first, origin, middle), occ.addCircleArc(middle, origin, last)]
        loop = occ.addCurveLoop([occ.addLine(origin, first), *arcs, occ.addLine(last, origin)])
        surface = occ.addPlaneSurface([loop])
    elif shape == "polygon":
        # Vertices on a straight run between their neighbours add nothing but tiny edges that gmsh must honour.
        points = [occ.addPoint(x, y, 0.0) for x, y in without_collinear(geometry.vertices)]
        lines = [occ.addLine(points[i], points[(i + 1) % len(points)]) for i in range(len(points))]
        surface = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    else:  # validated in Geometry
        raise ValueError(f"geometry.shape: unknown shape {shape!r}")
    if half:
        span = 4.0 * max(geometry.radius, *(abs(c) for v in geometry.vertices for c in v), 1.0)
        box = occ.addRectangle(-span, 0.0, 0.0, 2.0 * span, span)
        pieces, _ = occ.intersect([(2, surface)], [(2, box)])
        surface = pieces[0][1]
    occ.synchronize()
    return surface


def _mesh_planar(gmsh, geometry: Geometry, surface: int, size: float, size_across: float, quads: bool,
                 width: float, structured: bool = False) -> None:
    """Settings for the 2D mesh: structured quads on rectangles (``width`` across: the half's is half),
    all-quad elsewhere; triangles, structured on a rectangle with ``structured`` (the shell's strips)."""
    if geometry.shape == "rectangle" and (quads or structured):
        nx = max(1, math.ceil(geometry.length / size - 1e-9))
        ny = max(1, math.ceil(width / size_across - 1e-9))
        for _, curve in gmsh.model.getBoundary([(2, surface)], oriented=False):
            xmin, ymin, _, xmax, ymax, _ = gmsh.model.getBoundingBox(1, curve)
            along_x = (xmax - xmin) > (ymax - ymin)
            gmsh.model.mesh.setTransfiniteCurve(curve, (nx if along_x else ny) + 1)
        gmsh.model.mesh.setTransfiniteSurface(surface)
        if quads:
            gmsh.model.mesh.setRecombine(2, surface)
        return
    if quads:
        # Recombination, then subdivision (quads into four, leftover triangles into three): elements of
        # 2 × size give quads whose edges average 0.8–0.9 × size (at most ~1.4 ×), about 2 per size².
        # (Algorithm 8, frontal-quad, crashes gmsh 4.8 here.)
        gmsh.option.setNumber("Mesh.MeshSizeMax", 2.0 * size)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 2.0 * size)
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)
        gmsh.model.mesh.setRecombine(2, surface)
    else:
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.5 * size)


def _planar_mesh(spec: MeshSpec) -> tuple[np.ndarray, np.ndarray]:
    """gmsh 2D mesh of the outline: (points (n, 2), cells (m, 4 quads | 3 triangles), CCW)."""
    import gmsh

    # gmsh's signal handler would swallow Ctrl-C from the solver afterwards.
    gmsh.initialize(interruptible=False) if _gmsh_takes_interruptible(gmsh) else gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(f"lcfilm-{spec.key()}")
        quads = spec.cell == "hexahedron"
        try:
            surface = _add_outline(gmsh, spec.geometry, half=spec.model == "half",
                                   centerline_nodes=spec.model == "shell")
            width = spec.geometry.width / (2 if spec.model == "half" else 1)
            _mesh_planar(gmsh, spec.geometry, surface, spec.size, spec.size_across or spec.size, quads, width,
                         structured=spec.model == "shell" and spec.size_across is not None)
            gmsh.model.mesh.generate(2)
        except Exception as error:  # gmsh raises plain Exceptions with its own message
            key = "geometry.vertices" if spec.geometry.shape == "polygon" else "geometry"
            raise SceneError(key, f"gmsh could not mesh the {spec.geometry.shape} outline at cell size "
                             f"{spec.size:.3g} mm ({error}): expected an outline without slivers or edges far "
                             "shorter than the cell size (model.size)") from None
        tags, coords, _ = gmsh.model.mesh.getNodes()
        points = coords.reshape(-1, 3)[:, :2]
        order = np.argsort(tags)
        index = np.empty(int(tags.max()) + 1, dtype=np.int64)
        index[tags[order]] = np.arange(len(tags))
        element_type = 3 if quads else 2
        _, element_nodes = gmsh.model.mesh.getElementsByType(element_type, surface)
        cells = index[element_nodes.astype(np.int64)].reshape(-1, 4 if quads else 3)
        others = [t for t in gmsh.model.mesh.getElementTypes(2) if t != element_type]
        if others:
            raise RuntimeError(f"mesh: gmsh left elements of types {others} in the {spec.geometry.shape} mesh")
        gmsh.model.remove()
    finally:
        gmsh.finalize()
    # Counter-clockwise cells (positive area), so extruded cells have positive volume.
    p = points[cells]
    area = np.sum(p[:, :, 0] * np.roll(p[:, :, 1], -1, axis=1) - np.roll(p[:, :, 0], -1, axis=1) * p[:, :, 1], axis=1)
    cells[area < 0] = cells[area < 0][:, ::-1]
    used = np.unique(cells)
    renumber = np.full(len(points), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    return points[used], renumber[cells]


def _gmsh_takes_interruptible(gmsh) -> bool:
    import inspect

    try:
        return "interruptible" in inspect.signature(gmsh.initialize).parameters
    except (TypeError, ValueError):
        return False


def layer_fractions(spec: MeshSpec) -> np.ndarray:
    """Node-layer heights in thickness-fraction coordinates, ply boundaries included."""
    levels = [0.0]
    for fraction, cells in zip(spec.ply_fractions, spec.cells_per_ply):
        start = levels[-1]
        levels.extend(start + fraction * (k + 1) / cells for k in range(cells))
    levels[-1] = 1.0
    return np.array(levels)


def extrude(points: np.ndarray, cells: np.ndarray, levels: np.ndarray, cell: str) -> tuple[np.ndarray, np.ndarray]:
    """Structured extrusion of a 2D mesh through the layers ``levels`` (dolfinx vertex ordering)."""
    n = len(points)
    x = np.vstack([np.column_stack([points, np.full(n, z)]) for z in levels])
    volumes = []
    for k in range(len(levels) - 1):
        lo, hi = cells + k * n, cells + (k + 1) * n
        if cell == "hexahedron":
            # dolfinx hexahedron: tensor-product order; CCW quad (a, b, c, d) → (a, b, d, c).
            volumes.append(np.column_stack([lo[:, [0, 1, 3, 2]], hi[:, [0, 1, 3, 2]]]))
        else:
            # Prism → 3 tetrahedra. On each side face the diagonal joins the bottom of the lower-numbered
            # vertex to the top of the higher one, so neighbouring prisms split their shared face alike.
            order = np.sort(cells, axis=1)
            p0, q0, r0 = (order[:, i] + k * n for i in range(3))
            p1, q1, r1 = (order[:, i] + (k + 1) * n for i in range(3))
            volumes.append(np.vstack([np.column_stack(t) for t in ((p0, q0, r0, r1), (p0, q0, q1, r1),
                                                                   (p0, p1, q1, r1))]))
    return x, np.vstack(volumes)


def build_mesh(spec: MeshSpec, comm: MPI.Comm = MPI.COMM_WORLD) -> FilmMesh:
    """Build (or load the cached planar mesh of) the film and map it to the physical thickness."""
    if spec.geometry.shape == "ring":
        return _ring_mesh(spec, comm)
    if spec.model == "section":
        return _section_mesh(spec, comm)
    made = on_rank_zero(lambda: _cached_planar(spec), comm)  # a meshing failure reaches every rank
    if spec.model == "shell":  # the flat bottom face: triangles in (x, y)
        points, cells = made if comm.rank == 0 else (np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64))
        mesh = _compat.create_mesh(comm, cells, points, "triangle", facet_ghosts=True)
        return FilmMesh(mesh=mesh, ply_tags=None, spec=spec)
    x = np.zeros((0, 3))
    cells = np.zeros((0, 8 if spec.cell == "hexahedron" else 4), dtype=np.int64)
    if comm.rank == 0:
        x, cells = extrude(*made, layer_fractions(spec), spec.cell)
    mesh = _compat.create_mesh(comm, cells, x, spec.cell)
    ply_tags = _ply_tags(mesh, spec, axis=2)
    apply_thickness(mesh, spec, axis=2)
    return FilmMesh(mesh=mesh, ply_tags=ply_tags, spec=spec)


def _cached_planar(spec: MeshSpec) -> tuple[np.ndarray, np.ndarray]:
    """The outline's 2D mesh (rank 0): gmsh's, or the cache's."""
    path = cache_dir() / f"{spec.key()}.npz"
    if path.exists():
        data = np.load(path)
        return data["points"], data["cells"]
    logger.info("meshing %s (size %.3g mm)", spec.geometry.shape, spec.size)
    points, planar = _planar_mesh(spec)
    fd, tmp = tempfile.mkstemp(suffix=".npz", dir=path.parent)
    os.close(fd)
    np.savez(tmp, points=points, cells=planar)
    os.replace(tmp, path)
    return points, planar


def _section_mesh(spec: MeshSpec, comm: MPI.Comm) -> FilmMesh:
    """The film's x–z section: structured quadrilaterals in (x, ζ), mapped to z = ζ h(x), over the outline's x
    (``plan.section``)."""
    from ..plan.section import section_strip

    along = section_strip(spec.geometry).nodes(spec.size)  # an outline's vertices among them
    nx = len(along) - 1
    x = np.zeros((0, 2))
    cells = np.zeros((0, 4), dtype=np.int64)
    if comm.rank == 0:
        levels = layer_fractions(spec)
        x = np.column_stack([np.tile(along, len(levels)), np.repeat(levels, nx + 1)])
        i, k = np.meshgrid(np.arange(nx), np.arange(len(levels) - 1), indexing="ij")
        first = (k * (nx + 1) + i).ravel()
        # dolfinx quadrilateral: tensor-product vertex order.
        cells = np.column_stack([first, first + 1, first + nx + 1, first + nx + 2])
    mesh = _compat.create_mesh(comm, cells, x, "quadrilateral")
    ply_tags = _ply_tags(mesh, spec, axis=1)
    apply_thickness(mesh, spec, axis=1)
    return FilmMesh(mesh=mesh, ply_tags=ply_tags, spec=spec)


def _ring_mesh(spec: MeshSpec, comm: MPI.Comm) -> FilmMesh:
    """A ring's mesh: the strip's structured cells in (s, [y,] ζ), closed on themselves (the last column of cells
    shares the first one's nodes), mapped to z = ζ h(s) and then round the ring (``plan.ring.RingMap``):
    quadrilaterals in the x–z plane for the section, hexahedra with the width along y in 3D.

    The joint's nodes (s = 0 ≡ L) take the thin end's heights, so the thin end's face is bonded whole to the
    thick end's lower part and the first cells rise from the thin end's thickness to the thick end's: the step
    becomes a ramp one cell long. The cells' corners lie on the circles of their heights; the point on the
    plate is one of them."""
    from ..plan.ring import RingMap

    if spec.model == "3d" and spec.cell != "hexahedron":
        raise SceneError("model.cell", f"a 3D ring is meshed with hexahedra: expected 'hexahedron', got {spec.cell!r}")
    ring = RingMap.of(spec.geometry, spec.size)
    n, levels = ring.cells, layer_fractions(spec)
    section = spec.model == "section"
    across = np.array([0.0]) if section else np.linspace(
        -0.5 * spec.geometry.width, 0.5 * spec.geometry.width,
        max(1, math.ceil(spec.geometry.width / (spec.size_across or spec.size) - 1e-9)) + 1)
    rows = len(across)
    x = np.zeros((0, 2 if section else 3))
    cells = np.zeros((0, 4 if section else 8), dtype=np.int64)
    if comm.rank == 0:
        s, y, zeta = np.meshgrid(ring.corners, across, levels, indexing="ij")
        x = np.column_stack([s.ravel(), zeta.ravel()] if section else [s.ravel(), y.ravel(), zeta.ravel()])

        def node(i, j, k):
            return ((i % n) * rows + j) * len(levels) + k

        i, j, k = (a.ravel() for a in np.meshgrid(np.arange(n), np.arange(max(rows - 1, 1)), np.arange(len(levels) - 1),
                                                  indexing="ij"))
        if section:  # tensor-product order over (s, ζ)
            cells = np.column_stack([node(i, 0, k), node(i + 1, 0, k), node(i, 0, k + 1), node(i + 1, 0, k + 1)])
        else:  # … over (s, y, ζ)
            cells = np.column_stack([node(i + a, j + b, k + c) for c in (0, 1) for b in (0, 1) for a in (0, 1)])
    mesh = _compat.create_mesh(comm, cells, x, "quadrilateral" if section else "hexahedron")
    axis = 1 if section else 2
    ply_tags = _ply_tags(mesh, spec, axis=axis)
    geometry = mesh.geometry.x
    s = geometry[:, 0].copy()
    geometry[:, 0] = np.where(s <= 1e-9 * spec.geometry.length, spec.geometry.length, s)  # the joint: the thin end
    apply_thickness(mesh, spec, axis=axis)
    xz = ring.to_ring(s, geometry[:, axis])
    geometry[:, 0], geometry[:, axis] = xz[:, 0], xz[:, 1]
    return FilmMesh(mesh=mesh, ply_tags=ply_tags, spec=spec)


def _ply_tags(mesh, spec: MeshSpec, axis: int):
    """Cell tags (ply index + 1) from the cells' thickness fraction (coordinate ``axis``), before the
    thickness map."""
    import dolfinx.mesh

    tdim = mesh.topology.dim
    imap = mesh.topology.index_map(tdim)
    cells = np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32)
    zeta = dolfinx.mesh.compute_midpoints(mesh, tdim, cells)[:, axis]
    bounds = np.cumsum(spec.ply_fractions)[:-1]
    values = (np.searchsorted(bounds, zeta) + 1).astype(np.int32)
    return dolfinx.mesh.meshtags(mesh, tdim, cells, values)


def apply_thickness(mesh, spec: MeshSpec, axis: int = 2) -> None:
    """Map the reference thickness fraction ζ ∈ [0, 1] (coordinate ``axis``: z, or the section's second)
    to z = ζ h(x, y), plies to their local shares. The section lies at y = 0."""
    x = mesh.geometry.x
    h = spec.geometry.thickness.evaluate(x[:, 0], x[:, 1] if axis == 2 else np.zeros(len(x)))
    zeta = x[:, axis].copy()
    if spec.local_fractions is not None:
        nominal = np.concatenate([[0.0], np.cumsum(spec.ply_fractions)])
        nominal[-1] = 1.0
        local = np.vstack([np.zeros((1, len(h))), np.cumsum(np.atleast_2d(spec.local_fractions(h)), axis=0)])
        local[-1] = 1.0
        ply = np.clip(np.searchsorted(nominal, zeta, side="right") - 1, 0, len(spec.ply_fractions) - 1)
        within = (zeta - nominal[ply]) / (nominal[ply + 1] - nominal[ply])
        nodes = np.arange(len(h))
        zeta = local[ply, nodes] + within * (local[ply + 1, nodes] - local[ply, nodes])
    x[:, axis] = zeta * h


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


def mesh_spec(scene, disc) -> MeshSpec:
    """The mesh a scene's discretisation (``plan.fidelity.Discretisation``) asks for."""
    nominal = tuple(float(f) for f in scene.ply_fractions_at(scene.geometry.thickness.minimum()))
    return MeshSpec(geometry=scene.geometry, ply_fractions=nominal, size=disc.size,
                    cells_per_ply=disc.cells_per_ply, cell=disc.cell, size_across=disc.size_across,
                    local_fractions=scene.ply_fractions_at if scene.varying_ply_fractions else None,
                    model=disc.model)


def plane_tolerance(mesh) -> float:
    """How close to a plane of the film (its mirror plane, a clamped end) a point lies on it: 1e-9 of the
    mesh's size over all ranks, so that a scene in metres or in microns finds what one in mm does."""
    x = mesh.geometry.x
    local = float(np.ptp(x, axis=0).max()) if len(x) else 0.0
    return 1e-9 * mesh.comm.allreduce(local, op=MPI.MAX)
