"""A thermally driven snap-through: the equilibrium path turns back in temperature.

A strip clamped at both ends, thinner in the middle, made of two homeotropic plies with tabulated
in-plane strains: first the bottom ply grows more (bias upward), then both expand (the strip buckles
into an upward arch), then the top ply overtakes the bottom by far, pushing the arch down until it
snaps at a limit point in T. Plain temperature stepping cannot pass that point; arc-length
continuation follows the path round it, with T falling along the unstable branch.
"""

import numpy as np
import pytest

from lcfilm.run.solve import solve
from lcfilm.scene import (
    Director,
    Geometry,
    Material,
    Model,
    Ply,
    Scene,
    Solver,
    Supports,
    Table,
    Temperature,
    Thickness,
)


def smoothstep(t, a, b):
    r = np.clip((t - a) / (b - a), 0.0, 1.0)
    return r * r * (3 - 2 * r)


def snap_scene(method: str) -> Scene:
    T = np.linspace(20.0, 100.0, 81)
    mean = 3e-3 * smoothstep(T, 35.0, 50.0)
    delta = 2e-3 * smoothstep(T, 20.0, 35.0) - 1e-2 * smoothstep(T, 50.0, 100.0)

    def ply(index: int, sign: float) -> Ply:
        strain = Table(tuple(T), tuple(mean + sign * delta / 2))
        material = Material(E_parallel=1000.0, E_perpendicular=1000.0, strain_parallel=strain,
                            strain_perpendicular=strain, path=f"layers[{index}].material")
        return Ply(fraction=0.5, tilt=90.0, material=material, index=index)

    return Scene(name=f"snap-{method}",
                 geometry=Geometry(length=10.0, width=1.0, thickness=Thickness(kind="radial", center=(5.0, 0.0),
                                                                                inner=0.03, outer=0.06, radius=5.0)),
                 director=Director(profile="layers"), layers=(ply(0, 1.0), ply(1, -1.0)),
                 temperature=Temperature(start=20.0, end=100.0), supports=Supports(clamp="x-both"),
                 model=Model(kind="3d", size=0.25, size_across=0.5, degree=2, cells_through_thickness=1),
                 # The path-following test: the arch's loss of stability to an asymmetric mode near 76.6 °C (before the
                 # symmetric limit point at 86.3 °C, with no stable state nearby) is not what it measures.
                 solver=Solver(method=method, initial_step=5.0, max_step=10.0, min_step=0.05, max_iterations=15,
                               stability="off"))


def midspan_rise(result) -> np.ndarray:
    h_mid = 0.03
    return np.array([shape.position[len(shape.position) // 2][2] - h_mid / 2 for shape in result.shapes])


@pytest.fixture(scope="module")
def paths():
    return {method: solve(snap_scene(method), keep_shapes=True) for method in ("steps", "arc-length", "auto")}


def test_stepping_stops_at_the_limit_point(paths):
    steps = paths["steps"]
    assert not steps.completed
    assert "did not converge beyond" in steps.message
    temps = np.array([s["temperature"] for s in steps.steps])
    assert np.all(np.diff(temps) > 0)


def test_arc_length_turns_round_the_limit_point(paths):
    arc, steps = paths["arc-length"], paths["steps"]
    temps = np.array([s["temperature"] for s in arc.steps])
    top = int(np.argmax(temps))
    # The path passes the limit point and comes back down by more than 10 K: T decreases along it.
    assert 0 < top < len(temps) - 1
    assert temps[top] - temps[top:].min() > 10.0
    # The stepping run stalled at that same limit point.
    assert temps[top] == pytest.approx(steps.steps[-1]["temperature"], abs=0.5)
    # Along the turn the arch keeps flattening: a continuous path, not a jump to another branch.
    rise = midspan_rise(arc)
    assert np.all(np.diff(rise[top - 3: top + 10]) < 0)
    arcs = np.array([s["arc_length"] for s in arc.steps])
    assert np.all(np.diff(arcs) > 0)


def test_both_agree_away_from_the_turn(paths):
    arc, steps = paths["arc-length"], paths["steps"]
    temps_arc = np.array([s["temperature"] for s in arc.steps])
    rise_arc = midspan_rise(arc)
    rise_steps = midspan_rise(steps)
    top = int(np.argmax(temps_arc))
    for T, rise in zip([s["temperature"] for s in steps.steps], rise_steps):
        if 40.0 < T < temps_arc[top] - 5.0:
            assert np.interp(T, temps_arc[:top + 1], rise_arc[:top + 1]) == pytest.approx(rise, abs=2e-3)


def test_auto_steps_up_to_the_limit_point_then_turns_by_arc_length(paths):
    """The default: temperature steps while they converge, arc length from where they stall."""
    auto, arc = paths["auto"], paths["arc-length"]
    assert auto.completed, auto.message
    temps = np.array([s["temperature"] for s in auto.steps])
    top = int(np.flatnonzero(np.diff(temps) < 0)[0])  # the first turning point
    assert temps[top] == pytest.approx(max(s["temperature"] for s in arc.steps), abs=0.5)
    assert temps[top] - temps[top:].min() > 10.0
    # Past the hand-over it follows the same unstable branch as arc-length from the start, down to 60 °C.
    # Below, near 50 °C, the branch meets a bifurcation: arc-length from the start stops there, while
    # the hand-over run (larger steps) crossed it and turned again at 38.96 °C, climbing to 100 °C.
    bottom = top + int(np.argmin(temps[top:]))  # the second
    rise_auto, rise_arc = midspan_rise(auto), midspan_rise(arc)
    temps_arc = np.array([s["temperature"] for s in arc.steps])
    top_arc = int(np.argmax(temps_arc))
    falling = slice(top_arc, len(temps_arc))
    # Near a turning point the rise is a poor function of T: compare T as a function of the rise, which
    # falls monotonically along this branch (1 K: linear interpolation between the coarser arc-length
    # points near the next turn is off by 0.4 K).
    order = np.argsort(rise_arc[falling])
    compared = 0
    for T, rise in zip(temps[top + 1: bottom], rise_auto[top + 1: bottom]):
        if rise_arc[falling].min() < rise < rise_arc[falling].max() and T > 60.0:
            assert np.interp(rise, rise_arc[falling][order], temps_arc[falling][order]) == pytest.approx(T, abs=1.0)
            compared += 1
    assert compared >= 5
