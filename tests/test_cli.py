"""The command line: results directory, exit codes, failure keeps the converged steps, mpirun -n 2."""

import csv
import json

import numpy as np
import pytest
from conftest import ROOT, run_cli, small_bilayer

SCENE = small_bilayer("cli-bilayer", output="every = 2")


def test_run_writes_the_results_directory(write_scene, tmp_path):
    out = tmp_path / "results"
    result = run_cli("run", str(write_scene(SCENE)), "--out", str(out))
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed"
    for key in ("name", "message", "versions", "ranks", "dofs", "wall_time_s", "steps", "final"):
        assert key in summary
    assert set(summary["versions"]) == {"lcfilm", "dolfinx", "petsc"}
    assert summary["final"] == summary["steps"][-1]
    assert summary["final"]["temperature"] == pytest.approx(50.0)
    assert summary["final"]["turns"] > 0.1  # bends towards +z: planar top contracts
    assert len(summary["final"]["tip"]) == 3
    temps = [s["temperature"] for s in summary["steps"]]
    assert temps == sorted(temps) and temps[0] == 20.0
    with open(out / "centerline.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["step", "temperature", "s", "x", "y", "z"]
    steps = sorted({int(r["step"]) for r in rows})
    assert steps[0] == 0 and steps[-1] == summary["final"]["step"]
    assert (out / "film.pvd").exists()


def test_deformed_film_is_readable_by_meshio(write_scene, tmp_path):
    meshio = pytest.importorskip("meshio")
    out = tmp_path / "results"
    assert run_cli("run", str(write_scene(SCENE)), "--out", str(out)).returncode == 0
    summary = json.loads((out / "summary.json").read_text())
    frames = sorted((out / "frames").glob("film_*.vtu"))
    assert len(frames) >= 2 and (out / "film.pvd").exists()
    mesh = meshio.read(frames[-1])
    assert mesh.cells[0].type == "hexahedron"
    displacement = mesh.point_data["displacement"]
    assert displacement.shape == (len(mesh.points), 3)
    # The deformed tip (x = L, mid-width, mid-thickness) lies among the deformed vertices.
    deformed = mesh.points + displacement
    tip = np.array(summary["final"]["tip"])
    assert np.min(np.linalg.norm(deformed - tip, axis=1)) < 0.05
    assert {"director_z", "ply", "temperature", "curvature", "gaussian_curvature"} <= set(mesh.cell_data)
    assert np.allclose(mesh.cell_data["temperature"][0], summary["final"]["temperature"])
    # Curvature field against the run's mean curvature (2π turns / L): same sign and scale.
    kappa = mesh.cell_data["curvature"][0]
    assert np.median(kappa) == pytest.approx(summary["final"]["mean_curvature"], rel=0.25)


def test_failed_solve_exits_1_and_keeps_converged_steps(write_scene, tmp_path):
    text = SCENE.replace("[output]", "[solver]\ninitial_step = 10.0\nmin_step = 2.0\nmax_iterations = 3\n"
                         "[output]")
    out = tmp_path / "results"
    result = run_cli("run", str(write_scene(text)), "--out", str(out))
    assert result.returncode == 1
    assert "did not converge" in result.stdout
    assert "Traceback" not in result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert "did not converge beyond" in summary["message"]
    assert summary["steps"][0]["temperature"] == 20.0
    assert summary["final"] == summary["steps"][-1]


def test_petsc_options_reach_the_solver(write_scene, tmp_path):
    result = run_cli("run", str(write_scene(SCENE)), "--out", str(tmp_path / "r"),
                     "--petsc-option", "snes_max_it=1")
    assert result.returncode == 1  # one Newton iteration cannot converge


def test_a_matrix_free_operator_gives_the_assembled_answer(write_scene, tmp_path):
    """With ``snes_mf_operator`` the assembled Jacobian is only GMRES's preconditioner (PETSc then passes
    the solver two matrices, and the assembly must go into the second)."""
    path = write_scene(SCENE)
    assembled, free = tmp_path / "assembled", tmp_path / "free"
    assert run_cli("run", str(path), "--out", str(assembled)).returncode == 0
    result = run_cli("run", str(path), "--out", str(free), "--petsc-option", "snes_mf_operator=1",
                     "--petsc-option", "ksp_type=gmres", "--petsc-option", "ksp_rtol=1e-10")
    assert result.returncode == 0, result.stderr
    a, b = (json.loads((d / "summary.json").read_text())["final"] for d in (assembled, free))
    assert b["turns"] == pytest.approx(a["turns"], rel=1e-6)


@pytest.mark.mpi
def test_mpirun_two_ranks_gives_the_serial_answer(write_scene, tmp_path):
    path = write_scene(SCENE)
    serial, parallel = tmp_path / "serial", tmp_path / "parallel"
    assert run_cli("run", str(path), "--out", str(serial)).returncode == 0
    result = run_cli("run", str(path), "--out", str(parallel), mpi=2)
    assert result.returncode == 0, result.stderr
    a = json.loads((serial / "summary.json").read_text())
    b = json.loads((parallel / "summary.json").read_text())
    assert b["ranks"] == 2 and a["ranks"] == 1
    assert b["final"]["turns"] == pytest.approx(a["final"]["turns"], rel=1e-6)
    assert b["final"]["tip"] == pytest.approx(a["final"]["tip"], rel=1e-6, abs=1e-9)
    assert result.stdout.count("results in") == 1  # rank 0 alone prints
    meshio = pytest.importorskip("meshio")
    frames = [meshio.read(sorted((d / "frames").glob("*.vtu"))[-1]) for d in (serial, parallel)]
    assert len(frames[1].cells[0].data) == len(frames[0].cells[0].data)
    tips = [np.max(f.points[:, 0] + f.point_data["displacement"][:, 0]) for f in frames]
    assert tips[1] == pytest.approx(tips[0], rel=1e-9)


def test_check_and_help():
    assert run_cli("--help").returncode == 0
    for command in ("run", "check", "validate"):
        assert run_cli(command, "--help").returncode == 0
    result = run_cli("check", str(ROOT / "demos" / "bilayer_m1.toml"))
    assert result.returncode == 0, result.stderr


@pytest.mark.mpi
def test_check_and_validate_under_mpirun():
    assert run_cli("check", str(ROOT / "demos" / "bilayer_m1.toml"), mpi=2).returncode == 0
    result = run_cli("validate", "--fidelity", "fast", "--case", "bilayer-unequal", mpi=2)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.count("max |error|") == 1


def test_validate_prints_a_table_and_passes():
    result = run_cli("validate", "--fidelity", "fast", "--case", "bilayer-unequal")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "bilayer-unequal" in result.stdout and "max |error|" in result.stdout and "ok" in result.stdout
    assert run_cli("validate", "--case", "nonsense").returncode == 2  # bad input


@pytest.mark.mpi
def test_proboscis_scene_under_mpirun_gives_the_serial_answer(tmp_path):
    """Tabulated ply fractions, moduli and strains and the curvature field, shortened to 19 → 45 °C."""
    text = (ROOT / "demos" / "proboscis_roll.toml").read_text()
    text = text.replace('"proboscis/', f'"{ROOT / "demos" / "proboscis"}/').replace("end = 100.0", "end = 45.0")
    text = text.replace('fidelity = "balanced"', 'fidelity = "fast"')
    path = tmp_path / "proboscis.toml"
    path.write_text(text)
    serial, parallel = tmp_path / "serial", tmp_path / "parallel"
    assert run_cli("run", str(path), "--out", str(serial)).returncode == 0
    result = run_cli("run", str(path), "--out", str(parallel), mpi=2)
    assert result.returncode == 0, result.stderr
    a, b = (json.loads((d / "summary.json").read_text()) for d in (serial, parallel))
    assert a["final"]["turns"] > 0.3
    assert b["final"]["turns"] == pytest.approx(a["final"]["turns"], rel=1e-6)
    meshio = pytest.importorskip("meshio")
    curvature = [np.sort(meshio.read(sorted((d / "frames").glob("*.vtu"))[-1]).cell_data["curvature"][0])
                 for d in (serial, parallel)]
    assert curvature[1] == pytest.approx(curvature[0], rel=1e-6, abs=1e-9)


def test_global_flags_go_before_or_after_the_subcommand():
    scene = str(ROOT / "demos" / "bilayer_m1.toml")
    for args in (("--quiet", "check", scene), ("check", scene, "--quiet"), ("check", "--debug", scene)):
        result = run_cli(*args)
        assert result.returncode == 0, (args, result.stderr)
        assert "resolved model:" in result.stdout
    from lcfilm.cli import build_parser

    # Given after the subcommand, a flag is not reset by the subcommand's own default; given before, it holds.
    assert build_parser().parse_args(["--verbose", "check", scene, "--quiet"]).verbose is True
    assert build_parser().parse_args(["check", scene, "--quiet"]).quiet is True
    assert build_parser().parse_args(["check", scene]).quiet is False


def test_version():
    import lcfilm

    result = run_cli("--version")
    assert result.returncode == 0
    assert result.stdout.strip() == f"lcfilm {lcfilm.__version__}"
