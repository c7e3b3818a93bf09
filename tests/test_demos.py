"""Every demo runs, in a fast mode, in a temporary folder (as dolfinx's demo tests do)."""

import os
import shutil
import subprocess
import sys

import pytest
from conftest import ROOT

DEMOS = sorted((ROOT / "demos").glob("*.py"))


@pytest.mark.parametrize("demo", DEMOS, ids=[d.name for d in DEMOS])
def test_demo_runs(demo, tmp_path):
    for path in (ROOT / "demos").iterdir():
        if path.suffix in (".toml", ".csv"):
            shutil.copy(path, tmp_path)
    env = dict(os.environ, LCFILM_FAST="1", MPLBACKEND="Agg")
    result = subprocess.run([sys.executable, str(demo)], cwd=tmp_path, env=env, capture_output=True, text=True,
                            timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert list((tmp_path / "output").glob("*.png")), "the demo wrote no plot"
