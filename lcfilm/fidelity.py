"""Fidelity levels → explicit discretisation settings.

A film bent to radius r needs cells that each turn through a small angle:
degree-2 solids lock in membrane action when a cell subtends a large arc
(measured: 0.43 rad per cell gave a 28 % curvature error at a thin tip,
0.21 rad 4 %). So the in-plane size along a strip is set from the largest
curvature the scene can reach, estimated from its eigenstrain mismatch and
thinnest section (κ ≈ 1.5 |ε∥ − ε⊥| / h_min, Timoshenko's equal bilayer),
as a target angle per cell; it is capped by a minimum number of cells
across the film. Across a rectangle's width the bending is cylindrical, so a
few cells suffice there. Explicit `[model]` settings override the level's.
The trade each level buys is measured by `benchmarks/fidelity.py`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .scene import Scene


@dataclass(frozen=True)
class Level:
    radians_per_cell: float  # target bending angle per cell at the estimated largest curvature
    cells_across_min: int  # at least this many cells across the smallest in-plane dimension
    cells_across_width: int  # rectangles: cells across the width
    cells_per_ply: int
    cells_continuous: int  # continuous (splay/twist) profiles: cells through the whole thickness
    degree: int


LEVELS = {
    "fast": Level(0.8, 4, 2, 1, 4, 2),
    "balanced": Level(0.4, 8, 4, 1, 6, 2),
    "accurate": Level(0.2, 16, 6, 2, 8, 2),
}


@dataclass(frozen=True)
class Discretisation:
    size: float
    size_across: Optional[float]
    cells_per_ply: tuple[int, ...]
    degree: int
    quadrature_degree: int
    cell: str
    fidelity: str
    curvature_estimate: float

    def describe(self) -> dict:
        return {"fidelity": self.fidelity, "size": self.size, "size_across": self.size_across,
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
    size = geometry.in_plane_extent() / level.cells_across_min
    if geometry.shape == "rectangle":
        size = geometry.length / max(4, level.cells_across_min)
    if kappa > 0:
        size = min(size, level.radians_per_cell / kappa)
    size = model.size if model.size is not None else size
    size_across = None
    if geometry.shape == "rectangle":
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
                          curvature_estimate=kappa)


def dofs_estimate(scene: Scene, disc: Discretisation) -> int:
    """Displacement DOFs of the mesh `resolve` describes (exact for rectangles on hexahedra)."""
    layers = sum(disc.cells_per_ply)
    geometry = scene.geometry
    if geometry.shape == "rectangle" and disc.cell == "hexahedron":
        nx = max(1, math.ceil(geometry.length / disc.size - 1e-9))
        ny = max(1, math.ceil(geometry.width / (disc.size_across or disc.size) - 1e-9))
        return 3 * (disc.degree * nx + 1) * (disc.degree * ny + 1) * (disc.degree * layers + 1)
    cells_2d = geometry.area() / disc.size**2
    return int(3 * cells_2d * disc.degree**2 * (disc.degree * layers + 1))
