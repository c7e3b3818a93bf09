"""Shared helpers: small scenes, the CLI, and mpirun."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from lcfilm import configure_logging

ROOT = Path(__file__).resolve().parent.parent
configure_logging(verbose=False, quiet=True)


def lcfilm_command() -> list[str]:
    return [sys.executable, "-m", "lcfilm.cli"]


def run_cli(*args: str, cwd: Path | None = None, mpi: int = 0, timeout: int = 900) -> subprocess.CompletedProcess:
    command = lcfilm_command() + list(args)
    if mpi:
        command = mpirun(mpi) + command
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def mpirun(ranks: int) -> list[str]:
    launcher = shutil.which("mpirun") or shutil.which("mpiexec")
    if launcher is None:
        pytest.skip("mpirun is not installed")
    return [launcher, "--allow-run-as-root", "--oversubscribe", "-n", str(ranks)]


def script_on_ranks(script: str, out: Path, ranks: int = 2, args: list[str] = ()) -> dict:
    """Run a test module as a script under mpirun (its ``__main__`` writes a JSON record to ``out``, rank 0) and
    return the record. Python's own copy of the environment: the one MPI's initialisation in this process has
    added to would make the launcher fail."""
    done = subprocess.run(mpirun(ranks) + [sys.executable, script, str(out), *args], capture_output=True, text=True,
                          timeout=900, env=dict(os.environ))
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    return json.loads(Path(out).read_text())


SMALL_BILAYER = """
name = "{name}"
[geometry]
shape = "rectangle"
length = 10.0
width = 2.0
thickness = {{ kind = "linear", start = 0.05, end = 0.03, from = [0, 0], to = [10, 0] }}
[[layers]]
fraction = 0.5
tilt = 90.0
[[layers]]
fraction = 0.5
tilt = 0.0
[material]
E_parallel = 1000.0
E_perpendicular = 1000.0
[temperature]
start = 20.0
end = 50.0
[model]
size = 0.5
size_across = 1.0
cells_through_thickness = 1
{model}
[output]
{output}
"""


def small_bilayer(name: str, model: str = "", output: str = "") -> str:
    """A tapered bilayer strip that solves in seconds (scene-file text); extra [model]/[output] lines."""
    return SMALL_BILAYER.format(name=name, model=model, output=output)


@pytest.fixture
def write_scene(tmp_path):
    """Write a TOML text to a scene file in tmp_path and return its path."""

    def write(text: str, name: str = "scene.toml") -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path

    return write


def small(scene, **model):
    """The same scene on a coarse model (tests only)."""
    return replace(scene, model=replace(scene.model, **model))
