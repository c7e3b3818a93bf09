"""Fidelity levels → explicit discretisation settings.

A film bent to radius r needs cells that each turn through a modest angle:
solid elements lock in membrane action when a cell subtends a large arc.
Measured on the seed's tapered bilayer (ΔT = 90 K, 4.7 turns): degree 2 at
0.43 rad per cell (at the thin tip) was 28 % off in curvature and 4 % at
0.21 rad, while degree 3 was within 2.7 % at 1.7 rad per cell and at the
model's finite-strain limit (1.55 %) from 0.85 rad: degree 3 buys the same
accuracy with 3× fewer DOFs and is the default. The in-plane size along a
strip is set from the largest curvature the scene can reach, estimated
from its eigenstrain mismatch and thinnest section (κ ≈ 1.5 |ε∥ − ε⊥| /
h_min, Timoshenko's equal bilayer), as a target angle per cell, and capped
by a minimum number of cells across the film. Across a rectangle's width
the bending is cylindrical, so a few cells suffice there (set `size_across`
for twisted strips that bend diagonally). Explicit `[model]` settings
override the level's. `benchmarks/fidelity.py` measures what each costs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .checks import check_model_limits
from .models import choose
from .scene import Scene


@dataclass(frozen=True)
class Level:
    radians_per_cell: float  # target bending angle per cell at the estimated largest curvature
    cells_min: int  # at least this many cells along a rectangle, or across another outline
    cells_across_width: int  # rectangles: cells across the width
    cells_per_ply: int
    cells_continuous: int  # continuous profiles: DG0 cells through the thickness (staircase error 2.7 % at 4,
    # 0.65 % at 8, 0.29 % at 12 for a 90°→0° splay; 12 costs 5× the DOFs of 8 at degree 3)
    degree: int


LEVELS = {
    "fast": Level(3.0, 12, 2, 1, 4, 3),
    "balanced": Level(1.5, 16, 2, 1, 8, 3),
    "accurate": Level(0.75, 24, 3, 1, 8, 3),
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
    model: str = "3d"  # 3d | half | section
    model_reason: str = ""

    def describe(self) -> dict:
        return {"kind": self.model, "kind_reason": self.model_reason, "fidelity": self.fidelity, "size": self.size,
                "size_across": self.size_across,
                "cells_per_ply": list(self.cells_per_ply), "degree": self.degree,
                "quadrature_degree": self.quadrature_degree, "cell": self.cell,
                "curvature_estimate": self.curvature_estimate}


def curvature_estimate(scene: Scene) -> float:
    """Largest curvature (1/mm) the scene's temperature programme can reach, roughly."""
    temps = np.linspace(scene.temperature.start, scene.temperature.end, 21)
    mismatch = 0.0
    for i in range(len(scene.plies)):
        material = scene.ply_material(i)
        for T in temps:
            par, perp = material.strains(float(T))
            mismatch = max(mismatch, abs(par - perp))
    return 1.5 * mismatch / scene.geometry.thickness.minimum()


def resolve(scene: Scene) -> Discretisation:
    model = scene.model
    level = LEVELS[model.fidelity]
    geometry = scene.geometry
    kappa = curvature_estimate(scene)
    choice = choose(scene)
    check_model_limits(scene, choice.model)
    size = (geometry.length if geometry.shape == "rectangle" else geometry.in_plane_extent()) / level.cells_min
    # A section cell costs about a hundredth of a 3D one: the section takes half the bending angle per cell.
    radians_per_cell = level.radians_per_cell / (2.0 if choice.model == "section" else 1.0)
    if kappa > 0:
        size = min(size, radians_per_cell / kappa)
    size = model.size if model.size is not None else size
    size_across = None
    if geometry.shape == "rectangle" and choice.model != "section":
        size_across = model.size_across or min(max(size, geometry.width / level.cells_across_width), geometry.width)
    if scene.layers:
        per = model.cells_through_thickness or level.cells_per_ply
        cells = tuple(per for _ in scene.layers)
    else:
        cells = (model.cells_through_thickness or level.cells_continuous,)
    degree = model.degree or level.degree
    # Fixed explicitly (UFL's estimate for these forms is needlessly high): a Gauss rule of
    # degree + 1 points per direction.
    quadrature = model.quadrature_degree or 2 * degree
    return Discretisation(size=size, size_across=size_across, cells_per_ply=cells, degree=degree,
                          quadrature_degree=quadrature, cell=model.cell, fidelity=model.fidelity,
                          curvature_estimate=kappa, model=choice.model, model_reason=choice.reason)


def dofs_estimate(scene: Scene, disc: Discretisation) -> int:
    """Displacement DOFs of the mesh `resolve` describes (exact for rectangles on hexahedra)."""
    layers = sum(disc.cells_per_ply)
    geometry = scene.geometry
    share = 0.5 if disc.model == "half" else 1.0
    nx = max(1, math.ceil(geometry.length / disc.size - 1e-9))
    if disc.model == "section":
        return 2 * (disc.degree * nx + 1) * (disc.degree * layers + 1)
    if geometry.shape == "rectangle" and disc.cell == "hexahedron":
        ny = max(1, math.ceil(share * geometry.width / (disc.size_across or disc.size) - 1e-9))
        return 3 * (disc.degree * nx + 1) * (disc.degree * ny + 1) * (disc.degree * layers + 1)
    cells_2d = share * geometry.area() / disc.size**2
    return int(3 * cells_2d * disc.degree**2 * (disc.degree * layers + 1))
