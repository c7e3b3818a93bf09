"""docs/first-scene.md: every command it shows runs, in a fresh folder, and does what the page says."""

import json
import os
import re
import shlex
import shutil
import subprocess
import sys

import pytest
from conftest import ROOT

PAGE = ROOT / "docs" / "first-scene.md"


def commands() -> list[str]:
    """The ``$ `` lines of the page's console blocks, in order."""
    blocks = re.findall(r"```console\n(.*?)```", PAGE.read_text(), flags=re.S)
    return [line[2:] for block in blocks for line in block.splitlines() if line.startswith("$ ")]


def test_the_page_shows_the_steps():
    shown = commands()
    assert len(shown) >= 6
    for step in ("lcfilm check", "lcfilm run", "summary.json", "lcfilm render"):
        assert any(step in command for command in shown), step


def test_every_command_of_the_first_scene_runs(tmp_path):
    pytest.importorskip("pyvista")
    (tmp_path / "demos").mkdir()
    shutil.copy(ROOT / "demos" / "bilayer_m1.toml", tmp_path / "demos")
    # The page's commands run from the repository's root, with `make setup`'s .venv: here the same
    # interpreter that runs the tests.
    python = shlex.quote(sys.executable)
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    for command in commands():
        command = re.sub(r"\.venv/bin/(lcfilm|python)\b",
                         lambda m: f"{python} -m lcfilm.cli" if m.group(1) == "lcfilm" else python, command)
        result = subprocess.run(["bash", "-c", command], cwd=tmp_path, capture_output=True, text=True, timeout=600,
                                env=env)
        assert result.returncode == 0, f"{command}\n{result.stdout}\n{result.stderr}"
        if "summary.json" in command:
            status, temperature, *_ = result.stdout.split()
            assert (status, float(temperature)) == ("completed", 60.0)
    summary = json.loads((tmp_path / "results" / "my-film" / "summary.json").read_text())
    assert summary["name"] == "my-film" and summary["model"]["fidelity"] == "fast"  # the three keys took
    assert summary["final"]["turns"] > 0.1  # the planar top contracts: it bends towards +z
    assert list((tmp_path / "results" / "my-film" / "pictures").glob("film_curvature_*.png"))
