"""How sharply a scene can bend, and in which directions: the input to the mesh sizes.

Two mechanisms shape a film, and each sets its own curvature scale:

- **Bending of the local stack**: a director that varies through the thickness
  gives each point a natural curvature tensor (``laminate.stack_response``).
  A cell aligned with x sees the film's normal turn at the rate
  √(κ_xx² + κ_xy²) per unit length along x, and √(κ_xy² + κ_yy²) along y;
  these set the cell sizes in both directions.
- **Metric incompatibility**: an in-plane pattern (azimuthal, radial, any
  γ(x, y)) with a membrane strain anisotropy Δm asks for a metric that no
  flat sheet has, and the film buckles into cones, anticones or saddles.
  Their curvature scales as √(2 Δm) |∇γ| (the azimuthal disk's cone has
  1/r_c = cot β / s with cot β ≈ √(2 Δm) and |∇γ| = 1/r). The pattern's own
  singularities (a cone's tip) cannot be resolved by any mesh, so |∇γ| is
  counted only out to a quarter of the outline's extent from them.

Both are maxima over the whole outline (sampled) and over the whole
temperature programme.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..scene import Geometry, Scene
from .director import in_plane_angle
from .laminate import principal, stack_response, uniform_through_thickness

ONE_AXIS = 1e-6  # relative size below which a curvature component counts as absent
# Bending counts as about y alone when κ_xy and κ_yy stay below this share of the largest curvature (the
# anisotropic plies' Poisson coupling gives a free plate a κ_yy of ~1e-3 κ_xx, which a strip never shows).
CROSS_BENDING = 1e-2
SAMPLES_PER_SIDE = 15


@dataclass(frozen=True)
class CurvatureEstimate:
    along_x: float  # largest rate of turn of the normal moving along x (1/mm)
    along_y: float
    principal: float  # largest principal natural curvature of the stack (1/mm)
    metric: float  # curvature scale of the metric-driven shape (1/mm), 0 without an in-plane pattern
    case: str  # flat | cylindrical | bending | metric | bending+metric
    reason: str
    through_thickness: str  # why the profile gets the cells it gets

    @property
    def largest(self) -> float:
        return max(self.along_x, self.along_y, self.metric)

    def describe(self) -> dict:
        return {"case": self.case, "reason": self.reason, "along_x": self.along_x, "along_y": self.along_y,
                "principal": self.principal, "metric": self.metric, "through_thickness": self.through_thickness}


def inside(geometry: Geometry, xy: np.ndarray) -> np.ndarray:
    """Mask of the points inside the outline (boundary included)."""
    x, y = xy[:, 0], xy[:, 1]
    eps = 1e-9 * max(1.0, float(np.abs(xy).max()))
    if geometry.is_strip:
        return (x >= -eps) & (x <= geometry.length + eps) & (np.abs(y) <= 0.5 * geometry.width + eps)
    r = np.hypot(x, y)
    if geometry.shape == "disk":
        return r <= geometry.radius + eps
    if geometry.shape == "sector":
        angle = np.mod(np.arctan2(y, x), 2 * np.pi)
        return (r <= geometry.radius + eps) & ((angle <= math.radians(geometry.angle) + 1e-9) | (r <= eps))
    v = np.array(geometry.vertices)
    crossings = np.zeros(len(xy), dtype=bool)  # even–odd rule
    for (x0, y0), (x1, y1) in zip(v, np.roll(v, -1, axis=0)):
        straddles = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        crossings ^= straddles & (x < x_cross)
    return crossings


def bounding_box(geometry: Geometry) -> tuple[float, float, float, float]:
    """(x_min, x_max, y_min, y_max) of the outline (a ring's: its flat strip's)."""
    if geometry.is_strip:
        return (0.0, geometry.length, -0.5 * geometry.width, 0.5 * geometry.width)
    if geometry.shape == "polygon":
        v = np.array(geometry.vertices)
        return (v[:, 0].min(), v[:, 0].max(), v[:, 1].min(), v[:, 1].max())
    if geometry.shape == "disk":
        return (-geometry.radius, geometry.radius, -geometry.radius, geometry.radius)
    angles = np.radians(np.linspace(0.0, geometry.angle, 721))
    x = np.concatenate([[0.0], geometry.radius * np.cos(angles)])  # the apex and the arc
    y = np.concatenate([[0.0], geometry.radius * np.sin(angles)])
    return (x.min(), x.max(), y.min(), y.max())


def outline_span(geometry: Geometry) -> float:
    """The outline's smaller bounding-box side: the length a level's minimum cell count spans."""
    x0, x1, y0, y1 = bounding_box(geometry)
    return float(min(x1 - x0, y1 - y0))


def sample_points(geometry: Geometry, count: int = SAMPLES_PER_SIDE) -> np.ndarray:
    """A grid of points inside the outline, from its bounding box (edges nudged inside)."""
    box = bounding_box(geometry)
    t = np.linspace(0.0, 1.0, count) * (1 - 2e-6) + 1e-6
    x, y = np.meshgrid(box[0] + t * (box[1] - box[0]), box[2] + t * (box[3] - box[2]))
    xy = np.column_stack([x.ravel(), y.ravel()])
    return xy[inside(geometry, xy)]


def _temperatures(scene: Scene) -> np.ndarray:
    """The programme's temperatures, start and end included (cooling from a hot start bends too)."""
    return np.linspace(*scene.temperature.span, 11)


def pattern_gradient(scene: Scene, xy: np.ndarray) -> np.ndarray:
    """|∇γ| (1/mm) of the in-plane pattern at points, capped at 4 / extent (a pattern's singular point
    counts as if it were a quarter of the extent away). Differences of the doubled angle, so a line
    field's ±180° ambiguity does not matter."""
    pattern = scene.director.in_plane
    if pattern.pattern == "uniform":
        return np.zeros(len(xy))
    extent = scene.geometry.in_plane_extent()
    step = 1e-5 * extent

    def doubled(p):
        g = 2.0 * in_plane_angle(pattern, p[:, 0], p[:, 1])
        return np.column_stack([np.cos(g), np.sin(g)])

    dx = (doubled(xy + [step, 0.0]) - doubled(xy - [step, 0.0])) / (2 * step)
    dy = (doubled(xy + [0.0, step]) - doubled(xy - [0.0, step])) / (2 * step)
    rate = 0.5 * np.sqrt((dx**2).sum(axis=1) + (dy**2).sum(axis=1))
    return np.minimum(rate, 4.0 / extent)


def curvature_estimate(scene: Scene) -> CurvatureEstimate:
    """The scene's curvature scales over its outline and temperature programme (see the module text)."""
    geometry = scene.geometry
    xy = sample_points(geometry)
    gradient = pattern_gradient(scene, xy)
    along_x = along_y = largest_principal = metric = 0.0
    off_axis = 0.0  # largest |κ_xy| or |κ_yy|: zero when the bending is cylindrical about y
    scale = 0.0  # max |ε| / h: the curvature the largest free strain could give (round-off below it)
    for T in _temperatures(scene):
        response = stack_response(scene, xy, float(T))
        k = response.curvature
        along_x = max(along_x, float(np.sqrt(k[:, 0, 0] ** 2 + k[:, 0, 1] ** 2).max()))
        along_y = max(along_y, float(np.sqrt(k[:, 0, 1] ** 2 + k[:, 1, 1] ** 2).max()))
        off_axis = max(off_axis, float(np.maximum(np.abs(k[:, 0, 1]), np.abs(k[:, 1, 1])).max()))
        largest_principal = max(largest_principal, float(np.abs(principal(k)[0][:, 0]).max()))
        values = np.linalg.eigvalsh(response.membrane)
        anisotropy = values[:, 1] - values[:, 0]
        metric = max(metric, float((np.sqrt(2.0 * anisotropy) * gradient).max()))
        strains = [abs(e) for i in range(len(scene.plies)) for e in scene.ply_material(i).strains(float(T))]
        scale = max(scale, max(strains) / geometry.thickness.minimum())
    bending = largest_principal > ONE_AXIS * scale  # round-off aside
    largest_principal = largest_principal if bending else 0.0
    patterned = metric > ONE_AXIS * max(largest_principal, 1e-300)
    cylindrical = (geometry.is_strip and not patterned and bending
                   and off_axis <= CROSS_BENDING * largest_principal)
    if not bending and metric == 0.0:
        case, reason = "flat", "no natural curvature: the director does not vary through the thickness or in the plane"
    elif cylindrical:
        case, reason = "cylindrical", (f"the stack bends about y only, everywhere (κ_xy, κ_yy < {CROSS_BENDING:g} κ): "
                                       "a few cells across the width")
    elif patterned and largest_principal <= ONE_AXIS * metric:
        case, reason = "metric", ("the in-plane pattern makes the flat metric incompatible (cone, anticone or "
                                  "saddle); the stack itself does not bend")
    elif patterned:
        case, reason = "bending+metric", "the stack bends and the in-plane pattern makes the metric incompatible"
    else:
        case, reason = "bending", ("the stack bends in both directions (twist or a director off the x–z plane): "
                                   "sizes from the curvature along x and along y")
    if scene.layers:
        through = "one cell per ply: each ply's director is uniform"
    elif uniform_through_thickness(scene):
        through = "one cell: the director does not vary through the thickness"
    else:
        through = "a continuous profile: the level's staircase of cells"
    return CurvatureEstimate(along_x=along_x, along_y=along_y, principal=largest_principal, metric=metric,
                             case=case, reason=reason, through_thickness=through)
