"""The run's composition: one step-size control for every stepper, observers a user's script adds, and a
scene that numbers its own plies."""

import pytest
from conftest import small_bilayer

import lcfilm
from lcfilm.scene import Ply, Scene, SceneError, scene_from_dict
from lcfilm.solvers.step_control import CUT_BACK, GROWTH, SHRINK, StepSize

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib


def test_step_size_grows_shrinks_cuts_back_and_gives_up():
    step = StepSize(10.0, smallest=1.0, largest=20.0, target=5, name="temperature step", unit=" K")
    assert step.grow(2) == pytest.approx(10.0 * GROWTH)  # easy: grow
    assert step.grow(2) == 20.0  # capped at the largest
    assert step.grow(5) == 20.0  # on target: keep
    assert step.grow(9) == pytest.approx(20.0 * SHRINK)  # hard: shrink
    assert step.next_size(2, size=1.0) == pytest.approx(GROWTH) and step.size == pytest.approx(20.0 * SHRINK)
    assert step.cut_back(3.0) == pytest.approx(3.0 * CUT_BACK) and not step.exhausted
    step.cut_back()
    assert step.exhausted  # 0.75 < 1
    assert step.message("Newton did not converge beyond T = 40 °C", " (SNES reason -3)") == (
        "Newton did not converge beyond T = 40 °C: the temperature step fell below 1 K (SNES reason -3)")
    assert StepSize(1.0, 0.1, 1.0, 5, name="arc-length step", limit="solver.min_step").message("x") == (
        "x: the arc-length step fell below solver.min_step")


class Recorder:
    """A user's observer: what it saw at every step, and that it was closed once."""

    def __init__(self):
        self.seen, self.closed = [], 0

    def on_step(self, run):
        self.seen.append((run.index, run.record["temperature"], run.record["turns"], run.outcome is None))

    def close(self, run):
        self.closed += 1
        self.status = run.result.status


def test_a_user_observer_sees_every_step_and_the_close(tmp_path):
    scene = scene_from_dict(tomllib.loads(small_bilayer("observed")))
    recorder = Recorder()
    result = lcfilm.solve(scene, observers=[recorder])
    assert result.completed and recorder.closed == 1 and recorder.status == "completed"
    assert [index for index, *_ in recorder.seen] == list(range(len(result.steps)))
    assert [(t, turns) for _, t, turns, _ in recorder.seen] == [(r["temperature"], r["turns"]) for r in result.steps]
    assert recorder.seen[0][3] and not any(first for *_, first in recorder.seen[1:])  # step 0: the flat film


def test_a_scene_numbers_its_own_plies():
    scene = Scene(layers=(Ply(fraction=0.5, tilt=0.0), Ply(fraction=0.5, tilt=90.0)))
    assert [ply.index for ply in scene.layers] == [0, 1]
    assert scene.director.profile == "layers"  # the plies carry the profile
    with pytest.raises(SceneError, match="summing to 1"):
        Scene(layers=(Ply(fraction=0.5), Ply(fraction=0.7)))
    from lcfilm.scene import Director

    with pytest.raises(SceneError, match="director.profile"):
        Scene(director=Director(profile="splay"), layers=(Ply(fraction=1.0),))
