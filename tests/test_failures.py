"""Every failure path of the command line, serial and on 2 ranks: bad input exits 2 with one line naming the
key, an internal error exits 3 with the path of its traceback, a stopped run keeps its converged steps, no
traceback reaches the terminal and nothing hangs (each command runs under a timeout: a hang is a failure)."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import ROOT, lcfilm_command, mpirun, run_cli, small_bilayer
from test_dynamics import RESUMED

RANKS = [0, 2]  # serial, and mpirun -n 2
IDS = ["serial", "mpi2"]
TIMEOUT = 240  # s for one command: far above what any of them takes, so only a hang reaches it


def fails(result: subprocess.CompletedProcess, code: int, *words: str) -> str:
    """The command exited with ``code``, printed one line holding ``words`` (and no traceback). Open MPI 5's
    launcher, ending a job whose rank exited with a non-zero code, can glue the tail of the ranks' other
    output before that line (measured in the Debian 13 root): the line is found from its ``lcfilm:``."""
    lines = [line[line.index("lcfilm: "):] for line in result.stderr.splitlines() if "lcfilm: " in line]
    assert result.returncode == code, result.stdout[-2000:] + result.stderr[-3000:]
    assert len(lines) == 1, result.stderr[-3000:]  # rank 0's line only
    assert "Traceback" not in result.stderr and "Traceback" not in result.stdout
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def cli(*args, ranks: int = 0, cwd=None):
    return run_cli(*args, mpi=ranks, cwd=cwd, timeout=TIMEOUT)


@pytest.fixture
def scene(write_scene):
    return write_scene(small_bilayer("failures"), "bilayer.toml")


def test_exit_codes_are_documented():
    from lcfilm import cli as command

    assert (command.EXIT_DONE, command.EXIT_FAILED, command.EXIT_BAD_INPUT, command.EXIT_INTERNAL) == (0, 1, 2, 3)
    for code in ("0", "1", "2", "3"):
        assert code in command.main.__doc__


# ------------------------------------------------------------------ output directories

@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_an_out_that_cannot_hold_results_is_refused_before_anything_is_written(ranks, scene, tmp_path):
    (tmp_path / "a_file").write_text("mine")
    fails(cli("run", str(scene), "--out", str(tmp_path / "a_file"), ranks=ranks), 2, "--out", "is a file")
    fails(cli("run", str(scene), "--out", str(tmp_path / "a_file" / "sub"), ranks=ranks), 2, "--out", "under")
    assert (tmp_path / "a_file").read_text() == "mine"


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_results_of_another_scene_are_kept_unless_overwrite(ranks, scene, write_scene, tmp_path):
    out = tmp_path / "results"
    assert cli("run", str(scene), "--out", str(out), ranks=ranks).returncode == 0
    assert cli("run", str(scene), "--out", str(out), ranks=ranks).returncode == 0  # the same scene: replaced
    (out / "checkpoint").mkdir()
    (out / "notes.txt").write_text("mine")
    other = write_scene(small_bilayer("other"), "other.toml")
    fails(cli("run", str(other), "--out", str(out), ranks=ranks), 2, "--out", "another run", "--overwrite")
    assert json.loads((out / "summary.json").read_text())["name"] == "failures"
    assert cli("run", str(other), "--out", str(out), "--overwrite", ranks=ranks).returncode == 0
    assert json.loads((out / "summary.json").read_text())["name"] == "other"
    assert not (out / "checkpoint").exists() and (out / "notes.txt").read_text() == "mine"  # only lcfilm's own


# ------------------------------------------------------------------ resume

@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_resume_refuses_what_it_cannot_continue(ranks, scene, tmp_path):
    out = tmp_path / "static"
    assert cli("run", str(scene), "--out", str(out), ranks=ranks).returncode == 0
    fails(cli("run", "--resume", str(out), ranks=ranks), 2, "--resume", "quasi-static")
    (out / "run.json").write_text("{not json")
    fails(cli("run", "--resume", str(out), ranks=ranks), 2, "--resume", "run.json", "cannot be read")
    fails(cli("run", "--resume", str(tmp_path / "nothing"), ranks=ranks), 2, "--resume", "run.json")


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_resume_of_a_completed_run_has_nothing_to_do(ranks, write_scene, tmp_path):
    short = RESUMED.replace("end_time = 0.04", "end_time = 0.004")
    out = tmp_path / "done"
    assert cli("run", str(write_scene(short, "short.toml")), "--out", str(out), ranks=ranks).returncode == 0
    before = (out / "summary.json").read_text()
    again = cli("run", "--resume", str(out), ranks=ranks)
    assert again.returncode == 0 and "nothing left to do" in again.stdout, again.stderr[-2000:]
    assert (out / "summary.json").read_text() == before  # not run again


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_bad_petsc_options_are_refused_before_the_results_are_touched(ranks, scene, tmp_path):
    out = tmp_path / "results"
    assert cli("run", str(scene), "--out", str(out), ranks=ranks).returncode == 0
    made = (out / "run.json").read_text()
    for option in ("snes_type=nonsense", "pc_type=nonsense", "pc_factor_mat_solver_type=nowhere"):
        fails(cli("run", str(scene), "--out", str(out), "--petsc-option", option, ranks=ranks), 2,
              "--petsc-option", option)
        assert (out / "run.json").read_text() == made  # the earlier run can still be resumed or read
    fails(cli("run", str(scene), "--out", str(out), "--petsc-option", "nokey", ranks=ranks), 2, "KEY=VALUE")


# ------------------------------------------------------------------ files and geometry

def _scene_text(geometry: str, extra: str = "") -> str:
    return f"""name = "geometry"
[geometry]
{geometry}
thickness = 0.05
[temperature]
start = 20.0
end = 30.0
[model]
fidelity = "fast"
{extra}
"""


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_files_are_read_or_refused_clearly(ranks, write_scene, tmp_path):
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + _scene_text("length = 10.0\nwidth = 1.0").encode())
    assert cli("check", str(bom), ranks=ranks).returncode == 0  # a byte-order mark is read
    (tmp_path / "strain.csv").write_bytes(b"temperature,strain_parallel\n20,0\n100,-0.01\xff\n")
    csv_scene = write_scene(_scene_text("length = 10.0") + '[material]\nstrain_parallel = "strain.csv"\n'
                            'strain_perpendicular = "strain.csv"\n', "csv.toml")
    fails(cli("check", str(csv_scene), ranks=ranks), 2, "material.strain_parallel", "UTF-8")
    (tmp_path / "latin.toml").write_bytes(b'name = "caf\xe9"\n')
    fails(cli("check", str(tmp_path / "latin.toml"), ranks=ranks), 2, "UTF-8")


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_outlines_a_mesh_cannot_take_are_refused_naming_the_key(ranks, write_scene):
    sliver = write_scene(_scene_text('shape = "polygon"\nvertices = [[0, 0], [10, 0], [0, 1e-7]]'), "sliver.toml")
    fails(cli("check", str(sliver), ranks=ranks), 2, "geometry.vertices", "sliver")
    rectangle = write_scene(_scene_text("length = 10.0\nvertices = [[0, 0], [1, 0], [0, 1]]"), "rect.toml")
    fails(cli("check", str(rectangle), ranks=ranks), 2, "geometry.vertices", "polygon")
    angles = np.linspace(0.0, 2.0 * np.pi, 20000, endpoint=False)
    round_outline = ", ".join(f"[{10 * np.cos(a):.9f}, {10 * np.sin(a):.9f}]" for a in angles)
    # In 3D (the section would not mesh the outline: it needs only the width along x, and takes it).
    many = write_scene(_scene_text(f'shape = "polygon"\nvertices = [{round_outline}]', 'kind = "3d"'), "many.toml")
    tick = time.monotonic()
    fails(cli("check", str(many), ranks=ranks), 2, "geometry.vertices", "too many vertices", "disk")
    assert time.monotonic() - tick < 60.0  # seconds, not minutes (the crossing check is gridded)


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_a_marker_outside_the_film_and_a_kelvin_reference_are_refused(ranks, write_scene, tmp_path):
    outside = write_scene(small_bilayer("marker", output="markers = [[50.0, 0.0]]"), "marker.toml")
    fails(cli("run", str(outside), "--out", str(tmp_path / "marker"), ranks=ranks), 2, "output.markers",
          "outside the film")
    assert not (tmp_path / "marker" / "run.json").exists()  # refused before the results were started
    kelvin = write_scene(small_bilayer("kelvin").replace("[material]", "[material]\nreference_temperature = "
                                                                        "293.15"), "kelvin.toml")
    fails(cli("check", str(kelvin), ranks=ranks), 2, "material.reference_temperature", "kelvin", "20")


# ------------------------------------------------------------------ the command line

@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_command_line_mistakes(ranks, scene, tmp_path):
    checked = cli("--fidelity", "fast", "check", str(scene), ranks=ranks)  # before the subcommand: taken
    assert checked.returncode == 0 and "fidelity = 'fast'" in checked.stdout, checked.stderr[-2000:]
    fails(cli("--fidelity", "fast", "plot", str(tmp_path), ranks=ranks), 2, "--fidelity")
    fails(cli("validate", "--case", "nonsense", ranks=ranks), 2, "--case", "bilayer-M1")
    for command in ("plot", "render", "classify"):
        fails(cli(command, str(tmp_path / "missing"), ranks=ranks), 2, "results", "not a directory")
        fails(cli(command, str(tmp_path), ranks=ranks), 2, "results", "not a results directory")


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_an_internal_error_exits_3_with_its_traceback_in_a_log(ranks):
    # cmd_check fails on the last rank only, while the others wait for it in a collective: they must not hang.
    code = ("import sys; from mpi4py import MPI; import lcfilm.cli as cli\n"
            "def broken(args):\n"
            "    if MPI.COMM_WORLD.rank == MPI.COMM_WORLD.size - 1:\n"
            "        raise ZeroDivisionError('on purpose')\n"
            "    MPI.COMM_WORLD.barrier()\n"
            "cli.cmd_check = broken\n"
            "sys.exit(cli.main(sys.argv[1:]))\n")
    command = (mpirun(ranks) if ranks else []) + [sys.executable, "-c", code, "check", "any.toml"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"))
    assert result.returncode == 3, result.stderr[-3000:]
    line = next(line for line in result.stderr.splitlines() if line.startswith("lcfilm: internal error"))
    assert "ZeroDivisionError: on purpose" in line
    log = line.rsplit("traceback in ", 1)[1].rstrip(")")
    assert "Traceback" in open(log).read() and "Traceback" not in result.stderr


# ------------------------------------------------------------------ stopped runs and valid extremes

@pytest.mark.parametrize("ranks, stop", [(0, signal.SIGTERM), (2, signal.SIGTERM), (0, signal.SIGINT)],
                         ids=["serial-SIGTERM", "mpi2-SIGTERM", "serial-SIGINT"])
def test_a_signal_stops_a_run_at_a_converged_step_and_it_resumes(ranks, stop, write_scene, tmp_path):
    out = tmp_path / "stopped"
    command, process = _start_dropped_strip(write_scene, out, ranks)
    # SIGTERM: what a batch scheduler sends a job's processes at its time limit; SIGINT: Ctrl-C. The ranks
    # alone here (the launcher too: the test below).
    for pid in _processes_of(str(out)):
        os.kill(pid, stop)
    stdout, stderr = process.communicate(timeout=TIMEOUT)
    result = subprocess.CompletedProcess(command, process.returncode, stdout, stderr)
    fails(result, 1, f"interrupted by {stop.name}", "--resume")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["message"].startswith(f"interrupted by {stop.name} at step")
    stopped = summary["steps"][-1]["step"]
    assert json.loads((out / "checkpoint" / "checkpoint.json").read_text())["index"] == stopped  # resumes there
    resumed = cli("run", "--resume", str(out), ranks=ranks)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["resumed"]["step"] == stopped
    assert summary["final"]["time"] == pytest.approx(0.04, rel=1e-12)


def test_a_scheduler_s_sigterm_to_every_process_of_an_mpi_job_leaves_it_interrupted_and_resumable(write_scene,
                                                                                                   tmp_path):
    """A scheduler at a job's time limit signals every process, the launcher too. The launcher forwards the
    signal, so each rank gets it twice: that is still one stop at a converged step. Open MPI 5's launcher then
    ends its ranks about 0.2 s later and forwards none of their output (measured in the Debian 13 root): the
    summary.json written at the signal says interrupted, and the run resumes from its last checkpoint."""
    out = tmp_path / "stopped"
    _, process = _start_dropped_strip(write_scene, out, 2)
    for pid in _processes_of(str(out), launcher=True):
        os.kill(pid, signal.SIGTERM)
    process.communicate(timeout=TIMEOUT)
    assert process.returncode != 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["message"].startswith("interrupted by SIGTERM")
    resumed = cli("run", "--resume", str(out), ranks=2)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["final"]["time"] == pytest.approx(0.04, rel=1e-12)


def _start_dropped_strip(write_scene, out, ranks: int) -> tuple[list[str], subprocess.Popen]:
    """``lcfilm run`` of the dropped strip into ``out`` (on ``ranks`` ranks, 0: serial), once 30 steps are in."""
    scene_file = write_scene(RESUMED, "drop.toml")
    command = (mpirun(ranks) if ranks else []) + lcfilm_command() + ["run", str(scene_file), "--out", str(out)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=dict(os.environ, PYTHONUNBUFFERED="1"))
    history = out / "history.csv"
    deadline = time.monotonic() + TIMEOUT
    while not (history.exists() and len(history.read_text().splitlines()) > 30):
        assert process.poll() is None and time.monotonic() < deadline, "finished before it could be stopped"
        time.sleep(0.02)
    return command, process


LAUNCHERS = (b"mpirun", b"mpiexec", b"prterun", b"orterun")


def _processes_of(marker: str, launcher: bool = False) -> list[int]:
    """The lcfilm processes (every rank) whose command line holds ``marker``, and with ``launcher`` the
    mpirun that started them (Open MPI 5's shows itself as prterun)."""
    found = []
    for entry in os.listdir("/proc"):
        try:
            command = open(f"/proc/{entry}/cmdline", "rb").read().split(b"\0")
        except (FileNotFoundError, PermissionError, NotADirectoryError, ProcessLookupError):
            continue
        if b"lcfilm.cli" not in command or marker.encode() not in command:
            continue
        if launcher or not any(name in command[0] for name in LAUNCHERS):
            found.append(int(entry))
    assert found, f"no lcfilm process runs {marker}"
    return found


METRES = """name = "metres"
[geometry]
length = {length}
width = {width}
thickness = {thickness}
[[layers]]
fraction = 0.5
tilt = 90.0
[[layers]]
fraction = 0.5
tilt = 0.0
[material]
E_parallel = {modulus}
E_perpendicular = {modulus}
[temperature]
start = 20.0
end = 60.0
[supports]
clamp = "x-min"
[model]
fidelity = "fast"
[output]
markers = [[{marker}, 0.0]]
"""


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_a_scene_in_metres_gives_the_answer_in_millimetres(ranks, write_scene, tmp_path):
    runs = {}
    for unit, scale, modulus in (("mm", 1.0, 1000.0), ("m", 1e-3, 1e9)):
        text = METRES.format(length=20.0 * scale, width=5.0 * scale, thickness=0.05 * scale, modulus=modulus,
                             marker=10.0 * scale)
        out = tmp_path / unit
        result = cli("run", str(write_scene(text, f"{unit}.toml")), "--out", str(out), ranks=ranks)
        assert result.returncode == 0, result.stderr[-2000:]
        runs[unit] = json.loads((out / "summary.json").read_text())["final"]
    assert runs["m"]["turns"] == pytest.approx(runs["mm"]["turns"], rel=1e-6)
    assert np.allclose(np.array(runs["m"]["markers"]) * 1e3, runs["mm"]["markers"], rtol=0, atol=1e-6)


@pytest.mark.parametrize("ranks", RANKS, ids=IDS)
def test_valid_extremes_run(ranks, write_scene, tmp_path):
    # A stack of 1000 plies (each 50 nm of a 50 µm film): the probes find the points on the ply boundaries.
    plies = "".join(f"[[layers]]\nfraction = 0.001\ntilt = {90.0 * (1 - k / 999):.6f}\n" for k in range(1000))
    stack = write_scene(f"""name = "plies"
[geometry]
length = 2.0
width = 0.5
thickness = 0.05
{plies}
[temperature]
start = 20.0
end = 30.0
[model]
fidelity = "fast"
size = 0.5
""", "plies.toml")
    result = cli("run", str(stack), "--out", str(tmp_path / "plies"), ranks=ranks)
    assert result.returncode == 0, result.stderr[-2000:]
    assert json.loads((tmp_path / "plies" / "summary.json").read_text())["final"]["turns"] > 0
    # A rectangle given as a polygon of 2000 vertices (its straight runs finely sampled), clamped at x-min.
    t = np.linspace(0.0, 50.0, 2000, endpoint=False)
    outline = [(s, -2.5) if s < 20 else (20.0, s - 22.5) if s < 25 else (45.0 - s, 2.5) if s < 45 else
               (0.0, 47.5 - s) for s in t]
    vertices = ", ".join(f"[{float(x)!r}, {float(y)!r}]" for x, y in outline)  # numpy 2 reprs are not TOML
    polygon = write_scene(small_bilayer("polygon").replace('shape = "rectangle"', 'shape = "polygon"')
                          .replace("length = 10.0\nwidth = 2.0\n", f"vertices = [{vertices}]\n")
                          .replace("thickness = { kind = \"linear\", start = 0.05, end = 0.03, from = [0, 0], "
                                   "to = [10, 0] }", "thickness = 0.05")
                          .replace("size = 0.5\nsize_across = 1.0\n", "size = 2.0\n")
                          .replace("[model]\n", '[supports]\nclamp = "x-min"\n[model]\n'), "polygon.toml")
    result = cli("run", str(polygon), "--out", str(tmp_path / "polygon"), ranks=ranks)
    assert result.returncode == 0, result.stderr[-2000:]
    assert json.loads((tmp_path / "polygon" / "summary.json").read_text())["final"]["turns"] > 0.1


def test_the_python_entry_point_keeps_its_exit_code():
    result = subprocess.run([sys.executable, "-m", "lcfilm.cli", "check", str(ROOT / "missing.toml")],
                            capture_output=True, text=True, timeout=TIMEOUT)
    fails(result, 2, "cannot read scene file")


def test_a_folder_lcfilm_did_not_write_keeps_its_files(scene, tmp_path):
    out = tmp_path / "mine"
    (out / "plots").mkdir(parents=True)
    (out / "plots" / "figure.pdf").write_text("mine")
    assert cli("run", str(scene), "--out", str(out), "--pictures").returncode == 0
    assert (out / "plots" / "figure.pdf").read_text() == "mine"  # only a directory lcfilm wrote is cleared
    again = cli("run", str(scene), "--out", str(out), "--pictures")  # the same scene, the same override
    assert again.returncode == 0, again.stderr[-2000:]
    assert list((out / "pictures").glob("*.png"))
    assert (out / "plots" / "figure.pdf").read_text() == "mine"  # clearing a run takes only what lcfilm wrote
