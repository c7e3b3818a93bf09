"""Where a ring's strip lies once closed: the map from the flat strip's (s, z) to the ring's x–z plane.

A ring (``geometry.shape = "ring"``) is a strip of length L closed on itself, its bottom face (z = 0, the first
ply) outside, the face that touches the plate. The strip's arc length s runs from the joint (s = 0, its thick
end) round to the joint again (s = L, its thin end). Closing bends it at the curvature 2π/L about the fibre
that keeps its length: the strip's mid-thickness on average, radius R_n = L / 2π; a fibre at height z lies at
radius R_n + h̄/2 − z (h̄ the mean thickness), so the outer face is at R_o = R_n + h̄/2. The ring stands on its
outer face at the point ``bottom`` (its arc length from the joint): that point at x = bottom, on z = 0, and
the centre straight above it. Numpy only: the section's mesh (``fem.mesh``) and kinematics (``fem.kinematics``)
build on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

RING_CELLS_MIN = 24  # cells round a ring at least: its closing bends each by at most 15°


@dataclass(frozen=True)
class RingMap:
    """The closed ring of a strip of ``length`` L with mean thickness ``mean_thickness``, standing at the arc
    length ``bottom``, as the section's mesh has it: a polygon of ``cells`` sides at every height (the cells'
    corners at s_i = i L / n, out by ``chord_scale`` so that each side is as long as the strip's cell), points
    between two corners on the straight line between them."""

    length: float
    mean_thickness: float
    bottom: float
    cells: int

    @classmethod
    def of(cls, geometry, size: float) -> RingMap:
        """The ring of a scene's geometry, meshed with cells of about ``size`` round it (``ring_cells``)."""
        t = geometry.thickness
        mean = t.value if t.kind == "uniform" else 0.5 * (t.start + t.end)
        return cls(length=geometry.length, mean_thickness=mean, bottom=geometry.bottom,
                   cells=ring_cells(geometry.length, size))

    @property
    def neutral_radius(self) -> float:
        """R_n = L / 2π: the radius of the fibre that keeps its length."""
        return self.length / (2.0 * math.pi)

    @property
    def outer_radius(self) -> float:
        """The bottom face's radius, R_n + h̄/2."""
        return self.neutral_radius + 0.5 * self.mean_thickness

    @property
    def centre(self) -> tuple[float, float]:
        """The ring's centre (x, z): above the point on the plate, at the height that puts the polygon's lowest
        corner on z = 0 (the point itself, when it is a corner)."""
        angles = (np.arange(self.cells) * self.spacing - self.bottom) / self.neutral_radius
        return (self.bottom, chord_scale(self.cells) * self.outer_radius * float(np.cos(angles).max()))

    @property
    def spacing(self) -> float:
        return self.length / self.cells

    def thickness(self, strip) -> JointThickness:
        """The strip's thickness (``scene.Thickness``) as the ring's section meshes it."""
        return JointThickness(strip, self.length, self.spacing)

    def _direction(self, s) -> np.ndarray:
        """The unit vectors (n, 2) from the centre towards the strip's points s on the circle."""
        a = (np.asarray(s, dtype=float) - self.bottom) / self.neutral_radius
        return np.column_stack([np.sin(a), -np.cos(a)])

    def to_ring(self, s, z) -> np.ndarray:
        """Points (n, 2) in the ring's x–z plane of flat points (s, z)."""
        s, z = np.asarray(s, dtype=float), np.asarray(z, dtype=float)
        i = np.floor(s / self.spacing)
        t = (s / self.spacing - i)[:, None]
        direction = (1.0 - t) * self._direction(i * self.spacing) + t * self._direction((i + 1) * self.spacing)
        radius = chord_scale(self.cells) * (self.outer_radius - z)
        return np.asarray(self.centre) + radius[:, None] * direction

    def to_strip(self, x, z, near_s=None) -> np.ndarray:
        """Flat points (n, 2) = (s, z) of ring points (x, z) (``to_ring``'s inverse): s in [0, L), or the branch
        nearest ``near_s`` (a cell's own side of the joint, where s = 0 and s = L meet)."""
        xc, zc = self.centre
        d = np.column_stack([np.asarray(x, dtype=float) - xc, np.asarray(z, dtype=float) - zc])
        s = self.bottom + self.neutral_radius * np.arctan2(d[:, 0], -d[:, 1])
        i = np.floor(np.round(s / self.spacing, 9))  # the corner before: the polygon's side the point is on
        first, second = self._direction(i * self.spacing), self._direction((i + 1) * self.spacing)
        cross_first = d[:, 0] * first[:, 1] - d[:, 1] * first[:, 0]
        cross_second = d[:, 0] * second[:, 1] - d[:, 1] * second[:, 0]
        t = np.clip(cross_first / (cross_first - cross_second), 0.0, 1.0)
        direction = (1.0 - t)[:, None] * first + t[:, None] * second
        radius = np.linalg.norm(d, axis=1) / np.linalg.norm(direction, axis=1)
        s = (i + t) * self.spacing
        if near_s is None:
            s = np.mod(s, self.length)
            s[np.isclose(s, self.length, rtol=0.0, atol=1e-12 * self.length)] = 0.0
        else:
            s = s + self.length * np.round((np.asarray(near_s, dtype=float) - s) / self.length)
        return np.column_stack([s, self.outer_radius - radius / chord_scale(self.cells)])


@dataclass(frozen=True)
class JointThickness:
    """A ring's thickness as its section meshes it: the strip's, h(s), but over the first cell after the joint
    (s < ``ramp``) rising from the thin end's h(L) to h(ramp), the joint's step as a ramp one cell long
    (``fem.mesh``). Points placed at fractions of it lie in the mesh."""

    strip: object  # scene.Thickness
    length: float
    ramp: float

    @property
    def kind(self) -> str:
        return self.strip.kind

    def evaluate(self, x, y):
        x = np.asarray(x, dtype=float)
        h = self.strip.evaluate(x, y)
        if self.strip.kind == "uniform":
            return h
        joint, after = (float(self.strip.evaluate(np.array([v]), np.zeros(1))[0]) for v in (self.length, self.ramp))
        t = np.clip(x / self.ramp, 0.0, 1.0)
        return np.where(x < self.ramp, joint + t * (after - joint), h)

    def minimum(self) -> float:
        return self.strip.minimum()

    def maximum(self) -> float:
        return self.strip.maximum()


def chord_scale(cells: int) -> float:
    """How far out a regular polygon of ``cells`` sides puts its vertices so that each side is as long as the
    circle's arc between them: (π/n) / sin(π/n). The closing strain is then exact in every cell."""
    half = math.pi / cells
    return half / math.sin(half)


def ring_cells(length: float, size: float) -> int:
    """Cells round a ring's section: its length over the cell size, at least ``RING_CELLS_MIN``."""
    return max(RING_CELLS_MIN, math.ceil(length / size - 1e-9))
