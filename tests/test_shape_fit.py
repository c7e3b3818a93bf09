"""Surface fits and shape naming on synthetic clouds with known parameters.

Every cloud is moved by one arbitrary rigid motion (so no fit can lean on the coordinate axes) and is
tested exact and with seeded isotropic Gaussian noise σ = 1e-4 mm on every coordinate.

Tolerances. Exact clouds are fitted to round-off (errors seen ~1e-15; the solver's tolerances are 1e-12
of the extent), so they must match to 1e-9. With noise a parameter's error is about σ / (lever arm × √N)
times a conditioning factor: e.g. τ over a 1 mm wide, 10 mm long strip of 720 points, 1e-4 / (0.3 × 2.9 ×
27) ≈ 4e-6 rad/mm, which is what is seen. Each noisy tolerance is ~10 times the error seen (quoted beside
it). The RMS residual of a good fit is σ within 15 % (the sample RMS of N ≥ 400 normal components has a
relative spread 1/√(2N) ≤ 3.5 %).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lcfilm.post.shape_fit import cross_section_rotation, fit_cone, fit_cylinder, fit_helicoid, fit_plane, fit_shape

ROTATION = Rotation.from_rotvec([0.7, -1.1, 0.4]).as_matrix()
SHIFT = np.array([3.0, -2.0, 1.5])
NOISE = 1e-4
EXACT, NOISY = 0.0, NOISE


def placed(local: np.ndarray, noise: float = 0.0, seed: int = 3) -> np.ndarray:
    """Local coordinates moved by the fixed rigid motion, plus seeded noise."""
    points = local @ ROTATION.T + SHIFT
    return points + noise * np.random.default_rng(seed).standard_normal(points.shape)


def world(direction) -> np.ndarray:
    return ROTATION @ np.asarray(direction, dtype=float)


def grid(first: tuple, second: tuple, counts: tuple) -> tuple[np.ndarray, np.ndarray]:
    a, b = np.meshgrid(np.linspace(*first, counts[0]), np.linspace(*second, counts[1]), indexing="ij")
    return a.ravel(), b.ravel()


def plane_cloud() -> np.ndarray:
    x, y = grid((-2, 2), (-1, 3), (20, 20))
    return np.column_stack([x, y, np.zeros_like(x)])


def cylinder_cloud(radius: float = 2.0, arc: float = np.pi / 2, length: float = 5.0) -> np.ndarray:
    angle, z = grid((-arc / 2, arc / 2), (0, length), (20, 25))
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle), z])


def cone_cloud(half_angle_deg: float, slant: tuple, azimuth: tuple, counts: tuple) -> np.ndarray:
    """Apex at the origin, axis +z: a point at slant distance ρ has height ρ cos β, radius ρ sin β."""
    rho, angle = grid(slant, azimuth, counts)
    beta = np.radians(half_angle_deg)
    return np.column_stack([rho * np.sin(beta) * np.cos(angle), rho * np.sin(beta) * np.sin(angle),
                            rho * np.cos(beta)])


def helicoid_strip(twist: float, width: float = 1.0, length: float = 10.0, counts: tuple = (9, 80)):
    across, z = grid((-width / 2, width / 2), (0, length), counts)
    return np.column_stack([across * np.cos(twist * z), across * np.sin(twist * z), z])


def distance_to_line(point, through, direction) -> float:
    return float(np.linalg.norm(np.cross(np.asarray(point) - through, direction)))


def line_angle(first, second) -> float:
    """Angle between two directions taken up to sign, rad (atan2 keeps small angles accurate)."""
    return float(np.arctan2(np.linalg.norm(np.cross(first, second)), abs(np.dot(first, second))))


def bound(noise: float, noisy: float) -> float:
    return 1e-9 if noise == 0 else noisy


@pytest.mark.parametrize("noise", [EXACT, NOISY])
def test_plane(noise):
    points = placed(plane_cloud(), noise)
    fit = fit_plane(points)
    normal = world([0, 0, 1])
    assert line_angle(fit.parameters["normal"], normal) < bound(noise, 1e-4)  # seen 4e-6 rad
    assert abs(np.dot(np.asarray(fit.parameters["point"]) - SHIFT, normal)) < bound(noise, 5e-5)  # seen 4e-6
    assert fit.residual == pytest.approx(noise, rel=0.15, abs=1e-12)
    assert fit_shape(points)["kind"] == "plane"


@pytest.mark.parametrize("noise", [EXACT, NOISY])
def test_cylinder_patch(noise):
    points = placed(cylinder_cloud(), noise)
    result = fit_shape(points)
    assert result["kind"] == "cylinder"
    axis = world([0, 0, 1])
    assert line_angle(result["axis"], axis) < bound(noise, 1e-4)  # seen 7e-6 rad
    assert result["radius"] == pytest.approx(2.0, abs=bound(noise, 2e-4))  # seen 1.5e-5 mm
    assert distance_to_line(result["point"], SHIFT, axis) < bound(noise, 2e-4)  # seen 1.6e-5 mm
    # The axis point nearest the centroid: half way along the patch.
    assert np.dot(np.asarray(result["point"]) - SHIFT, axis) == pytest.approx(2.5, abs=bound(noise, 5e-5))
    assert result["residual"] == pytest.approx(noise, rel=0.15, abs=1e-12)


CONES = {
    # A shallow Modes–Warner cone from a +1 defect: the whole disc between slant 1.5 and 4 mm.
    "shallow": (76.0, (1.5, 4.0), (0, 2 * np.pi), (16, 40)),
    # A slim cone, and only half of it around the axis: the centroid is off the axis.
    "slim half": (20.0, (2.0, 6.0), (0, np.pi), (20, 30)),
}


@pytest.mark.parametrize("noise", [EXACT, NOISY])
@pytest.mark.parametrize("name", CONES)
def test_cone(name, noise):
    half_angle, *shape = CONES[name]
    points = placed(cone_cloud(half_angle, *shape), noise)
    result = fit_shape(points)
    assert result["kind"] == "cone"
    # Exact to 1e-9° (the brief asks < 0.05°); with noise seen 3e-4° (shallow), 2e-5° (slim).
    assert result["half_angle_deg"] == pytest.approx(half_angle, abs=bound(noise, 3e-3))
    assert result["rise_angle_deg"] == pytest.approx(90.0 - half_angle, abs=bound(noise, 3e-3))
    # The axis is signed: from the apex into the opening, towards the points.
    assert np.dot(result["axis"], world([0, 0, 1])) > 0
    assert line_angle(result["axis"], world([0, 0, 1])) < bound(noise, 1e-4)  # seen 1.3e-5 rad
    assert np.dot(points.mean(axis=0) - result["apex"], result["axis"]) > 0
    # The apex lies outside the points (the disc's hole, the half cone's tip): seen 1.8e-4 mm at most.
    assert np.linalg.norm(np.asarray(result["apex"]) - SHIFT) < bound(noise, 2e-3)
    assert result["residual"] == pytest.approx(noise, rel=0.15, abs=1e-12)


@pytest.mark.parametrize("twist", [0.5, -0.5])
@pytest.mark.parametrize("noise", [EXACT, NOISY])
def test_helicoid(twist, noise):
    points = placed(helicoid_strip(twist), noise)
    result = fit_shape(points)
    assert result["kind"] == "helicoid"
    axis = world([0, 0, 1])
    # The twist's sign is the helicoid's hand, whatever the sign of the fitted axis.
    assert result["twist_rate"] == pytest.approx(twist, abs=bound(noise, 5e-5))  # seen 4e-6 rad/mm
    assert line_angle(result["axis"], axis) < bound(noise, 2e-5)  # seen 1.6e-6 rad
    assert distance_to_line(result["point"], SHIFT, axis) < bound(noise, 1e-4)  # seen 8e-6 mm
    # The axis point nearest the centroid is mid-length, where the ruling has turned by 5 τ.
    assert np.dot(np.asarray(result["point"]) - SHIFT, axis) == pytest.approx(5.0, abs=bound(noise, 5e-5))
    ruling = world([np.cos(5 * twist), np.sin(5 * twist), 0])
    assert line_angle(result["ruling"], ruling) < bound(noise, 1e-4)  # seen 1e-5 rad
    assert 0 <= result["phase"] < np.pi
    assert result["residual"] == pytest.approx(noise, rel=0.15, abs=1e-12)


def test_a_nearly_flat_film_is_a_plane():
    """A 5 mm patch of a cylinder of radius 5 m: sagitta 6e-4 mm, under 1e-3 of the extent (7 mm)."""
    points = placed(cylinder_cloud(radius=5000.0, arc=5.0 / 5000.0, length=5.0), NOISE)
    result = fit_shape(points)
    assert result["kind"] == "plane"
    assert result["candidates"]["plane"]["residual"] < 1e-3 * 7.0


def test_without_a_tolerance_a_noisy_plane_stays_a_plane():
    """Every kind contains the plane and fits its noise a little better: none halves the residual."""
    result = fit_shape(placed(plane_cloud(), NOISE), tolerance=0.0)
    assert result["kind"] == "plane"
    assert all(candidate["residual"] > 0.5 * result["residual"] for candidate in result["candidates"].values())


def test_a_cone_with_a_distant_apex_is_a_cylinder():
    """β = 0.002° (apex 57 m away): over 5 mm the radius grows by 1.7e-4 mm, which the cone fits and the
    cylinder cannot, but that is within the noise: the cone does not halve the residual."""
    angle, z = grid((-np.pi / 4, np.pi / 4), (0, 5.0), (20, 25))
    radius = 2.0 + z * np.tan(np.radians(0.002))
    result = fit_shape(placed(np.column_stack([radius * np.cos(angle), radius * np.sin(angle), z]), NOISE),
                       tolerance=0.0)
    assert result["kind"] == "cylinder"
    assert result["candidates"]["cone"]["residual"] < result["residual"]


def test_a_slightly_twisted_strip_without_a_tolerance_is_a_plane():
    """τ = 1e-5 rad/mm: the twist moves the edges by ~2e-5 mm, well inside the noise."""
    result = fit_shape(placed(helicoid_strip(1e-5), NOISE), tolerance=0.0)
    assert result["kind"] == "plane"


def test_fit_shape_reports_the_chosen_fit():
    """fit_shape's parameters are those of the kind's own fit (same starts, same solver: identical)."""
    clouds = {fit_cylinder: cylinder_cloud(), fit_cone: cone_cloud(*CONES["shallow"]),
              fit_helicoid: helicoid_strip(0.5)}
    for fit, local in clouds.items():
        points = placed(local)
        result = fit_shape(points)
        assert fit(points).as_dict() == {key: value for key, value in result.items() if key != "candidates"}


def test_results_are_json():
    result = fit_shape(placed(cone_cloud(76.0, (1.5, 4.0), (0, 2 * np.pi), (10, 24)), NOISE))
    assert json.loads(json.dumps(result, allow_nan=False)) == result
    assert set(result["candidates"]) == {"plane", "cylinder", "cone", "helicoid"}


def test_a_cloud_that_cannot_be_fitted_is_refused():
    with pytest.raises(ValueError, match="point cloud"):
        fit_shape(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="coincide"):
        fit_shape(np.ones((10, 3)))


def strip_edges(centre: np.ndarray, section: np.ndarray, width: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    return placed(centre - 0.5 * width * section), placed(centre + 0.5 * width * section)


def test_a_twisted_strip_turns_its_cross_section_at_the_twist_rate():
    s = np.linspace(0.0, 10.0, 201)
    twist = 0.5
    centre = np.column_stack([np.zeros_like(s), np.zeros_like(s), s])
    section = np.column_stack([np.cos(twist * s), np.sin(twist * s), np.zeros_like(s)])
    left, right = strip_edges(centre, section)
    result = cross_section_rotation(left, right, s)
    assert result["twist_rate"] == pytest.approx(twist, rel=1e-10)
    np.testing.assert_allclose(result["angle"], twist * s, atol=1e-10)
    # Swapping the edges or running the strip backwards keeps the hand of the twist.
    assert cross_section_rotation(right, left, s)["twist_rate"] == pytest.approx(twist, rel=1e-10)
    assert cross_section_rotation(left[::-1], right[::-1], s)["twist_rate"] == pytest.approx(twist, rel=1e-10)


def ring(s: np.ndarray, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A centerline rolled into a circle in the x–z plane: position, principal normal, binormal."""
    angle = s / radius
    centre = radius * np.column_stack([np.sin(angle), np.zeros_like(s), 1 - np.cos(angle)])
    normal = np.column_stack([-np.sin(angle), np.zeros_like(s), np.cos(angle)])
    binormal = np.tile([0.0, -1.0, 0.0], (len(s), 1))  # tangent × normal
    return centre, normal, binormal


@pytest.mark.parametrize("across", ["binormal", "normal"])
def test_a_strip_bent_into_a_ring_is_not_twisted(across):
    """Rolled 5 rad (a film rolled about its width: cross-section along the binormal) or bent in its own
    plane (cross-section along the principal normal): the transported frame follows, the angle stays 0."""
    s = np.linspace(0.0, 5.0, 251)
    centre, normal, binormal = ring(s)
    left, right = strip_edges(centre, binormal if across == "binormal" else normal)
    result = cross_section_rotation(left, right, s)
    np.testing.assert_allclose(result["angle"], 0.0, atol=1e-10)
    assert result["twist_rate"] == pytest.approx(0.0, abs=1e-10)


def test_a_twisted_ring_shows_only_its_twist():
    """Bent 5 rad and twisted at 0.3 rad/mm: rotation by α about the tangent t takes b to b cos α + (t × b)
    sin α = b cos α − n sin α. The discrete tangents (one-sided at the ends) cost 9e-7 rad with 501 points."""
    s = np.linspace(0.0, 5.0, 501)
    twist = 0.3
    centre, normal, binormal = ring(s)
    section = np.cos(twist * s)[:, None] * binormal - np.sin(twist * s)[:, None] * normal
    result = cross_section_rotation(*strip_edges(centre, section), s)
    np.testing.assert_allclose(result["angle"], twist * s, atol=1e-5)
    assert result["twist_rate"] == pytest.approx(twist, rel=1e-6)  # seen 7e-9
    assert result["s"] == s.tolist()
