"""Shared helpers: small scenes, the CLI, and mpirun."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from lcfilm.cli import configure_logging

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
