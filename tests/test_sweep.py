"""``lcfilm sweep``: every combination checked before the first run, runs in parallel processes, one row of
sweep.csv per run (a failed run is a row, not the sweep's end), the job-array route and --collect, and
--resume keeping what completed."""

import csv
import json
import os
import shlex
import signal
import subprocess
import time

import pytest
from conftest import lcfilm_command, run_cli, small_bilayer
from test_dynamics import DROPPED

from lcfilm.run.sweep import COLUMNS, load_plan, split_values, sweep

HEADER = ["status", "message", "motion", "cycles", "forward_tip_speed_mm_s", "lift_max_mm", "wall_s", "turns",
          "travel_mm", "reversals", "directory"]


@pytest.fixture
def bilayer(write_scene):
    return write_scene(small_bilayer("sweep"), "bilayer.toml")


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def lcfilm_line(result) -> str:
    return [line for line in result.stderr.splitlines() if line.startswith("lcfilm:")][-1]


@pytest.mark.parametrize(("text", "items"), [
    ("65,70,75", ["65", "70", "75"]),
    ("[[0,0],[1,0],[0,1]],[[0,0],[2,0],[0,2]]", ["[[0,0],[1,0],[0,1]]", "[[0,0],[2,0],[0,2]]"]),
    ('{ mass = 1.0, stiffness = 0.0 },{ mass = 2.0 }', ["{ mass = 1.0, stiffness = 0.0 }", "{ mass = 2.0 }"]),
    ('"a,b",c', ['"a,b"', "c"]),
])
def test_values_split_at_top_level_commas(text, items):
    assert split_values(text) == items


def test_a_vary_without_values_is_refused(bilayer, tmp_path):
    out = tmp_path / "sweep"
    for vary in ("temperature.end=", "temperature.end", "=30,40", "temperature.end=30,,40"):
        done = run_cli("sweep", str(bilayer), "--vary", vary, "--out", str(out))
        assert done.returncode == 2 and "--vary" in lcfilm_line(done), done.stderr
    assert not out.exists()


def test_a_bad_value_in_one_combination_starts_no_run(bilayer, tmp_path):
    out = tmp_path / "sweep"
    done = run_cli("sweep", str(bilayer), "--vary", "temperature.end=30,hot", "--vary", "layers.1.tilt=0,10",
                   "--out", str(out))
    line = lcfilm_line(done)
    assert done.returncode == 2 and "temperature.end" in line and "combination 3 of 4" in line, done.stderr
    assert "temperature.end=hot layers.1.tilt=0" in line
    unknown = run_cli("sweep", str(bilayer), "--vary", "temperature.ends=30,40", "--out", str(out))
    assert unknown.returncode == 2 and "temperature.ends" in lcfilm_line(unknown)
    assert not out.exists()  # nothing written, no run started


def test_a_static_sweep_in_two_processes_then_collect_and_resume(bilayer, tmp_path):
    out = tmp_path / "sweep"
    done = run_cli("sweep", str(bilayer), "--vary", "temperature.end=30,40,50", "--set", "layers.1.tilt=0",
                   "--jobs", "2", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    assert sum(f"/3] temperature.end={t}: completed in" in done.stdout for t in (30, 40, 50)) == 3, done.stdout
    text = (out / "sweep.csv").read_text()
    assert text.splitlines()[0].split(",") == ["temperature.end", *HEADER] and list(COLUMNS) == HEADER
    rows = read_csv(out / "sweep.csv")
    assert [r["temperature.end"] for r in rows] == ["30", "40", "50"]
    assert [r["status"] for r in rows] == ["completed"] * 3 and all(not r["motion"] for r in rows)
    assert [r["directory"] for r in rows] == ["001_temperature.end=30", "002_temperature.end=40",
                                              "003_temperature.end=50"]
    turns = [float(r["turns"]) for r in rows]
    assert 0.1 < turns[0] < turns[1] < turns[2]  # a bilayer heated further bends further
    assert turns[1] == pytest.approx(2 * turns[0], rel=0.05)  # ... in proportion, at small strain
    assert all(float(r["wall_s"]) > 0 for r in rows)
    made = json.loads((out / "002_temperature.end=40" / "run.json").read_text())
    assert made["overrides"] == ["layers.1.tilt=0", "temperature.end=40"]
    assert (out / "sweep.png").stat().st_size > 0 and (out / "sweep.json").exists()
    # --collect builds the same table from the run directories.
    (out / "sweep.csv").unlink()
    assert run_cli("sweep", "--collect", str(out)).returncode == 0
    assert (out / "sweep.csv").read_text() == text
    # A resumed sweep runs only what did not complete (the Python API, as a script would call it).
    summaries = {r["directory"]: (out / r["directory"] / "summary.json").stat().st_mtime_ns for r in rows}
    (out / "002_temperature.end=40" / "summary.json").unlink()
    lines = []
    again = sweep(bilayer, {"temperature.end": [30, 40, 50]}, overrides={"layers.1.tilt": 0}, jobs=2, out=out,
                  resume=True, printer=lines.append)
    assert [r["status"] for r in again] == ["completed"] * 3 and "2 completed before" in lines[0]
    assert [line.split(":")[0] for line in lines if line.startswith("[")] == ["[3/3] temperature.end=40"]
    for name in ("001_temperature.end=30", "003_temperature.end=50"):
        assert (out / name / "summary.json").stat().st_mtime_ns == summaries[name]
    assert again[1]["turns"] == pytest.approx(turns[1], rel=1e-9) and again[1]["temperature.end"] == 40
    # Another sweep is not put into this one's directory.
    other = run_cli("sweep", str(bilayer), "--vary", "temperature.end=30,60", "--out", str(out))
    assert other.returncode == 2 and "--out" in lcfilm_line(other) and "another sweep" in lcfilm_line(other)


def test_a_failed_run_is_a_row_and_the_sweep_goes_on(bilayer, tmp_path):
    out = tmp_path / "sweep"
    # One Newton iteration per step cannot converge, and the step may not be cut below 5 K: it fails at once.
    done = run_cli("sweep", str(bilayer), "--vary", "solver.max_iterations=1,30", "--set", "solver.min_step=5",
                   "--set", "temperature.end=30", "--jobs", "2", "--out", str(out))
    assert done.returncode == 1, done.stdout + done.stderr
    rows = read_csv(out / "sweep.csv")
    assert [(r["solver.max_iterations"], r["status"]) for r in rows] == [("1", "failed"), ("30", "completed")]
    assert "min_step" in rows[0]["message"] and float(rows[1]["turns"]) > 0.1
    assert "solver.max_iterations=1: failed in" in done.stdout


def test_a_dynamic_sweep_reports_the_motion(write_scene, tmp_path):
    scene = write_scene(DROPPED.format(end_time=0.004).replace("max_step = 4e-4", "max_step = 2e-4"), "drop.toml")
    out = tmp_path / "drop"
    done = run_cli("sweep", str(scene), "--vary", "contact.plane=-0.5,-0.3", "--jobs", "2", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    rows = read_csv(out / "sweep.csv")
    assert [r["status"] for r in rows] == ["completed"] * 2 and all(r["motion"] for r in rows)
    # Let go above the plate, the strip's highest lift is where it started: the plate's distance below it.
    assert [float(r["lift_max_mm"]) for r in rows] == pytest.approx([0.5, 0.3], abs=1e-6)
    assert all(r["cycles"] == "0" for r in rows)


def test_a_jobs_file_holds_one_command_per_row_and_collect_reads_their_runs(bilayer, tmp_path):
    out, jobs = tmp_path / "cluster", tmp_path / "jobs.txt"
    done = run_cli("sweep", str(bilayer), "--vary", "temperature.end=30,40", "--vary", "model.kind=section,3d",
                   "--set", "geometry.width=1.5", "--fidelity", "fast", "--out", str(out), "--jobs-file", str(jobs))
    assert done.returncode == 0, done.stderr
    lines = jobs.read_text().splitlines()
    assert len(lines) == 4 and not [p for p in out.iterdir() if p.is_dir()]  # nothing ran
    first = shlex.split(lines[0])
    assert first == ["lcfilm", "run", str(bilayer.resolve()), "--set", "geometry.width=1.5",
                     "--set", "temperature.end=30", "--set", 'model.kind="section"', "--fidelity", "fast",
                     "--out", str((out / "001_temperature.end=30_model.kind=section").resolve())]
    assert shlex.split(lines[3])[-1].endswith("004_temperature.end=40_model.kind=3d")
    plan = load_plan(out)
    assert plan.keys == ["temperature.end", "model.kind"] and plan.fidelity == "fast"
    assert [dict(r.values) for r in plan.rows][1] == {"temperature.end": 30, "model.kind": "3d"}
    pending = run_cli("sweep", "--collect", str(out))
    assert pending.returncode == 1 and [r["status"] for r in read_csv(out / "sweep.csv")] == ["pending"] * 4
    ran = run_cli(*shlex.split(lines[0])[1:])  # as the job array's first task would
    assert ran.returncode == 0, ran.stderr[-2000:]
    collected = run_cli("sweep", "--collect", str(out))
    assert collected.returncode == 1  # three rows have not run
    rows = read_csv(out / "sweep.csv")
    assert [r["status"] for r in rows] == ["completed", "pending", "pending", "pending"]
    assert rows[0]["model.kind"] == "section" and float(rows[0]["turns"]) > 0.1
    summary = json.loads((out / rows[0]["directory"] / "summary.json").read_text())
    assert summary["model"]["kind"] == "section" and summary["overrides"][-1] == 'model.kind="section"'


def test_a_stopped_sweep_stops_its_runs_and_resumes_them(write_scene, tmp_path):
    """SIGINT (Ctrl-C) stops the running runs at a converged step; --resume continues a stopped dynamic run from
    its checkpoint and runs what had not started."""
    scene = write_scene(DROPPED.format(end_time=0.024).replace("max_step = 4e-4", "max_step = 2e-4"), "drop.toml")
    out = tmp_path / "stopped"
    process = subprocess.Popen(lcfilm_command() + ["sweep", str(scene), "--vary", "contact.plane=-0.5,-0.4",
                                                   "--out", str(out)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=dict(os.environ, PYTHONUNBUFFERED="1"))
    history = out / "001_contact.plane=-0.5" / "history.csv"
    deadline = time.monotonic() + 120
    while not (history.exists() and len(history.read_text().splitlines()) > 30):
        assert process.poll() is None and time.monotonic() < deadline, "finished before it could be stopped"
        time.sleep(0.02)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 1, stdout + stderr
    assert "sweep stopped by SIGINT" in stdout and f"lcfilm sweep --resume {out}" in stdout
    rows = read_csv(out / "sweep.csv")
    assert [r["status"] for r in rows] == ["interrupted", "pending"], rows
    resumed = run_cli("sweep", "--resume", str(out))
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert [r["status"] for r in read_csv(out / "sweep.csv")] == ["completed", "completed"]
    summary = json.loads((out / "001_contact.plane=-0.5" / "summary.json").read_text())
    assert summary["resumed"]["step"] > 0 and summary["final"]["time"] == pytest.approx(0.024)
    assert (out / "logs" / "001_contact.plane=-0.5.log").read_text().count("$ lcfilm run") == 2  # both kept
