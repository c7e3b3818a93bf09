"""Laminate theory and the resolution it drives: closed forms, and which case each scene is."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lcfilm.plan.fidelity import resolve
from lcfilm.plan.laminate import stack_response
from lcfilm.plan.resolution import curvature_estimate
from lcfilm.scene import Director, Geometry, InPlane, Material, Model, Ply, Scene, Supports, Temperature, Thickness
from lcfilm.validation import analytical

MATERIAL = Material(E_parallel=1000.0, E_perpendicular=1000.0, nu_parallel=0.3, nu_perpendicular=0.3)
H = 0.02
DT = 80.0
PAR, PERP = MATERIAL.strains(20.0 + DT)
POINT = np.array([[1.0, 0.0]])


def film(director: Director | None = None, layers=(), geometry=None, material=MATERIAL, fidelity="balanced") -> Scene:
    geometry = geometry or Geometry(shape="rectangle", length=20.0, width=2.0, thickness=Thickness(value=H))
    return Scene(geometry=geometry, director=director or Director(), layers=layers, material=material,
                 temperature=Temperature(start=20.0, end=20.0 + DT), supports=Supports(clamp="none"),
                 model=Model(fidelity=fidelity))


def curvature(scene: Scene) -> np.ndarray:
    return stack_response(scene, POINT, 20.0 + DT).curvature[0]


def test_splay_and_twisted_nematic_curvatures():
    """Splay: κ_xx = 12Δε/(π²h); twisted nematic −45° → 45°: pure twist κ_xy of the same size, for any ν."""
    expected = 12.0 * abs(PAR - PERP) / (math.pi**2 * H)
    splay = curvature(film(Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0)))
    assert splay[0, 0] == pytest.approx(expected, rel=1e-3)  # midpoint rule through the profile
    assert abs(splay[0, 1]) < 1e-9 and abs(splay[1, 1]) < 1e-9
    for nu in (0.0, 0.3, 0.45):
        material = Material(E_parallel=1000.0, E_perpendicular=1000.0, nu_parallel=nu, nu_perpendicular=nu)
        twist = curvature(film(Director(profile="twist", angle_bottom=-45.0, angle_top=45.0), material=material))
        assert twist[0, 1] == pytest.approx(expected, rel=1e-3)
        assert abs(twist[0, 0]) < 1e-9 * expected and abs(twist[1, 1]) < 1e-9 * expected


def test_bilayer_matches_timoshenko_with_unequal_plies():
    stiff = Material(E_parallel=3000.0, E_perpendicular=3000.0, nu_parallel=0.3, nu_perpendicular=0.3,
                     alpha_parallel=MATERIAL.alpha_parallel, alpha_perpendicular=MATERIAL.alpha_perpendicular)
    layers = (Ply(fraction=0.3, tilt=90.0, material=stiff), Ply(fraction=0.7, tilt=0.0, index=1))
    k = curvature(film(layers=layers))
    # Timoshenko: ply 1 (bottom, homeotropic) against ply 2 (top, planar), m = h1/h2, n = E1/E2.
    reference = analytical.timoshenko_curvature(H, PERP - PAR, thickness_ratio=0.3 / 0.7, modulus_ratio=3.0)
    assert k[0, 0] == pytest.approx(float(reference), rel=1e-9)


def test_in_plane_angle_rotates_the_tensor():
    """A uniform in-plane angle γ rotates the curvature tensor by γ: its principal direction follows."""
    base = curvature(film(Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0)))
    gamma = math.radians(30.0)
    rotated = curvature(film(Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0,
                                      in_plane=InPlane(pattern="uniform", angle=30.0))))
    R = np.array([[math.cos(gamma), -math.sin(gamma)], [math.sin(gamma), math.cos(gamma)]])
    np.testing.assert_allclose(rotated, R @ base @ R.T, atol=1e-9 * abs(base[0, 0]))


def test_resolution_cases_and_sizes():
    bilayer = film(layers=(Ply(fraction=0.5, tilt=90.0), Ply(fraction=0.5, tilt=0.0, index=1)))
    estimate = curvature_estimate(bilayer)
    assert estimate.case == "cylindrical"
    assert estimate.along_x == pytest.approx(abs(float(analytical.timoshenko_curvature(H, PERP - PAR))), rel=1e-9)
    assert estimate.along_y < 1e-9 * estimate.along_x

    square = film(Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0,
                           in_plane=InPlane(pattern="uniform", angle=45.0)),
                  geometry=Geometry(shape="rectangle", length=10.0, width=10.0, thickness=Thickness(value=H)))
    estimate = curvature_estimate(square)
    assert estimate.case == "bending"
    assert estimate.along_x == pytest.approx(estimate.along_y, rel=1e-9)
    disc = resolve(square)
    assert disc.model == "3d" and disc.size == pytest.approx(disc.size_across)  # no longer 2 cells across

    disk = film(Director(profile="uniform", in_plane=InPlane(pattern="azimuthal")),
                geometry=Geometry(shape="disk", radius=5.0, thickness=Thickness(value=H)))
    estimate = curvature_estimate(disk)
    assert estimate.case == "metric" and estimate.principal == 0.0
    # The cone's curvature a quarter of the radius from its tip: cot β / s with sin β = λ∥/λ⊥.
    beta = math.asin(math.sqrt(1 + 2 * PAR) / math.sqrt(1 + 2 * PERP))
    cone = 1.0 / (math.tan(beta) * 0.25 * 5.0)
    assert estimate.metric == pytest.approx(cone, rel=0.1)
    assert resolve(disk).cells_per_ply == (1,)  # a uniform director needs one cell through the thickness

    twisted = film(Director(profile="twist", angle_bottom=-45.0, angle_top=45.0))
    assert curvature_estimate(twisted).case == "bending"
    assert resolve(twisted).cells_per_ply == (8,)
    flat = film(Director(profile="uniform"))
    assert curvature_estimate(flat).case == "flat"
