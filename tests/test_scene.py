"""Scene validation: bad input is rejected before meshing, naming the key and what was expected."""

import numpy as np
import pytest
from conftest import run_cli

from lcfilm.scene import Material, Ply, Scene, SceneError, Table, Thickness

GOOD = """
name = "ok"
[geometry]
shape = "rectangle"
length = 10.0
width = 2.0
thickness = 0.05
[director]
profile = "splay"
tilt_bottom = 90.0
tilt_top = 0.0
[material]
E_parallel = 1000.0
[temperature]
start = 20.0
end = 60.0
"""


def test_good_scene_parses(write_scene):
    scene = Scene.from_toml(write_scene(GOOD))
    assert scene.director.profile == "splay"
    assert scene.geometry.thickness.value == 0.05
    assert scene.material.E_parallel == 1000.0


@pytest.mark.parametrize(
    "change, key, expected",
    [
        (("[material]", "[material]\ncolour = 3"), "material.colour", "unknown key"),
        (("length = 10.0", 'length = "ten"'), "geometry.length", "expected a number"),
        (("thickness = 0.05", "thickness = -0.01"), "geometry.thickness", "positive"),
        (("thickness = 0.05", 'thickness = { kind = "linear", start = 0.0, end = 0.02, from = [0, 0], '
          "to = [10, 0] }"), "geometry.thickness.start", "positive"),
        (("E_parallel = 1000.0", "E_parallel = 1000.0\nnu_parallel = 0.8"), "material.nu_parallel", "|nu_parallel| <"),
        (("E_parallel = 1000.0", "E_parallel = 1000.0\nnu_perpendicular = 1.2"), "material.nu_perpendicular",
         "-1 < nu_perpendicular < 1"),
        (('shape = "rectangle"', 'shape = "hexagon"'), "geometry.shape", "expected 'rectangle'"),
        (('profile = "splay"', 'profile = "zigzag"'), "director.profile", "expected 'uniform'"),
        (('[temperature]', '[director.in_plane]\npattern = "spiral"\n[temperature]'), "director.in_plane.pattern",
         "expected 'uniform'"),
        (("[temperature]", "[supports]\nclamp = 'y-min'\n[temperature]"), "supports.clamp", "expected 'x-min'"),
        (("[temperature]", "[model]\nfidelity = 'ultra'\n[temperature]"), "model.fidelity", "expected one of"),
    ],
)
def test_bad_scene_names_the_key(write_scene, change, key, expected):
    old, new = change
    text = GOOD.replace(old, new, 1)
    assert text != GOOD
    with pytest.raises(SceneError) as info:
        Scene.from_toml(write_scene(text))
    assert info.value.path == key
    assert expected in str(info.value)


def test_layer_fractions_must_sum_to_one(write_scene):
    text = GOOD.replace('[director]\nprofile = "splay"\ntilt_bottom = 90.0\ntilt_top = 0.0\n',
                        "[[layers]]\nfraction = 0.5\ntilt = 90.0\n[[layers]]\nfraction = 0.4\ntilt = 0.0\n")
    with pytest.raises(SceneError) as info:
        Scene.from_toml(write_scene(text))
    assert info.value.path == "layers"
    assert "summing to 1" in str(info.value)


def test_toml_syntax_error_gives_the_line(write_scene):
    with pytest.raises(SceneError) as info:
        Scene.from_toml(write_scene(GOOD.replace("width = 2.0", "width = = 2.0")))
    assert "line 6" in str(info.value)  # GOOD starts with a blank line


def test_cli_check_exits_2_without_traceback(write_scene):
    path = write_scene(GOOD.replace("[material]", "[material]\ncolour = 3"))
    result = run_cli("check", str(path))
    assert result.returncode == 2
    assert "material.colour" in result.stderr
    assert "Traceback" not in result.stderr + result.stdout


def test_cli_check_prints_resolved_model(write_scene):
    result = run_cli("check", str(write_scene(GOOD)))
    assert result.returncode == 0, result.stderr
    assert "cells_per_ply" in result.stdout and "DOFs" in result.stdout


def test_per_ply_material_overrides(write_scene):
    text = GOOD.replace('[director]\nprofile = "splay"\ntilt_bottom = 90.0\ntilt_top = 0.0\n',
                        "[[layers]]\nfraction = 0.5\ntilt = 90.0\n[[layers]]\nfraction = 0.5\ntilt = 0.0\n"
                        "material = { E_parallel = 500.0, E_perpendicular = 500.0 }\n")
    scene = Scene.from_toml(write_scene(text))
    assert scene.ply_material(0).E_parallel == 1000.0
    assert scene.ply_material(1).E_parallel == 500.0
    assert scene.ply_material(1).alpha_parallel == scene.material.alpha_parallel


def test_tables_from_csv_and_interpolation(write_scene, tmp_path):
    (tmp_path / "strain.csv").write_text("temperature,strain_parallel,strain_perpendicular\n"
                                         "20,0,0\n60,-0.004,0.012\n100,-0.01,0.02\n")
    text = GOOD.replace("E_parallel = 1000.0", 'E_parallel = 1000.0\nstrain_parallel = "strain.csv"\n'
                        'strain_perpendicular = "strain.csv"')
    scene = Scene.from_toml(write_scene(text))
    par, perp = scene.material.strains(40.0)
    assert par == pytest.approx(-0.002)
    assert perp == pytest.approx(0.006)
    assert scene.material.strains(200.0) == (pytest.approx(-0.01), pytest.approx(0.02))


def test_missing_csv_column_is_named(write_scene, tmp_path):
    (tmp_path / "strain.csv").write_text("temperature,eps\n20,0\n60,1\n")
    text = GOOD.replace("E_parallel = 1000.0", 'E_parallel = 1000.0\nstrain_parallel = "strain.csv"\n'
                        'strain_perpendicular = "strain.csv"')
    with pytest.raises(SceneError) as info:
        Scene.from_toml(write_scene(text))
    assert info.value.path == "material.strain_parallel"
    assert "lacks columns" in str(info.value)


def test_dataclasses_validate_in_python():
    with pytest.raises(SceneError, match="geometry.thickness"):
        Thickness(kind="uniform", value=0.0)
    with pytest.raises(SceneError, match="layers\\[2\\].fraction"):
        Ply(fraction=1.5, index=2)
    with pytest.raises(SceneError, match="increasing"):
        Table((20.0, 10.0), (0.0, 1.0))
    with pytest.raises(SceneError, match="material.E_parallel"):
        Material(E_parallel=-1.0)


def test_cli_reports_toml_syntax_errors_with_exit_2(write_scene):
    result = run_cli("run", str(write_scene(GOOD.replace("width = 2.0", "width = = 2.0"))))
    assert result.returncode == 2
    assert "TOML syntax error" in result.stderr and "line 6" in result.stderr
    assert "Traceback" not in result.stderr


def test_ply_fractions_against_thickness_from_toml_and_csv(write_scene, tmp_path):
    (tmp_path / "plies.csv").write_text("# representative SEM depths\nthickness,bottom,top\n"
                                        "0.015,0.4,0.6\n0.035,0.3,0.7\n")
    layers = ('[[layers]]\ntilt = 90.0\nfraction = { file = "plies.csv", column = "bottom" }\n'
              '[[layers]]\ntilt = 0.0\nfraction = { thickness = [0.015, 0.035], value = [0.6, 0.7] }\n')
    text = GOOD.replace('[director]\nprofile = "splay"\ntilt_bottom = 90.0\ntilt_top = 0.0\n', layers)
    scene = Scene.from_toml(write_scene(text))
    assert scene.varying_ply_fractions
    assert scene.ply_fractions_at(0.025) == pytest.approx([0.35, 0.65])
    assert scene.ply_fractions_at(0.05) == pytest.approx([0.3, 0.7])  # held beyond the table
    bad = text.replace("column = \"bottom\"", "column = \"middle\"")
    with pytest.raises(SceneError, match=r"layers\[0\].fraction: CSV plies.csv lacks columns \['middle'\]"):
        Scene.from_toml(write_scene(bad))
    bad = text.replace("value = [0.6, 0.7]", "value = [0.6, \"a\"]")
    with pytest.raises(SceneError, match=r"layers\[1\].fraction.value: expected a list of numbers"):
        Scene.from_toml(write_scene(bad))


@pytest.mark.parametrize("output, key", [('pictures = ["soon"]', "output.pictures[0]"),
                                         ('picture_field = "colour"', "output.picture_field"),
                                         ('pictures = ["last"]\nvtk = false', "output.pictures")])
def test_bad_pictures_name_the_key(write_scene, output, key):
    with pytest.raises(SceneError) as info:
        Scene.from_toml(write_scene(GOOD + f"[output]\n{output}\n"))
    assert info.value.path == key


def test_solver_method_defaults_to_auto_and_is_checked(write_scene):
    assert Scene.from_toml(write_scene(GOOD)).solver.method == "auto"
    with pytest.raises(SceneError, match="solver.method: expected 'auto', 'steps' or 'arc-length'"):
        Scene.from_toml(write_scene(GOOD + '[solver]\nmethod = "riks"\n'))


@pytest.mark.parametrize("vertices, line", [
    (((0.0, -15.0), (25.980762, 0.0), (0.0, 15.0)), ((0.0, 0.0), (25.980762, 0.0))),  # the seed's triangle
    (((0.0, -7.5), (30.0, -7.5), (38.660254, 7.5), (8.660254, 7.5)), ((4.330127, 0.0), (34.330127, 0.0))),
    (((0.0, 0.0), (10.0, 0.0), (10.0, 4.0), (0.0, 4.0)), ((0.0, 2.0), (10.0, 2.0))),
])
def test_a_polygon_s_default_centerline_spans_the_film_at_mid_height(vertices, line):
    """Along x at mid-height from edge to edge: a parallelogram's extreme x are not on that line (its
    centerline began outside the film, and the run stopped)."""
    from lcfilm.scene import Geometry

    start, end = Geometry(shape="polygon", vertices=vertices).default_centerline()
    assert np.allclose([start, end], line, rtol=0, atol=1e-12)


def test_a_shell_model_refuses_the_solid_models_mesh_keys():
    """The shell meshes the outline alone, with triangles: keys for cells through the thickness, their shape or
    the section's state across the width mean nothing to it, and are refused by name rather than ignored."""
    from lcfilm.scene import Model

    assert Model(kind="shell").kind == "shell"
    for key, value in (("cells_through_thickness", 4), ("cell", "tetrahedron"), ("across", "plane-strain")):
        with pytest.raises(SceneError, match=f"model.{key}"):
            Model(kind="shell", **{key: value})
