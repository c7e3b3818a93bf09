"""The strip a section model stands for: where along x the film lies, and its width w(x) across the section.

The section solves the film's x–z cross-section; everything that scales with the width (mass, gravity,
stiffness, contact, inertia, damping) is weighted by w(x), so one section holds a rectangle (w constant)
or any outline mirror-symmetric about the x axis that curls about y (a triangle with its apex along x, a
symmetric trapezoid). w(x) is the length of the outline's cut at x: piecewise linear between the
vertices' x (with a jump at a vertical edge); the section mesh has those x among its nodes, so w is linear in
every cell and its weight exact.

Across the width a strip bends in plane stress while it is narrow, and in plane strain (its cut held
straight, as in a plate) once w² ≫ R h (Searle's parameter: the edge zones where the anticlastic curvature
lives are √(R h) wide). ``section_state`` chooses by that ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SEARLE_PLANE_STRAIN = 4.0  # w² / (R h) above which (w > 2 √(R h): the edge zones no longer meet) plane strain


@dataclass(frozen=True)
class SectionStrip:
    """x from ``start`` to ``start + length``; ``slabs``: (x_left, x_right, w_left, w_right) between the outline's
    vertices' x, over which w(x) is linear; ``width``: the largest w, the scale of the weight w(x) / width."""

    start: float
    length: float
    width: float
    slabs: tuple[tuple[float, float, float, float], ...]

    def __post_init__(self):
        if not (self.length > 0 and self.width > 0 and self.slabs):
            raise ValueError("a section strip needs a positive length, width and at least one slab")

    @property
    def uniform(self) -> bool:
        return all(abs(wl - self.width) <= 1e-12 * self.width and abs(wr - self.width) <= 1e-12 * self.width
                   for _, _, wl, wr in self.slabs)

    def chord(self, x) -> np.ndarray:
        """w(x) (the right-hand limit at a slab's edge)."""
        x = np.asarray(x, dtype=float)
        w = np.zeros_like(x)
        for a, b, wa, wb in self.slabs:
            inside = (x >= a) & (x <= b)
            w[inside] = wa + (wb - wa) * (x[inside] - a) / (b - a)
        return w

    def nodes(self, size: float) -> np.ndarray:
        """The section mesh's nodes along x, cells of at most ``size``: each slab cut into equal cells, so that w
        is linear in every cell (and its weight exact); an outline of more slabs than cells (a polygon of many
        vertices) gets evenly spaced nodes instead, w then only nearly linear in a cell."""
        total = max(1, math.ceil(self.length / size - 1e-9))
        if len(self.slabs) > total:
            return np.linspace(self.start, self.start + self.length, total + 1)
        pieces = [np.linspace(a, b, max(1, math.ceil((b - a) / size - 1e-9)) + 1)[:-1] for a, b, _, _ in self.slabs]
        return np.append(np.concatenate(pieces), self.start + self.length)


def section_strip(geometry) -> SectionStrip:
    """The strip of a rectangle, or of a polygon mirror-symmetric about y = 0 (``plan.models`` checks that)."""
    if geometry.shape == "rectangle":
        w = geometry.width
        return SectionStrip(0.0, geometry.length, w, ((0.0, geometry.length, w, w),))
    vertices = np.asarray(geometry.vertices, dtype=float)
    xs = np.unique(vertices[:, 0])
    slabs = []
    for a, b in zip(xs[:-1], xs[1:]):
        eps = 1e-9 * (b - a)
        slabs.append((float(a), float(b), _cut_length(vertices, a + eps), _cut_length(vertices, b - eps)))
    # The cut lengths one ε inside a slab, extrapolated to its edges (w is linear there).
    exact = []
    for a, b, wa, wb in slabs:
        eps = 1e-9 * (b - a)
        slope = (wb - wa) / (b - a - 2 * eps)
        exact.append((a, b, wa - slope * eps, wb + slope * eps))
    width = max(max(wa, wb) for _, _, wa, wb in exact)
    return SectionStrip(float(xs[0]), float(xs[-1] - xs[0]), float(width), tuple(exact))


def _cut_length(vertices: np.ndarray, x: float) -> float:
    """Length of the polygon's cut by the line X = x (not through a vertex): the crossings' y, paired."""
    p, q = vertices, np.roll(vertices, -1, axis=0)
    crosses = (np.minimum(p[:, 0], q[:, 0]) < x) & (np.maximum(p[:, 0], q[:, 0]) > x)
    a, b = p[crosses], q[crosses]
    y = np.sort(a[:, 1] + (b[:, 1] - a[:, 1]) * (x - a[:, 0]) / (b[:, 0] - a[:, 0]))
    return float(np.sum(y[1::2] - y[0::2]))


def section_state(width: float, curvature: float, thickness: float) -> tuple[str, str]:
    """("plane stress" | "plane strain", why) for a strip ``width`` wide bending to ``curvature`` (1/mm)."""
    searle = width**2 * curvature / thickness
    if searle > SEARLE_PLANE_STRAIN:
        return "plane strain", (f"w²/(R h) = {searle:.3g} > {SEARLE_PLANE_STRAIN:g}: wider than the √(R h) = "
                                f"{np.sqrt(thickness / curvature):.3g} mm edge zones, its cut stays straight")
    return "plane stress", (f"w²/(R h) = {searle:.3g} ≤ {SEARLE_PLANE_STRAIN:g}: a narrow strip, free across its "
                            "width")
