"""Scene overrides (``--set KEY=VALUE``, ``Scene.from_toml(path, overrides=...)``): dotted paths into sections,
inline tables and arrays, TOML literals with a string fallback, errors naming the key, and their record in
run.json and summary.json, re-applied and extended by ``--resume``."""

import json

import pytest
from conftest import run_cli, small_bilayer
from test_dynamics import DROPPED

from lcfilm.scene import Scene, SceneError, apply_overrides, parse_assignment, parse_value, to_literal

TOML_VALUES = [("80", 80), ("1.0e-4", 1.0e-4), ("[1.0, 2.0]", [1.0, 2.0]), ("true", True), ('"x"', "x"),
               ("{ mass = 5.0, stiffness = 0.0 }", {"mass": 5.0, "stiffness": 0.0}), ("section", "section"),
               ("3d", "3d"), (" 65 ", 65), ("[[0, 0], [1, 0]]", [[0, 0], [1, 0]]), ("1\nother = 2", "1\nother = 2")]


@pytest.fixture
def bilayer(write_scene):
    return write_scene(small_bilayer("overrides"), "bilayer.toml")


@pytest.fixture
def dropped(write_scene):
    return write_scene(DROPPED.format(end_time=0.004).replace("max_step = 4e-4", "max_step = 2e-4"), "drop.toml")


@pytest.mark.parametrize(("text", "value"), TOML_VALUES)
def test_values_are_toml_literals_or_else_strings(text, value):
    assert parse_value(text) == value
    assert type(parse_value(text)) is type(value)
    if not isinstance(value, str) or text.startswith('"'):
        assert parse_value(to_literal(value)) == value  # what a sweep passes on reads back the same


def test_nested_keys_inline_tables_and_array_entries(bilayer, dropped):
    scene = Scene.from_toml(bilayer, overrides={"temperature.end": 60, "model.kind": "section",
                                                "layers.1.tilt": 45.0, "layers[0].fraction": 0.4,
                                                "layers.1.fraction": 0.6, "geometry.thickness.end": 0.02})
    assert scene.temperature.end == 60.0 and scene.model.kind == "section"
    assert [p.tilt for p in scene.layers] == [90.0, 45.0] and [p.fraction for p in scene.layers] == [0.4, 0.6]
    assert scene.geometry.thickness.end == 0.02
    # The command-line form, in order (a later one wins); a section the file lacks is created.
    scene = Scene.from_toml(dropped, overrides=["dynamics.damping.mass=5", "temperature.start=30",
                                                "temperature.end=30", "dynamics.damping.mass=7",
                                                "output.markers.0=[2.0, 0.0]"])
    assert scene.dynamics.damping_mass == 7.0 and scene.temperature.start == 30.0
    assert scene.output.markers == ((2.0, 0.0),)
    whole = Scene.from_toml(dropped, overrides=["dynamics.damping={ mass = 5.0, stiffness = 1e-4 }"])
    assert (whole.dynamics.damping_mass, whole.dynamics.damping_stiffness) == (5.0, 1e-4)
    assert Scene.from_toml(bilayer, overrides=["gravity.g=[0.0, 0.0, -9810.0]"]).gravity.g == (0.0, 0.0, -9810.0)
    assert Scene.from_toml(bilayer) == Scene.from_toml(bilayer, overrides={})


def test_the_parsed_scene_is_left_as_it_was():
    data = {"temperature": {"end": 50.0}}
    assert apply_overrides(data, {"temperature.end": 60.0}) == {"temperature": {"end": 60.0}}
    assert data == {"temperature": {"end": 50.0}}


@pytest.mark.parametrize(("override", "path", "words"), [
    ("temperature.platee=80", "temperature.platee", ["unknown key", "override temperature.platee=80"]),
    ("temperatur.plate=80", "temperatur", ["unknown key", "override temperatur.plate=80"]),
    ("geometry.thickness.start.x=1", "geometry.thickness.start.x", ["geometry.thickness.start is a number",
                                                                    "not a table"]),
    ("name.first=1", "name.first", ["name is a string", "not a table"]),
    ("layers.2.tilt=45", "layers.2.tilt", ["layers has 2 entries", "no entry 2"]),
    ("layers.top.tilt=45", "layers.top.tilt", ["layers is an array", "index"]),
    ("temperature.end=hot", "temperature.end", ["expected a number", "'hot'"]),
    ("solver.max_iterations=0", "solver.max_iterations", ["integer >= 1"]),
    ("director.in_plane.0=1", "director.in_plane.0", ["not in the scene", "index"]),
])
def test_bad_overrides_name_the_key(bilayer, override, path, words):
    with pytest.raises(SceneError) as caught:
        Scene.from_toml(bilayer, overrides=[override])
    assert caught.value.path == path
    for word in words:
        assert word in str(caught.value)


def test_a_path_through_a_number_is_refused(dropped):
    with pytest.raises(SceneError, match="geometry.thickness is a number .0.05., not a table") as caught:
        Scene.from_toml(dropped, overrides={"geometry.thickness.start": 0.04})
    assert caught.value.path == "geometry.thickness.start"


@pytest.mark.parametrize("text", ["temperature.plate", "=80", " =80", "a..b=1", "a.=1"])
def test_a_malformed_assignment_names_the_option(text):
    with pytest.raises(SceneError) as caught:
        parse_assignment(text, "--set")
    assert caught.value.path == "--set"


def test_check_refuses_bad_overrides_with_exit_2(bilayer):
    for override, words in (("temperature.platee=80", ["temperature.platee", "unknown key"]),
                            ("geometry.thickness.start.x=1", ["geometry.thickness.start", "not a table"]),
                            ("nokey", ["--set", "KEY=VALUE"]), ("=5", ["--set", "KEY=VALUE"])):
        done = run_cli("check", str(bilayer), "--set", override)
        assert done.returncode == 2, done.stdout + done.stderr
        line = [text for text in done.stderr.splitlines() if text.startswith("lcfilm:")][-1]
        assert all(word in line for word in words), line
    done = run_cli("check", str(bilayer), "--set", "model.kind=section", "--set", "layers.0.tilt=80")
    assert done.returncode == 0, done.stderr
    assert "overrides: model.kind=section, layers.0.tilt=80" in done.stdout and "tilt = 80.0" in done.stdout


def test_overrides_are_recorded_in_run_json_and_summary_json(bilayer, tmp_path):
    out = tmp_path / "run"
    done = run_cli("run", str(bilayer), "--out", str(out), "--set", "temperature.end=30", "--set", "layers.1.tilt=5")
    assert done.returncode == 0, done.stderr[-2000:]
    expected = ["temperature.end=30", "layers.1.tilt=5"]
    assert json.loads((out / "run.json").read_text())["overrides"] == expected
    summary = json.loads((out / "summary.json").read_text())
    assert summary["overrides"] == expected and summary["final"]["temperature"] == pytest.approx(30.0)
    # Another --set is another scene: its results are not put over these without --overwrite.
    again = run_cli("run", str(bilayer), "--out", str(out), "--set", "temperature.end=35")
    assert again.returncode == 2 and "--overwrite" in again.stderr


def test_resume_reapplies_the_overrides_and_a_later_end_time_extends_the_run(dropped, tmp_path):
    out = tmp_path / "drop"
    first = run_cli("run", str(dropped), "--out", str(out), "--set", "dynamics.end_time=0.002",
                    "--set", "output.checkpoint_every=5")
    assert first.returncode == 0, first.stderr[-2000:]
    assert json.loads((out / "summary.json").read_text())["final"]["time"] == pytest.approx(0.002)
    # Re-applied: the run is at its (overridden) end time, and its checkpoint spacing is part of its scene.
    again = run_cli("run", "--resume", str(out))
    assert again.returncode == 0 and "nothing left to do" in again.stdout, again.stderr[-2000:]
    made = (out / "run.json").read_text()
    changed = run_cli("run", "--resume", str(out), "--set", "contact.plane=-0.4")
    assert changed.returncode == 2 and "--set: contact.plane=-0.4 changes the scene" in changed.stderr
    assert (out / "run.json").read_text() == made
    extended = run_cli("run", "--resume", str(out), "--set", "dynamics.end_time=0.004")
    assert extended.returncode == 0, extended.stderr[-2000:]
    overrides = ["dynamics.end_time=0.002", "output.checkpoint_every=5", "dynamics.end_time=0.004"]
    assert json.loads((out / "run.json").read_text())["overrides"] == overrides
    summary = json.loads((out / "summary.json").read_text())
    assert summary["overrides"] == overrides and summary["status"] == "completed"
    assert summary["final"]["time"] == pytest.approx(0.004) and summary["resumed"]["step"] == 10
