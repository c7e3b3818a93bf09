"""The motion classification (lcfilm/motion.py) on trajectories whose answer is known by construction."""

import numpy as np
import pytest

from lcfilm.post.motion import MotionCriteria, classify, turning_points
from lcfilm.scene.errors import SceneError

H = 0.02  # film thickness, mm
CRITERIA = MotionCriteria(swing=0.5, flat=1.0, rest_speed=1.0, rest_window=0.1)


def _points(t, *heights, x=None):
    """Trajectories (n, m, 3) of points moving vertically with the given mid-surface heights."""
    columns = []
    for h in heights:
        p = np.zeros((len(t), 3))
        p[:, 0] = 0.0 if x is None else x(t)
        p[:, 2] = h + 0.5 * H
        columns.append(p)
    return np.stack(columns, axis=1)


def test_turning_points_ignore_wiggles_smaller_than_a_swing():
    t = np.linspace(0.0, 2.0, 2001)
    h = 4.0 * (1.0 - np.cos(2.0 * np.pi * t)) + 0.2 * np.sin(2.0 * np.pi * 37.0 * t)
    turns = turning_points(h, swing=0.5)
    # Extremes near t = 0, 0.5, 1, 1.5, 2: the 37 Hz wiggle (0.4 mm peak to peak) is filtered out.
    assert len(turns) == 5
    assert np.allclose(t[turns], [0.0, 0.5, 1.0, 1.5, 2.0], atol=0.02)


def test_rocking_counts_cycles_and_the_forward_speed():
    period = 0.2  # s
    t = np.linspace(0.0, 3.25 * period, 3251)
    h = 4.0 * (1.0 - np.cos(2.0 * np.pi * t / period))  # curls up from flat, then rocks 0 ↔ 8 mm
    # The other extremity rises with it during the curl-up, then falls as it rises: a rock about a contact line.
    other = np.where(t <= 0.5 * period, 0.1 * h, 1.6 - 0.1 * h)
    motion = classify(t, _points(t, h, other), 0.0, H, CRITERIA)
    assert motion["classification"] == "rocking"
    assert "fall as the tracked point rises" in motion["reason"]
    assert motion["phase_correlations"] == pytest.approx([1.0, -1.0], abs=1e-9)
    assert motion["cycles"] == 3
    assert motion["tracked_point"] == 0
    # A full rise climbs 8 mm; from 10 % to 90 % of it, 6.4 mm while cos(2πt/P) goes from 0.8 to −0.8.
    full = 6.4 / ((np.arccos(-0.8) - np.arccos(0.8)) / (2.0 * np.pi) * period)
    assert motion["curl_up_speed_mm_s"] == pytest.approx(full, rel=2e-3)
    # The last rise is cut at 4 mm (a quarter period): from 0.4 to 3.6 mm.
    last = 3.2 / ((np.arccos(1.0 - 3.6 / 4.0) - np.arccos(1.0 - 0.4 / 4.0)) / (2.0 * np.pi) * period)
    assert motion["forward_tip_speed_mm_s"] == pytest.approx((2 * full + last) / 3, rel=2e-3)
    assert motion["lift_max_mm"] == pytest.approx(8.0, rel=1e-6)
    # Turning points every half period: the curl-up, three falls and rises of 8 mm, the last rise cut at 4 mm.
    assert motion["swings_mm"] == pytest.approx([8.0, -8.0, 8.0, -8.0, 8.0, -8.0, 4.0], abs=1e-4)


def test_extremities_that_rise_and_fall_together_breathe():
    period = 0.2  # s
    t = np.linspace(0.0, 3.25 * period, 3251)
    h = 4.0 * (1.0 - np.cos(2.0 * np.pi * t / period))
    motion = classify(t, _points(t, h, 0.1 * h + 0.2, 0.01 * h), 0.0, H, CRITERIA)
    # The same cycles as a rock, but every point that moves by a swing (not the third: 0.08 mm) is in phase.
    assert motion["classification"] == "breathing" and motion["cycles"] == 3
    assert motion["phase_correlations"][:2] == pytest.approx([1.0, 1.0], abs=1e-9)
    assert motion["phase_correlations"][2] is None
    # One point alone cannot tell the two apart: rocking, and the reason says so.
    alone = classify(t, _points(t, h, 0.01 * h), 0.0, H, CRITERIA)
    assert alone["classification"] == "rocking" and "not told" in alone["reason"]


def test_the_centre_of_pressure_is_ranged_after_the_curl_up_where_the_film_touches():
    period = 0.2  # s
    t = np.linspace(0.0, 3.25 * period, 3251)
    h = 4.0 * (1.0 - np.cos(2.0 * np.pi * t / period))
    # The centre of pressure sits at x = 12 during the curl-up, then travels 10 → 6 mm and back with the rock;
    # the film lets go of the plate (NaN) while it is below 6.5 mm (sampled every 8 µm of x there).
    x = np.where(t < 0.5 * period, 12.0, 8.0 + 2.0 * np.cos(2.0 * np.pi * t / period))
    centers = np.column_stack([x, 0.5 * np.ones_like(t)])
    centers[x < 6.5] = np.nan
    motion = classify(t, _points(t, h, 1.6 - 0.1 * h), 0.0, H, CRITERIA, contact_centers=centers)
    (x_low, x_high), (y_low, y_high) = motion["contact_center_range_mm"]
    assert x_low == pytest.approx(6.5, abs=0.01) and x_high == pytest.approx(10.0, abs=1e-9)  # not the 12
    assert y_low == y_high == 0.5
    assert classify(t, _points(t, h), 0.0, H, CRITERIA)["contact_center_range_mm"] is None  # not given
    off = classify(t, _points(t, h), 0.0, H, CRITERIA, contact_centers=np.full((len(t), 2), np.nan))
    assert off["contact_center_range_mm"] is None  # never on the plate


def test_a_curved_path_counts_its_length():
    t = np.linspace(0.0, 1.0, 1001)
    h = 3.0 * (1.0 - np.cos(2.0 * np.pi * t))
    motion = classify(t, _points(t, h, x=lambda t: 8.0 * np.sin(2.0 * np.pi * t)), 0.0, H, CRITERIA)
    # It curls up (t ≤ 0.5) along a curved path and falls back, still moving at the end: no cycle yet.
    assert motion["cycles"] == 0
    assert motion["classification"] == "unresolved"
    fine = np.linspace(np.arccos(0.8) / (2.0 * np.pi), np.arccos(-0.8) / (2.0 * np.pi), 100001)  # 10 → 90 %
    x, z = 8.0 * np.sin(2.0 * np.pi * fine), 3.0 * (1.0 - np.cos(2.0 * np.pi * fine))
    length = np.sum(np.hypot(np.diff(x), np.diff(z)))
    assert motion["curl_up_speed_mm_s"] == pytest.approx(length / (fine[-1] - fine[0]), rel=3e-3)


def test_toppled_flat_at_rest_curled_and_never_lifted():
    t = np.linspace(0.0, 1.0, 1001)
    rise = np.minimum(t / 0.1, 1.0)
    toppled = 6.0 * rise * np.exp(-np.maximum(t - 0.1, 0.0) / 0.05)
    motion = classify(t, _points(t, toppled), 0.0, H, CRITERIA)
    assert motion["classification"] == "toppled flat" and motion["cycles"] == 0
    curled = 6.0 * rise
    motion = classify(t, _points(t, curled), 0.0, H, CRITERIA)
    assert motion["classification"] == "at rest curled"
    assert motion["curl_up_speed_mm_s"] == pytest.approx(60.0, rel=1e-9)  # not diluted by the plateau
    # Lifted by less than 'flat' and staying there has not toppled: it never came back down.
    assert classify(t, _points(t, 0.6 * rise), 0.0, H, CRITERIA)["classification"] == "at rest curled"
    # A run that did not complete has no final state.
    assert classify(t, _points(t, curled), 0.0, H, CRITERIA, finished=False)["classification"] == "unresolved"
    lying = 1e-3 * np.sin(50.0 * t)
    assert classify(t, _points(t, lying), 0.0, H, CRITERIA)["classification"] == "never lifted"
    # The plate's height and the film's half thickness are taken off: a film lying on a plate at z = 2.
    motion = classify(t, _points(t, curled) + np.array([0.0, 0.0, 2.0]), 2.0, H, CRITERIA)
    assert motion["final_heights_mm"] == pytest.approx([6.0], abs=1e-12)


def test_a_run_cut_short_says_so():
    t = np.linspace(0.0, 0.05, 51)
    motion = classify(t, _points(t, 100.0 * t), 0.0, H, CRITERIA)
    assert motion["classification"] == "unresolved"
    assert "too short" in motion["reason"]
    assert motion["final_speed_mm_s"] == pytest.approx(100.0, rel=1e-9)
    assert motion["forward_tip_speed_mm_s"] is None  # the curl-up is not a forward motion of rocking
    assert motion["curl_up_speed_mm_s"] == pytest.approx(100.0, rel=1e-9)
    # Rising, but not yet by a swing: still unresolved, not "never lifted".
    assert classify(t, _points(t, 4.0 * t), 0.0, H, CRITERIA)["classification"] == "unresolved"


def test_a_film_whose_swings_have_ended_is_settling():
    # It curls up and swings 0 ↔ 8 mm with swings of 50 ms to its peak at 0.45 s, then sinks at 3.8 mm/s
    # without turning: faster than the rest speed, so it is not at rest, but its swings have ended.
    def history(end):
        t = np.linspace(0.0, end, int(round(end / 1e-3)) + 1)
        return t, np.where(t <= 0.45, 4.0 * (1.0 - np.cos(2.0 * np.pi * t / 0.1)), 8.0 - 3.8 * (t - 0.45))
    t, h = history(1.5)
    motion = classify(t, _points(t, h, 0.1 * h), 0.0, H, CRITERIA)
    assert motion["classification"] == "settling" and motion["cycles"] == 4
    assert "1.05 s before the end" in motion["reason"] and "sinking" in motion["reason"]
    assert "(0.05 s)" in motion["reason"]
    # A run that stopped there is settling too (settling is no final state), and the reason says to go on.
    stopped = classify(t, _points(t, h, 0.1 * h), 0.0, H, CRITERIA, finished=False)
    assert stopped["classification"] == "settling" and "did not complete" in stopped["reason"]
    # 0.1 s after its last turn (2× its swings) it is still swinging.
    t, h = history(0.55)
    assert classify(t, _points(t, h, 0.1 * h), 0.0, H, CRITERIA)["classification"] == "breathing"


def test_a_film_back_where_it_was_is_not_at_rest():
    t = np.linspace(0.0, 1.0, 1001)
    h = 6.0 * np.minimum(t / 0.1, 1.0) + 2.0 * np.sin(2.0 * np.pi * t / 0.1) * (t > 0.2)  # ten wiggles a window
    assert classify(t, _points(t, h), 0.0, H, CRITERIA)["classification"] == "rocking"


def test_criteria_are_checked():
    with pytest.raises(SceneError, match="motion.rest_window"):
        MotionCriteria(swing=1.0, flat=1.0, rest_window=0.0)
    with pytest.raises(SceneError, match="motion.swing"):
        MotionCriteria(swing=-1.0, flat=1.0)
    assert MotionCriteria.for_film(900.0, 0.02).swing == pytest.approx(0.6)
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(SceneError, match="motion.times"):
        classify(t[::-1], _points(t, t), 0.0, H, CRITERIA)
    with pytest.raises(SceneError, match="motion.points"):
        classify(t, np.zeros((5, 2)), 0.0, H, CRITERIA)
