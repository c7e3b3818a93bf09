"""Name the shape of a deformed film: fit a plane, cylinder, cone and helicoid to its mid-surface.

Each fit minimises the RMS orthogonal distance from the points to the surface with
``scipy.optimize.least_squares``, from a few deterministic starts built on the cloud's principal
directions; the best start is kept. While fitting, the cloud is centred on its centroid and scaled by its
extent (the diagonal of its bounding box), so the solver's tolerances are relative to the cloud's size;
results are reported in the cloud's units (mm). Axes are tilted from a start axis a0 by two components
along a frame perpendicular to it, a = (a0 + u e1 + v e2)/|…|, which has no pole singularity.

Distances (c a point on the axis, a the unit axis):

- plane: (p − c)·n, from the SVD (exact);
- cylinder: |(p − c) × a| − R;
- cone: with h = (p − c)·a and q = |p − c − h a|, q cos β − h sin β − δ, the exact distance to the nappe
  that opens along +a with half-angle β; its apex is c − (δ / sin β) a. Written about c rather than the
  apex, so that β → 0 (a cylinder of radius δ) and β → 90° (a plane) stay finite;
- helicoid: in the frame (x, y, z) of the axis, the ruling at height z is the line through the axis at angle
  ψ = τ z + φ. The fit minimises y cos ψ − x sin ψ, the distance to that line in the plane z = const (no
  wrapping: the line runs both ways through the axis); the reported residual divides it by √(1 + τ² r²),
  the surface's slope at radius r, which makes it the orthogonal distance to first order. (Fitting the
  latter would let a tight twist, sheets closer than the noise, fill space and fit anything.)

Selection (``fit_shape``). The kinds are nested: a plane is a cylinder with R → ∞, a cone with β → 90° or a
helicoid with τ → 0, and a cylinder is a cone with β → 0; so plane < cylinder < cone and plane < helicoid,
and in exact arithmetic a kind fits at least as well as the kinds it contains. The rule:

1. the plane, if its residual is below ``tolerance`` (default 1e-3 of the cloud's breadth: its spread along
   the second principal direction);
2. otherwise a kind is eligible when its residual is below CLEAR_FACTOR (0.5) times the residual of every
   kind it contains (residuals under ROUND_OFF × extent count as that floor, so that two exact fits do not
   compete on round-off); the plane is always eligible;
3. the eligible kind with the smallest residual (cone and helicoid are not nested: the residual decides).

Each fit screens all its starts for a few solver evaluations and converges only the best one (an exact fit
ends the screening), which keeps ``fit_shape`` near 0.1–0.5 s for a thousand points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import OptimizeResult, least_squares

CLEAR_FACTOR = 0.5  # a richer kind must halve the residual of every kind it contains
ROUND_OFF = 1e-6  # residuals below this fraction of the extent are treated as exact fits
CONTAINS = {"plane": (), "cylinder": ("plane",), "cone": ("plane", "cylinder"), "helicoid": ("plane",)}
_FAR = 1e2  # start radius (in extents) for a section that is a straight line: a plane-like cylinder
_STRAIGHT = 1e6  # a Kåsa radius beyond this many extents (or none) marks a straight section
_MIN_HALF_ANGLE = 1e-9  # keeps the cone's apex finite (at most ~1e9 extents away) when it is a cylinder
_EXACT = 1e-9  # scaled RMS at which a start has fitted to round-off: the other starts are not needed
_SCREEN_EVALUATIONS = 12  # every start gets this many; only the best one is then run to convergence
_SOLVER = {"method": "trf", "x_scale": "jac", "ftol": 1e-12, "xtol": 1e-12, "gtol": 1e-12}


@dataclass(frozen=True)
class SurfaceFit:
    kind: str  # plane | cylinder | cone | helicoid
    parameters: dict  # JSON-ready: lists and floats only
    residual: float  # RMS orthogonal distance, in the cloud's units (mm)

    def as_dict(self) -> dict:
        return {"kind": self.kind, **self.parameters, "residual": self.residual}


@dataclass(frozen=True)
class _Cloud:
    points: np.ndarray  # (p − centroid) / extent
    centroid: np.ndarray
    extent: float
    principal: np.ndarray  # rows: principal directions, largest spread first

    def position(self, scaled: np.ndarray) -> list:
        return (self.centroid + self.extent * scaled).tolist()


def _cloud(points, minimum: int) -> _Cloud:
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < minimum:
        raise ValueError(f"shape_fit: expected an (n, 3) point cloud with n >= {minimum}, got {points.shape}")
    centroid = points.mean(axis=0)
    extent = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    if extent == 0.0:
        raise ValueError("shape_fit: all points coincide")
    scaled = (points - centroid) / extent
    return _Cloud(scaled, centroid, extent, np.linalg.svd(scaled, full_matrices=False)[2])


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2)))


def _canonical(vector: np.ndarray) -> np.ndarray:
    """A direction defined up to sign, signed so that its largest component is positive (repeatable output)."""
    return vector if vector[np.argmax(np.abs(vector))] > 0 else -vector


def _frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """e1, e2 completing axis to a right-handed frame; e1 from the global axis least aligned with it."""
    helper = np.eye(3)[np.argmin(np.abs(axis))]
    e1 = helper - (helper @ axis) * axis
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _tilted(basis: np.ndarray, u: float, v: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The start axis basis[0] tilted by u e1 + v e2, and its frame (e1, e2) = basis[1:], which places the
    axis point (the basis is built once per start: the solver calls this at every evaluation)."""
    start, e1, e2 = basis
    axis = start + u * e1 + v * e2
    return axis / np.linalg.norm(axis), e1, e2


def _circle(points: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, float]:
    """Algebraic (Kåsa) circle through the projections on the plane ⊥ axis: a start, not a fit."""
    e1, e2 = _frame(axis)
    xy = np.column_stack([points @ e1, points @ e2])
    design = np.column_stack([2 * xy, np.ones(len(xy))])
    solution = np.linalg.lstsq(design, (xy**2).sum(axis=1), rcond=None)[0]
    centre = solution[:2]
    radius = float(np.sqrt(max(solution[2] + centre @ centre, 0.0)))
    if not np.isfinite(radius) or radius > _STRAIGHT or radius == 0.0:
        # A straight section (a plane-like cloud): a large circle bulging along the section's normal.
        spread = xy - xy.mean(axis=0)
        normal = np.linalg.svd(spread, full_matrices=False)[2][-1]
        centre, radius = xy.mean(axis=0) + _FAR * normal, _FAR
    return centre[0] * e1 + centre[1] * e2, radius


def _solve(distances, starts: list[tuple[np.ndarray, np.ndarray]], points: np.ndarray) -> OptimizeResult:
    """Screen every (start axis, x0) briefly, then converge the most promising: most starts are far off and
    would otherwise spend the whole budget; an exact fit ends the search."""
    screened = []
    for axis, x0 in starts:
        basis = np.array([axis, *_frame(axis)])
        result = least_squares(distances, x0, args=(points, basis), max_nfev=_SCREEN_EVALUATIONS, **_SOLVER)
        result.basis = basis
        screened.append(result)
        if _rms(result.fun) < _EXACT:
            break
    best = min(screened, key=lambda result: result.cost)
    if best.status == 0:  # the screening budget ran out before convergence
        basis = best.basis
        best = least_squares(distances, best.x, args=(points, basis), max_nfev=200, **_SOLVER)
        best.basis = basis
    return best


def _plane(cloud: _Cloud) -> SurfaceFit:
    normal = cloud.principal[-1]  # total least squares: the least principal direction, through the centroid
    residual = cloud.extent * _rms(cloud.points @ normal)
    return SurfaceFit("plane", {"normal": _canonical(normal).tolist(), "point": cloud.centroid.tolist()}, residual)


def _cylinder_distances(x: np.ndarray, points: np.ndarray, basis: np.ndarray) -> np.ndarray:
    axis, e1, e2 = _tilted(basis, x[0], x[1])
    centre = x[2] * e1 + x[3] * e2
    return np.linalg.norm(np.cross(points - centre, axis), axis=1) - x[4]


def _cylinder(cloud: _Cloud) -> tuple[SurfaceFit, tuple[np.ndarray, np.ndarray]]:
    """Starts along each principal direction (a rolled film's axis may be any of the three); also returns the
    fitted axis and axis point in the scaled frame, a start for the cone."""
    starts = []
    for axis in cloud.principal:
        centre, radius = _circle(cloud.points, axis)
        e1, e2 = _frame(axis)
        starts.append((axis, np.array([0.0, 0.0, centre @ e1, centre @ e2, radius])))
    result = _solve(_cylinder_distances, starts, cloud.points)
    axis, e1, e2 = _tilted(result.basis, *result.x[:2])
    centre = result.x[2] * e1 + result.x[3] * e2
    closest = centre - (centre @ axis) * axis  # the axis point nearest the centroid (the origin here)
    parameters = {"axis": _canonical(axis).tolist(), "point": cloud.position(closest),
                  "radius": cloud.extent * abs(float(result.x[4]))}
    return SurfaceFit("cylinder", parameters, cloud.extent * _rms(result.fun)), (axis, centre)


def _cone_distances(x: np.ndarray, points: np.ndarray, basis: np.ndarray) -> np.ndarray:
    axis, e1, e2 = _tilted(basis, x[0], x[1])
    d = points - (x[2] * e1 + x[3] * e2)
    h = d @ axis
    q = np.linalg.norm(d - h[:, None] * axis, axis=1)
    return q * np.cos(x[5]) - h * np.sin(x[5]) - x[4]


def _cone_start(points: np.ndarray, axis: np.ndarray, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axis (oriented into the opening) and x0 from the line that best fits (height, distance to axis)."""
    d = points - centre
    h = d @ axis
    q = np.linalg.norm(d - h[:, None] * axis, axis=1)
    mean = np.array([h.mean(), q.mean()])
    normal = np.linalg.svd(np.column_stack([h, q]) - mean, full_matrices=False)[2][-1]
    normal = normal if normal[1] >= 0 else -normal
    if normal[0] > 0:  # q shrinks along +axis: the cone opens the other way
        axis, normal, mean = -axis, normal * np.array([-1.0, 1.0]), mean * np.array([-1.0, 1.0])
    half_angle = float(np.clip(np.arctan2(-normal[0], normal[1]), 1e-3, np.pi / 2 - 1e-3))
    e1, e2 = _frame(axis)
    offset = float(np.cos(half_angle) * mean[1] - np.sin(half_angle) * mean[0])
    return axis, np.array([0.0, 0.0, centre @ e1, centre @ e2, offset, half_angle])


def _cone(cloud: _Cloud, cylinder_axis: tuple[np.ndarray, np.ndarray]) -> SurfaceFit:
    """Starts: each principal direction (a shallow cone's axis is the plane normal, a slim cone's the longest
    direction) with the Kåsa centre of the projections, and the fitted cylinder's axis."""
    starts = [(axis, _circle(cloud.points, axis)[0]) for axis in cloud.principal[::-1]] + [cylinder_axis]
    result = _solve(_cone_distances, [_cone_start(cloud.points, *start) for start in starts], cloud.points)
    axis, e1, e2 = _tilted(result.basis, *result.x[:2])
    # β is left free (bounds slow the trust region down near them): β + π is the same cone with −δ, and
    # β in (π/2, π) the cone with π − β about −a and −δ; bring it back to [0, π/2].
    turns, half_angle = divmod(float(result.x[5]), np.pi)
    offset = float(result.x[4]) * (-1.0) ** turns
    if half_angle > np.pi / 2:
        half_angle, axis, offset = np.pi - half_angle, -axis, -offset
    apex = result.x[2] * e1 + result.x[3] * e2 - offset / np.sin(max(half_angle, _MIN_HALF_ANGLE)) * axis
    beta = float(np.degrees(half_angle))
    parameters = {"apex": cloud.position(apex), "axis": axis.tolist(), "half_angle_deg": beta,
                  "rise_angle_deg": 90.0 - beta}
    return SurfaceFit("cone", parameters, cloud.extent * _rms(result.fun))


def _helicoid_frame(basis: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Axis, the right-handed frame (f1, f2) ⊥ it that follows it smoothly as it tilts, and the axis point."""
    axis, e1, e2 = _tilted(basis, x[0], x[1])
    f1 = e1 - (e1 @ axis) * axis
    f1 /= np.linalg.norm(f1)
    return axis, f1, np.cross(axis, f1), x[2] * e1 + x[3] * e2


def _helicoid_distances(x: np.ndarray, points: np.ndarray, basis: np.ndarray, slope: bool = False) -> np.ndarray:
    """Distance to the ruling at the point's height, in the plane ⊥ axis (fitted); with ``slope``, divided by
    √(1 + τ² r²): the orthogonal distance to first order (reported)."""
    axis, f1, f2, centre = _helicoid_frame(basis, x)
    d = points - centre
    z, u, v = d @ axis, d @ f1, d @ f2
    ruling = x[4] * z + x[5]
    across = v * np.cos(ruling) - u * np.sin(ruling)
    return across / np.sqrt(1.0 + x[4] ** 2 * (u**2 + v**2)) if slope else across


def _helicoid_start(points: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """τ and φ from a line fitted to the ruling angle of slices along the axis (axis through the centroid)."""
    e1, e2 = _frame(axis)
    z, u, v = points @ axis, points @ e1, points @ e2
    slices = np.array_split(np.argsort(z), int(np.clip(len(points) // 20, 4, 40)))
    # The principal direction of each slice, taken about the axis (the ruling passes through it); angles
    # of lines are defined mod π, hence the doubled angle for unwrapping.
    doubled = [np.arctan2(2 * u[i] @ v[i], u[i] @ u[i] - v[i] @ v[i]) for i in slices]
    heights = [z[i].mean() for i in slices]
    twist, phase = np.polyfit(heights, 0.5 * np.unwrap(doubled), 1)
    return axis, np.array([0.0, 0.0, 0.0, 0.0, twist, phase])


def _helicoid(cloud: _Cloud) -> SurfaceFit:
    """Straight helicoid; starts along each principal direction (a twisted strip's axis is its longest).

    ``phase`` is the angle of the ruling through ``point``, from e1 towards axis × e1 in [0, π), e1 being the
    global axis least aligned with ``axis`` made perpendicular to it; ``ruling`` is that line's direction.
    """
    starts = [_helicoid_start(cloud.points, axis) for axis in cloud.principal]
    result = _solve(_helicoid_distances, starts, cloud.points)
    axis, f1, f2, centre = _helicoid_frame(result.basis, result.x)
    twist = float(result.x[4])
    shift = -(centre @ axis)  # from the fitted axis point to the one nearest the centroid
    angle = twist * shift + result.x[5]
    ruling = np.cos(angle) * f1 + np.sin(angle) * f2
    point = cloud.position(centre + shift * axis)
    axis = _canonical(axis)  # the twist's sign does not depend on the axis's (a helicoid's hand is its own)
    e1, e2 = _frame(axis)
    phase = float(np.arctan2(ruling @ e2, ruling @ e1) % np.pi)
    parameters = {"axis": axis.tolist(), "point": point, "twist_rate": twist / cloud.extent, "phase": phase,
                  "ruling": _canonical(ruling).tolist()}
    distances = _helicoid_distances(result.x, cloud.points, result.basis, slope=True)
    return SurfaceFit("helicoid", parameters, cloud.extent * _rms(distances))


def fit_plane(points) -> SurfaceFit:
    """Total least squares plane through the centroid."""
    return _plane(_cloud(points, 3))


def fit_cylinder(points) -> SurfaceFit:
    return _cylinder(_cloud(points, 5))[0]


def fit_cone(points) -> SurfaceFit:
    cloud = _cloud(points, 6)
    return _cone(cloud, _cylinder(cloud)[1])


def fit_helicoid(points) -> SurfaceFit:
    return _helicoid(_cloud(points, 6))


def fit_shape(points, tolerance: float | None = None) -> dict:
    """Fit every kind and name the shape by the rule in the module docstring; JSON-ready."""
    cloud = _cloud(points, 6)
    cylinder, cylinder_axis = _cylinder(cloud)
    fits = {fit.kind: fit for fit in (_plane(cloud), cylinder, _cone(cloud, cylinder_axis), _helicoid(cloud))}
    if tolerance is None:  # relative to the cloud's breadth: a narrow ribbon's twist is no plane
        breadth = np.ptp(cloud.points @ cloud.principal[1]) * cloud.extent
        tolerance = 1e-3 * breadth
    tolerance = float(tolerance)
    floor = ROUND_OFF * cloud.extent

    def clearly_better(kind: str) -> bool:
        residual = max(fits[kind].residual, floor)
        return all(residual < CLEAR_FACTOR * max(fits[simpler].residual, floor) for simpler in CONTAINS[kind])

    if fits["plane"].residual < tolerance:
        best = fits["plane"]
    else:
        best = min((fit for kind, fit in fits.items() if clearly_better(kind)), key=lambda fit: fit.residual)
    return {**best.as_dict(), "candidates": {kind: {"residual": fit.residual} for kind, fit in fits.items()}}


def cross_section_rotation(left: np.ndarray, right: np.ndarray, s: np.ndarray) -> dict:
    """Twist of a strip: rotation of its cross-section (right − left) about the centerline's tangent.

    The angle is measured against a rotation-minimising (parallel-transported) frame: each step carries
    the previous cross-section direction to the next point by the smallest rotation that takes one
    tangent to the next, and the signed angle (right-handed about the tangent) from it to the actual
    cross-section is added up. Bending alone (even into a ring) then gives 0 and a helicoid gives τ s.
    Steps must turn the cross-section by less than π. Returns the angle from 0 at s[0] and its
    least-squares slope, the twist rate (rad per unit of s).
    """
    left, right, s = np.asarray(left, dtype=float), np.asarray(right, dtype=float), np.asarray(s, dtype=float)
    tangent = np.gradient(0.5 * (left + right), s, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    section = right - left
    section -= np.einsum("ij,ij->i", section, tangent)[:, None] * tangent  # its part ⊥ the tangent
    section /= np.linalg.norm(section, axis=1)[:, None]
    before, after = tangent[:-1], tangent[1:]
    k = np.cross(before, after)  # sin(turn) × turn axis
    cos_turn = np.einsum("ij,ij->i", before, after)
    v = section[:-1]
    # Rodrigues with k unnormalised: R v = v cos + k × v + k (k·v) / (1 + cos), no division by sin.
    carried = (v * cos_turn[:, None] + np.cross(k, v)
               + k * (np.einsum("ij,ij->i", k, v) / (1.0 + cos_turn))[:, None])
    target = section[1:]
    step = np.arctan2(np.einsum("ij,ij->i", np.cross(carried, target), after),
                      np.einsum("ij,ij->i", carried, target))
    angle = np.concatenate([[0.0], np.cumsum(step)])
    return {"s": s.tolist(), "angle": angle.tolist(), "twist_rate": float(np.polyfit(s, angle, 1)[0])}
