"""Fidelity levels → explicit discretisation settings.

A film bent to radius r needs cells that each turn through a modest angle:
solid elements lock in membrane action when a cell subtends a large arc.
Measured on the seed's tapered bilayer (ΔT = 90 K, 4.7 turns): degree 2 at
0.43 rad per cell (at the thin tip) was 28 % off in curvature and 4 % at
0.21 rad, while degree 3 was within 2.7 % at 1.7 rad per cell and at the
model's finite-strain limit (1.55 %) from 0.85 rad: degree 3 buys the same
accuracy with 3× fewer DOFs and is the default. The curvature comes from
the physics, not the outline (``resolution.py``): the natural curvature
tensor of the local stack from laminate theory (plies, profile, in-plane
angle, local thickness, over the whole temperature programme) gives the
rate at which the film's normal turns along x and along y, and an in-plane
pattern adds the curvature scale of its cone or saddle. Each direction's
size is the level's angle per cell over that rate, capped by a minimum
number of cells: along a strip (a rectangle whose stack bends about y alone,
everywhere: then a few cells across its width suffice), or across any other
outline. Through the thickness a uniform ply, or a director that does not
vary, takes one cell; a continuous profile the level's staircase. Explicit
`[model]` settings override the level's. `benchmarks/fidelity.py` and
`benchmarks/shapes.py` measure what each costs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..scene import Scene, SceneError
from ..scene.geometry import without_collinear
from .checks import check_model_limits, check_shell_window
from .laminate import uniform_through_thickness
from .models import choose, shell_eligibility
from .resolution import curvature_estimate, outline_span
from .ring import RingMap
from .section import section_state, section_strip


@dataclass(frozen=True)
class Level:
    radians_per_cell: float  # target bending angle per cell at the estimated largest curvature
    cells_min: int  # at least this many cells along a strip (a rectangle that bends about y alone)
    cells_outline: int  # at least this many cells across any other outline (a cone, a twisted ribbon's length)
    cells_across_width: int  # rectangles: cells across the width
    cells_per_ply: int
    cells_continuous: int  # continuous profiles: DG0 cells through the thickness (staircase error 2.7 % at 4,
    # 0.65 % at 8, 0.29 % at 12 for a 90°→0° splay; 12 costs 5× the DOFs of 8 at degree 3)
    degree: int


LEVELS = {
    "fast": Level(3.0, 12, 6, 2, 1, 4, 3),
    "balanced": Level(1.5, 16, 8, 2, 1, 8, 3),
    "accurate": Level(0.75, 24, 12, 3, 1, 8, 3),
}


@dataclass(frozen=True)
class Discretisation:
    size: float
    size_across: float | None
    cells_per_ply: tuple[int, ...]
    degree: int
    quadrature_degree: int
    cell: str
    fidelity: str
    curvature_estimate: float
    model: str = "3d"  # 3d | half | section | shell
    model_reason: str = ""
    resolution: dict = field(default_factory=dict)  # resolution.CurvatureEstimate.describe()
    section_state: str = ""  # the section's state across the width: "plane stress" | "plane strain" (plan.section)
    section_state_reason: str = ""

    def describe(self) -> dict:
        across = {"section_state": self.section_state, "section_state_reason": self.section_state_reason} \
            if self.model == "section" else {}
        return {"kind": self.model, "kind_reason": self.model_reason, **across, "fidelity": self.fidelity,
                "size": self.size,
                "size_across": self.size_across,
                "cells_per_ply": list(self.cells_per_ply), "degree": self.degree,
                "quadrature_degree": self.quadrature_degree, "cell": self.cell,
                "curvature_estimate": self.curvature_estimate, "resolution": self.resolution}


def resolve(scene: Scene) -> Discretisation:
    model = scene.model
    level = LEVELS[model.fidelity]
    geometry = scene.geometry
    estimate = curvature_estimate(scene)
    choice = choose(scene)
    if choice.model == "shell":
        return _shell(scene, level, estimate, choice)
    check_model_limits(scene, choice.model, shell_eligibility(scene).failed)
    # A section cell costs about a hundredth of a 3D one: the section takes half the bending angle per cell.
    radians_per_cell = level.radians_per_cell / (2.0 if choice.model == "section" else 1.0)

    def limited(size: float, rate: float) -> float:
        return min(size, radians_per_cell / rate) if rate > 0 else size

    size_across = None
    strip = estimate.case in ("cylindrical", "flat")
    # A ring also bends by its closing, 2π over its length, before the film's own bending.
    closing = 2.0 * math.pi / geometry.length if geometry.shape == "ring" else 0.0
    if choice.model == "section":
        size = model.size or limited(section_strip(geometry).length / level.cells_min,
                                     estimate.along_x + estimate.metric + closing)
    elif geometry.is_strip and strip:
        size = model.size or limited(geometry.length / level.cells_min, estimate.along_x + estimate.metric + closing)
        size_across = model.size_across or min(max(size, geometry.width / level.cells_across_width), geometry.width)
    elif geometry.is_strip:  # bending across the width too: each direction from its own curvature
        size = model.size or limited(geometry.length / level.cells_outline, estimate.along_x + estimate.metric)
        size_across = model.size_across or limited(
            min(geometry.width / level.cells_across_width, geometry.length / level.cells_outline),
            estimate.along_y + estimate.metric)
    else:
        rate = max(estimate.along_x, estimate.along_y) + estimate.metric
        # Metric-driven shapes (cones, saddles) bend sharply near the pattern's singular point and in a rim
        # layer ~√(h R) wide: twice the outline's cells (measured on the Modes–Warner disk:
        # benchmarks/results/shapes.md).
        cells = level.cells_outline * (2 if "metric" in estimate.case else 1)
        size = model.size or limited(outline_span(geometry) / cells, rate)
    if geometry.shape == "ring" and not model.size:  # its contact patch and rolling, not only its bending
        size = min(size, geometry.length / RING_CELLS[model.fidelity])
    if geometry.shape == "polygon" and choice.model != "section":  # the section meshes only x
        check_outline_edges(geometry, size)
    if scene.layers:
        per = model.cells_through_thickness or level.cells_per_ply
        cells = tuple(per for _ in scene.layers)
    elif uniform_through_thickness(scene):
        cells = (model.cells_through_thickness or 1,)
    else:
        cells = (model.cells_through_thickness or level.cells_continuous,)
    degree = model.degree or level.degree
    # Fixed explicitly (UFL's estimate for these forms is needlessly high): a Gauss rule of
    # degree + 1 points per direction.
    quadrature = model.quadrature_degree or 2 * degree
    state, why = ("", "")
    if choice.model == "section" and model.across != "auto":
        state, why = model.across.replace("-", " "), f"model.across = {model.across!r}"
    elif choice.model == "section":
        state, why = section_state(section_strip(geometry).width, estimate.along_x + estimate.metric + closing,
                                   geometry.thickness.minimum())
    return Discretisation(size=size, size_across=size_across, cells_per_ply=cells, degree=degree,
                          quadrature_degree=quadrature, cell=model.cell, fidelity=model.fidelity,
                          curvature_estimate=estimate.largest, model=choice.model, model_reason=choice.reason,
                          resolution=estimate.describe(), section_state=state, section_state_reason=why)


# Cells round a ring's section at each level: the closing alone needs few (24 cells of degree 3 hold its energy
# to 1e-5), but the plate's contact patch and the rolling over it ask for more (tests/test_ring.py).
RING_CELLS = {"fast": 24, "balanced": 36, "accurate": 48}

# The shell's bending angle per cell at each level (degree 3, C⁰ interior penalty; benchmarks/shell.py).
SHELL_RADIANS_PER_CELL = {"fast": 0.6, "balanced": 0.3, "accurate": 0.15}


def _shell(scene: Scene, level: Level, estimate, choice) -> Discretisation:
    """The shell's triangles: sized from the level's bending angle per cell at the estimated curvature (at least
    the level's cells along a strip or across an outline), a strip's few across its width, degree 3; the shell's
    own round-off window then bounds the size (``checks.check_shell_window``)."""
    model, geometry = scene.model, scene.geometry
    radians_per_cell = SHELL_RADIANS_PER_CELL[model.fidelity]
    strip = geometry.is_strip and estimate.case in ("cylindrical", "flat")
    if strip:
        size, rate = geometry.length / level.cells_min, estimate.along_x + estimate.metric
    else:
        cells = level.cells_outline * (2 if "metric" in estimate.case else 1)
        size, rate = outline_span(geometry) / cells, max(estimate.along_x, estimate.along_y) + estimate.metric
    if model.size is None and rate > 0:
        size = min(size, radians_per_cell / rate)
    size = model.size or size
    if geometry.shape == "polygon":
        check_outline_edges(geometry, size)
    # A strip bends about y alone: a few cells across its width, as on the solid models (structured triangles).
    size_across = model.size_across or (min(max(size, geometry.width / level.cells_across_width), geometry.width)
                                        if strip else None)
    # gmsh's unstructured triangles go down to half the size asked for (fem.mesh); a strip's are as asked.
    check_shell_window(scene, min(size, size_across) if size_across else 0.5 * size)
    degree = model.degree or 3
    return Discretisation(size=size, size_across=size_across, cells_per_ply=(), degree=degree,
                          quadrature_degree=model.quadrature_degree or 2 * degree, cell="triangle",
                          fidelity=model.fidelity, curvature_estimate=estimate.largest, model="shell",
                          model_reason=choice.reason,
                          resolution={**estimate.describe(), "through_thickness": "the shell's laminate: each ply "
                                      "integrated exactly (a continuous profile as 48 plies)"})


SHORTEST_EDGE = 1.0 / 200.0  # of the cell size: a polygon's edges gmsh must honour, on a mesh that size


def check_outline_edges(geometry, size: float) -> None:
    """Refuse a polygon whose edges (vertices on straight runs dropped) are far shorter than the cell size: gmsh
    must place a node at every vertex, so such an outline makes a mesh far finer than asked for, or none."""
    corners = np.asarray(without_collinear(geometry.vertices))
    lengths = np.linalg.norm(np.roll(corners, -1, axis=0) - corners, axis=1)
    k = int(np.argmin(lengths))
    if lengths[k] < SHORTEST_EDGE * size:
        raise SceneError("geometry.vertices", f"the outline has {len(corners)} corners, and its edge {k} is "
                         f"{lengths[k]:.3g} mm long, under {SHORTEST_EDGE:g} of the cell size ({size:.3g} mm): too "
                         "many vertices for this cell size; expected fewer vertices (shape = 'disk' for a round "
                         f"outline), or a model.size of at most {lengths[k] / SHORTEST_EDGE:.3g} mm")


def nx_of(geometry, disc: Discretisation) -> int:
    """Cells along a rectangle's length."""
    return max(1, math.ceil(geometry.length / disc.size - 1e-9))


def dofs_estimate(scene: Scene, disc: Discretisation) -> int:
    """Displacement DOFs of the mesh `resolve` describes (exact for rectangles on hexahedra)."""
    layers = sum(disc.cells_per_ply)
    geometry = scene.geometry
    if disc.model == "shell":
        if disc.size_across is not None:  # a strip's structured triangles, two per rectangle
            ny = max(1, math.ceil(geometry.width / disc.size_across - 1e-9))
            return 3 * (disc.degree * nx_of(geometry, disc) + 1) * (disc.degree * ny + 1)
        # gmsh's triangles: about 2.3 per size², and degree² / 2 nodes each
        return int(3 * disc.degree**2 / 2.0 * 2.3 * geometry.area() / disc.size**2)
    share = 0.5 if disc.model == "half" else 1.0
    if disc.model == "section" and geometry.shape == "ring":  # closed: as many nodes as cells round it
        nx = RingMap.of(geometry, disc.size).cells
        return 2 * disc.degree * nx * (disc.degree * layers + 1)
    if disc.model == "section":
        nx = len(section_strip(geometry).nodes(disc.size)) - 1
        return 2 * (disc.degree * nx + 1) * (disc.degree * layers + 1)
    nx = nx_of(geometry, disc)
    if geometry.is_strip and disc.cell == "hexahedron":
        ny = max(1, math.ceil(share * geometry.width / (disc.size_across or disc.size) - 1e-9))
        # A ring is closed: as many nodes round it as cells.
        along = disc.degree * RingMap.of(geometry, disc.size).cells if geometry.shape == "ring" else \
            disc.degree * nx + 1
        return 3 * along * (disc.degree * ny + 1) * (disc.degree * layers + 1)
    # gmsh's subdivided quads: about 2 per size² (measured on disks and sectors), triangles about as many.
    cells_2d = 2.0 * share * geometry.area() / disc.size**2
    return int(3 * cells_2d * disc.degree**2 * (disc.degree * layers + 1))
