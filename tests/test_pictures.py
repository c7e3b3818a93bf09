"""Pictures (pyvista, off-screen) and plots of a results directory: real images, checked not blank."""

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import run_cli, small_bilayer

SCENE = small_bilayer("pictures", model="degree = 2", output='pictures = [40.0, "last"]')


def picture_statistics(path):
    """(fraction of pixels that are not the white background, fraction that are coloured)."""
    from PIL import Image

    rgb = np.asarray(Image.open(path).convert("RGB")).astype(float)
    background = np.all(rgb > 250, axis=2)
    saturation = rgb.max(axis=2) - rgb.min(axis=2)
    return 1.0 - background.mean(), (saturation > 40).mean()


def assert_not_blank(path):
    drawn, coloured = picture_statistics(path)
    assert drawn > 0.02, f"{path.name}: only {100 * drawn:.2f} % of the pixels drawn"
    assert coloured > 0.01, f"{path.name}: only {100 * coloured:.2f} % coloured pixels (no field shown)"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("pictures")
    scene = folder / "scene.toml"
    scene.write_text(SCENE)
    out = folder / "results"
    result = run_cli("run", str(scene), "--out", str(out))
    assert result.returncode == 0, result.stderr
    return out


def test_dolfinx_and_pyvista_share_one_process_with_debian_numpy():
    code = ("import dolfinx, numpy, pyvista, petsc4py; from petsc4py import PETSc; "
            "print(numpy.__file__, numpy.__version__, pyvista.__version__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    numpy_file, _, _ = out.stdout.split()
    assert numpy_file.startswith("/usr/lib/python3/dist-packages/"), numpy_file  # Debian's, not PyPI's


def test_scene_pictures_are_written_and_not_blank(results):
    pictures = sorted((results / "pictures").glob("*.png"))
    assert len(pictures) == 2  # 40 °C (the nearest written frame) and the last
    for path in pictures:
        assert_not_blank(path)


def test_render_another_field_and_an_animation(results):
    out = run_cli("render", str(results), "--field", "tilt", "--at", "first", "--animate", "--size", "320x240")
    assert out.returncode == 0, out.stderr
    first = results / "pictures" / "film_tilt_0000.png"
    assert_not_blank(first)
    from PIL import Image

    assert Image.open(first).size == (320, 240)
    animations = list((results / "pictures").glob("film_tilt.*"))
    assert len(animations) == 1
    if animations[0].suffix == ".gif":
        frames = json.loads((results / "summary.json").read_text())["steps"]
        assert Image.open(animations[0]).n_frames == len(frames)
        # Every 2nd frame, and the last.
        out = run_cli("render", str(results), "--field", "tilt", "--animate", "--every", "2", "--size", "320x240")
        assert out.returncode == 0, out.stderr
        n = len(frames)
        assert Image.open(animations[0]).n_frames == len(range(0, n, 2)) + (1 if (n - 1) % 2 else 0) < n
    out = run_cli("render", str(results), "--animate", "--every", "0")
    assert out.returncode == 2 and "--every" in out.stderr


def test_render_rejects_an_unknown_field(results):
    out = run_cli("render", str(results), "--field", "colour")
    assert out.returncode == 2
    assert "invalid choice" in out.stderr


def test_plot_writes_the_summary_plots(results):
    out = run_cli("plot", str(results))
    assert out.returncode == 0, out.stderr
    path = results / "plots" / "summary_temperature.png"
    drawn, _ = picture_statistics(path)
    assert drawn > 0.05
    assert not (results / "plots" / "summary_arc_length.png").exists()  # temperature steps only


@pytest.mark.mpi
def test_pictures_under_mpirun(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(small_bilayer("pictures", model="degree = 2"))
    out = tmp_path / "results"
    result = run_cli("run", str(scene), "--out", str(out), "--pictures", mpi=2)
    assert result.returncode == 0, result.stderr
    pictures = list((out / "pictures").glob("*.png"))
    assert len(pictures) == 1
    assert_not_blank(pictures[0])


def test_plot_of_a_continuation_run_has_an_arc_length_plot(tmp_path):
    """A path that turns back in T (values as a snap-through's): plotted against arc length too."""
    temps = [20.0, 40.0, 60.0, 55.0, 45.0]
    steps = [{"step": i, "temperature": T, "turns": 0.1 * i, "mean_curvature": 0.01 * i, "tip": [10.0 - i, 0.0, i],
              "arc_length": 10.0 * i} for i, T in enumerate(temps)]
    (tmp_path / "summary.json").write_text(json.dumps({"name": "turning", "status": "completed", "steps": steps}))
    out = run_cli("plot", str(tmp_path))
    assert out.returncode == 0, out.stderr
    for name in ("summary_temperature.png", "summary_arc_length.png"):
        assert picture_statistics(tmp_path / "plots" / name)[0] > 0.05


def test_plot_of_a_folder_without_summary_fails_clearly(tmp_path):
    out = run_cli("plot", str(tmp_path))
    assert out.returncode == 2  # bad input
    assert "holds no summary.json" in out.stderr


def test_frames_of_a_dynamic_run_are_labelled_by_time_while_it_runs(tmp_path):
    from lcfilm.post.pictures import _dynamic

    for summary, expected in (({"steps": [{"kinetic_energy": 0.0}]}, True),  # running: no dynamics record yet
                              ({"dynamics": {"energy_growth": 0.0}, "steps": []}, True),
                              ({"steps": [{"temperature": 20.0}]}, False), ({}, False)):
        (tmp_path / "summary.json").write_text(json.dumps(summary))
        assert _dynamic(tmp_path) is expected, summary
