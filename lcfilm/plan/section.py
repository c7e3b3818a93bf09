"""The strip a section model stands for: where along x the film lies, and its width w(x) across the section.

The section solves the film's x–z cross-section; everything that scales with the width (mass, gravity,
stiffness, contact, inertia, damping) is weighted by w(x), so one section holds a rectangle (w constant)
or any outline mirror-symmetric about the x axis that curls about y (a triangle with its apex along x, a
symmetric trapezoid). w(x) is the length of the outline's cut at x: piecewise linear between the
vertices' x (with a jump at a vertical edge); the section mesh has those x among its nodes, so w is linear in
every cell and its weight exact.

Across the width a strip bends in plane stress while it is narrow, and in plane strain (its cut held
straight, as in a plate) once w² ≫ R h (Searle's parameter: the edge zones where the anticlastic curvature
lives are a few √(R h) wide). ``section_state`` chooses by that ratio, from the natural curvature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SEARLE_PLANE_STRAIN = 50.0  # w² / (R h) above which the section bends in plane strain (see section_state)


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
        """w(x) (the right-hand limit at a slab's edge; 0 outside the outline)."""
        x = np.asarray(x, dtype=float)
        slabs = np.array(self.slabs)
        k = np.clip(np.searchsorted(slabs[:, 0], x, side="right") - 1, 0, len(slabs) - 1)
        a, b, wa, wb = slabs[k].T
        w = wa + (wb - wa) * (x - a) / (b - a)
        return np.where((x >= self.start) & (x <= self.start + self.length), w, 0.0)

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
    """The strip of a rectangle, or of a polygon mirror-symmetric about y = 0 (``plan.models`` checks that).

    A polygon's cut length is the sum over its edges of ± their y at x (+ along the outline's upper side,
    − along its lower): each edge adds a linear function over its x-range, accumulated over the slabs
    between the vertices' x in n log n (a 20 000-vertex outline in milliseconds)."""
    if geometry.is_strip:  # a ring's strip, closed
        w = geometry.width
        return SectionStrip(0.0, geometry.length, w, ((0.0, geometry.length, w, w),))
    p = np.asarray(geometry.vertices, dtype=float)
    # x within 1e-9 of the outline's span are one x (a mirror image within the symmetry check's tolerance, a
    # nearly vertical edge): no sliver slab, no near-vertical edge whose huge slope spoils the sums.
    tolerance = 1e-9 * max(float(np.ptp(p, axis=0).max()), 1e-300)
    order = np.argsort(p[:, 0])
    snapped = p[order, 0].copy()
    for k in range(1, len(snapped)):
        if snapped[k] - snapped[k - 1] <= tolerance:
            snapped[k] = snapped[k - 1]
    p[order, 0] = snapped
    q = np.roll(p, -1, axis=0)
    orientation = np.sign(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))  # + counter-clockwise
    xs = np.unique(p[:, 0])
    dx = q[:, 0] - p[:, 0]
    edges = dx != 0.0
    p, q, dx = p[edges], q[edges], dx[edges]
    slope = (q[:, 1] - p[:, 1]) / dx
    side = -np.sign(dx) * orientation  # +1 on the upper side, −1 on the lower
    # Each edge: side × (y0 + slope (x − x0)) = c0 + c1 x, over [min x, max x].
    c0, c1 = side * (p[:, 1] - slope * p[:, 0]), side * slope
    first = np.searchsorted(xs, np.minimum(p[:, 0], q[:, 0]))
    last = np.searchsorted(xs, np.maximum(p[:, 0], q[:, 0]))
    totals = np.zeros((len(xs), 2))
    np.add.at(totals, first, np.column_stack([c0, c1]))
    np.add.at(totals, last, -np.column_stack([c0, c1]))
    per_slab = np.cumsum(totals, axis=0)[:-1]  # slab k: [xs[k], xs[k + 1]]
    a, b = xs[:-1], xs[1:]
    wa = np.maximum(per_slab[:, 0] + per_slab[:, 1] * a, 0.0)  # round-off at a corner: never below nil
    wb = np.maximum(per_slab[:, 0] + per_slab[:, 1] * b, 0.0)
    slabs = tuple((float(x0), float(x1), float(w0), float(w1)) for x0, x1, w0, w1 in zip(a, b, wa, wb))
    return SectionStrip(float(xs[0]), float(xs[-1] - xs[0]), float(max(wa.max(), wb.max())), slabs)


def section_state(width: float, curvature: float, thickness: float) -> tuple[str, str]:
    """("plane stress" | "plane strain", why) for a strip ``width`` wide bending to ``curvature`` (1/mm).

    By Searle's parameter β = w² / (R h): the edge zones where a free plate's anticlastic curvature lives are
    a few √(R h) wide, and the cut stays straight only between them. Measured on the 3D film (a 20 mm,
    40 µm bilayer with E∥/E⊥ = 100 and ν = 0.3, whose two states part by 8 %): at β = 12 it bends as in
    plane stress (0.0 % of the way to plane strain), at β = 49 42 % of the way; the switch is at 50."""
    searle = width**2 * curvature / thickness
    zone = np.sqrt(thickness / curvature) if curvature > 0 else float("inf")
    if searle > SEARLE_PLANE_STRAIN:
        return "plane strain", (f"w²/(R h) = {searle:.3g} > {SEARLE_PLANE_STRAIN:g}: {width:.3g} mm wide, far "
                                f"wider than √(R h) = {zone:.3g} mm, its cut stays straight")
    return "plane stress", (f"w²/(R h) = {searle:.3g} ≤ {SEARLE_PLANE_STRAIN:g}: its edge zones (√(R h) = "
                            f"{zone:.3g} mm) span its {width:.3g} mm width, free across it")
