"""Centerline measures on curves with known answers."""

import numpy as np
import pytest

from lcfilm.post.metrics import centerline_self_contact, centerline_shape


def rolled(radius_of, turns: float, n: int = 801):
    """A strip rolled about the y axis towards +z with local radius radius_of(s); bottom/top ±h/2."""
    s = np.linspace(0.0, 1.0, n)
    # θ(s) = ∫ ds / r(s), by the trapezoid rule on a fine grid, scaled to the wanted turns.
    r = radius_of(s)
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (1 / r[1:] + 1 / r[:-1]) * np.diff(s))])
    scale = 2 * np.pi * turns / theta[-1]
    theta *= scale
    r = r / scale
    ds = np.diff(s)
    x = np.concatenate([[0.0], np.cumsum(np.cos(0.5 * (theta[1:] + theta[:-1])) * ds)])
    z = np.concatenate([[0.0], np.cumsum(np.sin(0.5 * (theta[1:] + theta[:-1])) * ds)])
    middle = np.column_stack([x, np.zeros_like(x), z])
    normal = np.column_stack([-np.sin(theta), np.zeros_like(x), np.cos(theta)])
    return s, middle, normal, r


@pytest.mark.parametrize("turns", [0.5, 1.7, 3.0])
def test_turns_and_mean_curvature_of_a_circle(turns):
    s, middle, normal, r = rolled(lambda s: np.ones_like(s), turns)
    shape = centerline_shape(s, middle - 0.01 * normal, middle, middle + 0.01 * normal)
    assert shape.turns == pytest.approx(turns, rel=1e-5)
    assert shape.mean_curvature == pytest.approx(1 / r[0], rel=1e-5)
    # Rolled the other way (towards −z, the film's bottom side) the turns are negative.
    flipped = middle * np.array([1, 1, -1])
    shape = centerline_shape(s, flipped + 0.01 * normal * np.array([1, 1, -1]), flipped,
                             flipped - 0.01 * normal * np.array([1, 1, -1]))
    assert shape.turns == pytest.approx(-turns, rel=1e-5)


def test_a_uniform_roll_past_one_turn_passes_through_itself():
    s, middle, normal, r = rolled(lambda s: np.ones_like(s), 1.3)
    shape = centerline_shape(s, middle - 0.001 * normal, middle, middle + 0.001 * normal)
    assert centerline_self_contact(shape, np.full(len(s), 0.002))
    short = rolled(lambda s: np.ones_like(s), 0.9)
    shape = centerline_shape(short[0], short[1] - 0.001 * short[2], short[1], short[1] + 0.001 * short[2])
    assert not centerline_self_contact(shape, np.full(len(s), 0.002))


def test_a_tapered_spiral_stays_clear():
    """r ∝ h: a logarithmic-like spiral whose coils nest inside each other without touching."""
    h = lambda s: 0.05 - 0.03 * s  # noqa: E731
    s, middle, normal, r = rolled(lambda s: h(s) / 0.05, 4.0)
    thickness = h(s) * (r[0] / 1.0) * 0.02  # thin film: h ≪ r, but the coil gap ~ Δr per turn ≫ h
    shape = centerline_shape(s, middle - 0.5 * thickness[:, None] * normal, middle,
                             middle + 0.5 * thickness[:, None] * normal)
    assert shape.turns == pytest.approx(4.0, rel=1e-4)
    assert not centerline_self_contact(shape, thickness)
