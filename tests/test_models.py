"""Model choice (section, half, 3D), their agreement, and the small input checks."""

from dataclasses import replace

import pytest
from conftest import run_cli, small_bilayer

from lcfilm.plan.models import choose
from lcfilm.run.solve import solve
from lcfilm.scene import Geometry, InPlane, Scene, SceneError, Thickness
from lcfilm.validation import bilayer_case

STRIP = bilayer_case("strip", 1.0, delta_T=30.0, thickness=Thickness(kind="linear", start=0.05, end=0.03,
                                                                       start_point=(0.0, 0.0), end_point=(10.0, 0.0)))
SMALL = replace(STRIP.scene, geometry=replace(STRIP.scene.geometry, length=10.0, width=2.0))


def with_model(scene: Scene, **model) -> Scene:
    return replace(scene, model=replace(scene.model, **model))


def test_auto_picks_the_cheapest_model_the_scene_allows():
    assert choose(SMALL).model == "section"
    # At accurate, not the section (an approximation): the half, exact by symmetry.
    assert choose(with_model(SMALL, fidelity="accurate")).model == "half"
    # A director pattern that varies across the width rules the section out; symmetric, it allows the half.
    radial = replace(SMALL, director=replace(SMALL.director, in_plane=InPlane(pattern="radial", center=(5.0, 0.0))))
    choice = choose(radial)
    assert choice.model == "half"
    assert any("in_plane.pattern" in reason for reason in choice.checks[0].failed)
    # Off-centre, not even the half.
    skew = replace(radial, director=replace(radial.director, in_plane=InPlane(pattern="radial", center=(5.0, 0.3))))
    assert choose(skew).model == "3d"
    with pytest.raises(SceneError, match="model.kind"):
        choose(with_model(skew, kind="half"))
    tilted = replace(SMALL, layers=(SMALL.layers[0], replace(SMALL.layers[1], angle=30.0)))
    assert any("x–z plane" in reason for reason in choose(tilted).checks[0].failed)


def test_section_and_half_agree_with_the_whole_3d_film():
    """Same cells along x and through the thickness. The half is exact by symmetry (its mesh is half the
    3D one: same answer to the solver's tolerance); the section differs from 3D by its plane stress across
    the width and the clamp's boundary layer: measured 0.2 % here, 0.14 % on the proboscis roll."""
    model = dict(size=0.5, size_across=1.0, cells_through_thickness=1, fidelity="fast")
    runs = {kind: solve(with_model(SMALL, kind=kind, **model)) for kind in ("3d", "half", "section")}
    assert all(r.completed for r in runs.values())
    turns = {kind: r.final["turns"] for kind, r in runs.items()}
    assert turns["half"] == pytest.approx(turns["3d"], rel=1e-7)
    assert turns["section"] == pytest.approx(turns["3d"], rel=0.005)
    assert runs["half"].dofs < 0.6 * runs["3d"].dofs and runs["section"].dofs < 0.1 * runs["3d"].dofs
    energies = {kind: r.final["energy"] for kind, r in runs.items()}
    assert energies["half"] == pytest.approx(energies["3d"], rel=1e-6)  # the half's energy counts both halves
    # Plane stress stores no transverse stress: the section's energy lacks the 3D strip's σ_yy share
    # (29 % here), though the shape is the same.
    assert 0.5 * energies["3d"] < energies["section"] < energies["3d"]


def test_check_says_which_model_and_why(write_scene):
    result = run_cli("check", str(write_scene(small_bilayer("check-model"))))
    assert result.returncode == 0, result.stderr
    assert "model: section (auto:" in result.stdout
    assert "half: allowed" in result.stdout
    text = small_bilayer("check-3d").replace("[[layers]]\nfraction = 0.5\ntilt = 0.0",
                                            "[[layers]]\nfraction = 0.5\ntilt = 0.0\nangle = 20.0")
    result = run_cli("check", str(write_scene(text)))
    assert "model: 3d" in result.stdout and "section: not allowed: the director leaves the x–z plane" in result.stdout


def test_non_utf8_scene_is_an_invalid_scene(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(small_bilayer("caf\xe9").encode("latin-1"))
    result = run_cli("check", str(path))
    assert result.returncode == 2
    assert "invalid scene" in result.stderr and "UTF-8" in result.stderr and "Traceback" not in result.stderr


def test_self_intersecting_outline_is_rejected():
    bow_tie = ((0.0, 0.0), (4.0, 2.0), (4.0, 0.0), (0.0, 3.0))  # signed area 2: not zero, yet crossing
    with pytest.raises(SceneError, match="geometry.vertices.*cross"):
        Geometry(shape="polygon", vertices=bow_tie, thickness=Thickness(value=0.02))
    quadrilateral = ((0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (0.0, 3.0))
    Geometry(shape="polygon", vertices=quadrilateral, thickness=Thickness(value=0.02))


def test_first_run_prints_no_compiler_lines(write_scene, tmp_path):
    """The JIT's build lines stay quiet unless --verbose (a new cache directory forces a compilation)."""
    import os

    scene = write_scene(small_bilayer("jit", model="degree = 2"))
    env_cache = tmp_path / "jit-cache"
    os.environ["XDG_CACHE_HOME"] = str(env_cache)
    try:
        result = run_cli("run", str(scene), "--out", str(tmp_path / "out"))
    finally:
        del os.environ["XDG_CACHE_HOME"]
    assert result.returncode == 0, result.stderr
    assert "build_ext" not in result.stderr + result.stdout and "gcc" not in result.stderr + result.stdout
