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
    length ``bottom``, as its mesh has it: a polygon at every height, its corners at the arc lengths ``corners``
    on the circle of that height, points between two corners on the straight line between them. The joint and
    the point on the plate are corners: ``before`` cells lie between them, the rest after."""

    length: float
    mean_thickness: float
    bottom: float
    cells: int
    before: int = 0
    strip_thickness: object = None  # scene.Thickness: h(s) (None: the mean, uniform)

    def __post_init__(self):
        if not (self.cells >= 3 and 0 <= self.before < self.cells and (self.before > 0) == (self.bottom > 0)):
            raise ValueError(f"a ring's polygon needs at least 3 cells, {self.before} of them before its bottom "
                             f"point (at {self.bottom}), got {self.cells}")

    @classmethod
    def of(cls, geometry, size: float) -> RingMap:
        """The ring of a scene's geometry, meshed with cells of at most ``size`` round it (and at least
        ``RING_CELLS_MIN`` of them), on either side of the point on the plate."""
        t = geometry.thickness
        samples = np.linspace(0.0, geometry.length, 2001)
        mean = t.value if t.kind == "uniform" else float(np.mean(t.evaluate(samples, np.zeros_like(samples))))
        size = min(size, geometry.length / RING_CELLS_MIN)
        before = math.ceil(geometry.bottom / size - 1e-9) if geometry.bottom > 0 else 0
        after = math.ceil((geometry.length - geometry.bottom) / size - 1e-9)
        return cls(length=geometry.length, mean_thickness=mean, bottom=geometry.bottom, cells=before + after,
                   before=before, strip_thickness=t)

    @property
    def corners(self) -> np.ndarray:
        """The polygon's corners' arc lengths from the joint (the joint first)."""
        after = self.cells - self.before
        return np.concatenate([np.linspace(0.0, self.bottom, self.before + 1)[:-1],
                               np.linspace(self.bottom, self.length, after + 1)[:-1]])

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
        """The ring's centre (x, z): above the point on the plate, which is on z = 0."""
        return (self.bottom, self.outer_radius)

    @property
    def spacing(self) -> float:
        """The first cell's length (the joint's ramp)."""
        return float(self.corners[1])

    def local_thickness(self, s):
        """h(s) as the mesh has it (``thickness``: the strip's, the joint's step a ramp over the first cell), for
        numpy arrays or a UFL s (a ring's flat coordinate: s = 0 on the thick side of the joint, L on the thin
        side, where both give the thin end's)."""
        t = self.strip_thickness
        if t is None or t.kind == "uniform":
            return self.mean_thickness if t is None else t.value
        if isinstance(s, np.ndarray):
            return self.thickness(t).evaluate(s, np.zeros_like(s))
        import ufl

        (x0, _), (x1, _) = t.start_point, t.end_point
        strip = t.start + (t.end - t.start) * ufl.min_value(ufl.max_value((s - x0) / (x1 - x0), 0.0), 1.0)
        joint, after = (float(t.evaluate(np.array([v]), np.zeros(1))[0]) for v in (self.length, self.spacing))
        return ufl.conditional(ufl.lt(s, self.spacing), joint + (after - joint) * s / self.spacing, strip)

    def rest_depth(self, quadrature_degree: int) -> float:
        """How far the ring's lowest point starts into the plate: twice the height of the plate's nearest contact
        points above it (Gauss points of the facets beside it, at ``quadrature_degree``), and the contact's
        smoothing, 10⁻³ h̄, so that the plate holds the ring from the first iteration of its settling solve (a
        point exactly on the plate may round off to either side; one above it is not held)."""
        first = 0.5 * (1.0 + float(np.polynomial.legendre.leggauss((quadrature_degree + 2) // 2)[0][0]))
        corners = np.append(self.corners, self.length)
        k = self.before
        beside = max(corners[k + 1] - corners[k], corners[k] - corners[k - 1] if k > 0 else corners[-1] - corners[-2])
        return (first * beside) ** 2 / self.outer_radius + 1e-3 * self.mean_thickness

    def thickness(self, strip) -> JointThickness:
        """The strip's thickness (``scene.Thickness``) as the ring's mesh has it."""
        return JointThickness(strip, self.length, self.spacing)

    def _direction(self, s) -> np.ndarray:
        """The unit vectors (n, 2) from the centre towards the strip's points s on the circle."""
        a = (np.asarray(s, dtype=float) - self.bottom) / self.neutral_radius
        return np.column_stack([np.sin(a), -np.cos(a)])

    def _side(self, s) -> tuple[np.ndarray, np.ndarray]:
        """The polygon's side each arc length s is on: its first corner's index and arc length, and the next's."""
        corners = np.append(self.corners, self.length)
        i = np.clip(np.searchsorted(corners, np.mod(s, self.length), side="right") - 1, 0, self.cells - 1)
        turns = np.floor(np.asarray(s, dtype=float) / self.length)
        return corners[i] + turns * self.length, corners[i + 1] + turns * self.length

    def to_ring(self, s, z) -> np.ndarray:
        """Points (n, 2) in the ring's x–z plane of flat points (s, z)."""
        s, z = np.asarray(s, dtype=float), np.asarray(z, dtype=float)
        first, second = self._side(s)
        t = ((s - first) / (second - first))[:, None]
        direction = (1.0 - t) * self._direction(first) + t * self._direction(second)
        return np.asarray(self.centre) + (self.outer_radius - z)[:, None] * direction

    def to_strip(self, x, z, near_s=None) -> np.ndarray:
        """Flat points (n, 2) = (s, z) of ring points (x, z) (``to_ring``'s inverse): s in [0, L), or the branch
        nearest ``near_s`` (a cell's own side of the joint, where s = 0 and s = L meet)."""
        xc, zc = self.centre
        d = np.column_stack([np.asarray(x, dtype=float) - xc, np.asarray(z, dtype=float) - zc])
        on_circle = np.mod(self.bottom + self.neutral_radius * np.arctan2(d[:, 0], -d[:, 1]), self.length)
        first, second = self._side(np.round(on_circle, 12))  # a corner: the side it starts
        a, b = self._direction(first), self._direction(second)
        cross_a = d[:, 0] * a[:, 1] - d[:, 1] * a[:, 0]
        cross_b = d[:, 0] * b[:, 1] - d[:, 1] * b[:, 0]
        t = np.clip(cross_a / (cross_a - cross_b), 0.0, 1.0)
        radius = np.linalg.norm(d, axis=1) / np.linalg.norm((1.0 - t)[:, None] * a + t[:, None] * b, axis=1)
        s = first + t * (second - first)
        if near_s is None:
            s = np.mod(s, self.length)
            s[np.isclose(s, self.length, rtol=0.0, atol=1e-12 * self.length)] = 0.0
        else:
            s = s + self.length * np.round((np.asarray(near_s, dtype=float) - s) / self.length)
        return np.column_stack([s, self.outer_radius - radius])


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
