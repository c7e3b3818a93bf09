"""The closed-form references agree with each other where they overlap."""

import math

import numpy as np
import pytest

from lcfilm.validation.analytical import (
    finite_strain_laminate_curvature,
    laminate_curvature,
    splay_curvature,
    tapered_spiral_rotation,
    timoshenko_curvature,
    timoshenko_radius_equal_plies,
)


def test_timoshenko_forms_agree():
    for n in (1.0, 2.0, 10.0):
        assert 1 / timoshenko_curvature(0.04, 3e-3, 1.0, n) == pytest.approx(
            timoshenko_radius_equal_plies(0.04, 3e-3, n), rel=1e-12)


@pytest.mark.parametrize("m, n", [(1.0, 1.0), (0.3 / 0.7, 2.0), (1.5, 0.2)])
def test_laminate_integral_reproduces_timoshenko(m, n):
    h = 0.04
    z = np.linspace(0.0, 1.0, 200001)
    bottom = z < m / (1 + m)
    modulus = np.where(bottom, n, 1.0)
    strain = np.where(bottom, 1e-3, 0.0)  # the bottom ply longer: bends towards +z
    assert -laminate_curvature(z, modulus, strain, h) == pytest.approx(timoshenko_curvature(h, 1e-3, m, n), rel=1e-3)


def test_splay_closed_form_is_the_laminate_integral():
    z = np.linspace(0.0, 1.0, 20001)
    theta = 0.5 * np.pi * (1 - z)
    delta = -2e-3
    strain = 1e-3 + delta * np.cos(theta) ** 2
    assert -laminate_curvature(z, np.ones_like(z), strain, 0.03) == pytest.approx(splay_curvature(delta, 0.03),
                                                                                   rel=1e-6)


def test_tapered_spiral_is_the_integral_of_local_curvature():
    s = np.linspace(0.0, 20.0, 200001)
    h = 0.05 + (0.02 - 0.05) * s / 20.0
    trap = np.trapezoid if hasattr(np, "trapezoid") else np.trapz
    assert tapered_spiral_rotation(0.05, 20.0, 0.05, 0.02) == pytest.approx(trap(0.05 / h, s), rel=1e-8)
    assert tapered_spiral_rotation(0.05, 20.0, 0.03, 0.03) == pytest.approx(0.05 * 20 / 0.03)


def bilayer(dT, E_top=1000.0, bottom=0.5):
    par, perp = -9e-5 * dT, 2.7e-4 * dT
    return [(bottom, 1000.0, 0.3, (perp, perp, par)), (1 - bottom, E_top, 0.3, (par, perp, perp))]


@pytest.mark.parametrize("E_top, bottom", [(1000.0, 0.5), (100.0, 0.5), (500.0, 0.3)])
def test_finite_strain_laminate_tends_to_timoshenko(E_top, bottom):
    mismatch = 3.6e-4 * 0.1
    kappa = finite_strain_laminate_curvature(bilayer(0.1, E_top, bottom), 0.035)
    expected = timoshenko_curvature(0.035, mismatch, bottom / (1 - bottom), 1000.0 / E_top)
    assert kappa == pytest.approx(expected, rel=2e-4)


def test_finite_strain_correction_grows_linearly_with_the_mismatch():
    """At ΔT = 90 K (Δε = 3.2 %) the large-strain curvature is 1.6 % below Timoshenko's, twice the 45 K gap."""
    gaps = []
    for dT in (45.0, 90.0):
        kappa = finite_strain_laminate_curvature(bilayer(dT), 0.035)
        gaps.append(1 - kappa / timoshenko_curvature(0.035, 3.6e-4 * dT))
    assert 0.012 < gaps[1] < 0.02
    assert gaps[1] / gaps[0] == pytest.approx(2.0, rel=0.05)
    assert math.isfinite(gaps[0])
