"""The section of outlines other than a rectangle (issue 26): a film mirror-symmetric about the x axis that
curls about y is one x–z section weighted by its width w(x). Known answers first: w(x) itself, a triangular
cantilever's sag under its own weight (a third of the rectangle's), the weight; then what ``check`` says."""

from __future__ import annotations

import json

import numpy as np
import pytest
import tomllib
from conftest import run_cli
from test_loads import CANTILEVER

from lcfilm.plan import fidelity
from lcfilm.plan.models import section_eligibility
from lcfilm.plan.section import section_state, section_strip
from lcfilm.run.solve import solve
from lcfilm.scene import scene_from_dict
from lcfilm.scene.geometry import Geometry

G, DENSITY, H, L, W = 9810.0, 1.2e-9, 0.05, 10.0, 1.0

# A narrow triangle (base 1 mm at x = 0, apex at x = 10 mm) clamped at its base, sagging under its own weight:
# ν = 0 (so plane stress and plane strain agree) and ρ g L³ / (E h²) = 4.7e-3 ≪ 1 (a small deflection).
SAGGING = (CANTILEVER.replace('name = "sagging cantilever"', 'name = "sagging {shape}"')
           .replace("length = 10.0\nwidth = 1.0", "{outline}")
           .replace("alpha_perpendicular = 0.0", "alpha_perpendicular = 0.0\nnu_parallel = 0.0\nnu_perpendicular = 0.0")
           .replace('fidelity = "balanced"', 'fidelity = "balanced"\nkind = "section"'))
TRIANGLE = 'shape = "polygon"\nvertices = [[0.0, -0.5], [10.0, 0.0], [0.0, 0.5]]'
RECTANGLE = 'length = 10.0\nwidth = 1.0'


def _scene(text: str, **fields):
    return scene_from_dict(tomllib.loads(text.format(**fields)))


def test_the_width_of_a_symmetric_outline_along_x():
    triangle = section_strip(Geometry(shape="polygon", vertices=((0.0, -15.0), (25.980762, 0.0), (0.0, 15.0))))
    assert (triangle.start, triangle.length, triangle.width) == pytest.approx((0.0, 25.980762, 30.0), rel=1e-12)
    x = np.linspace(0.0, 25.980762, 7)
    assert triangle.chord(x) == pytest.approx(30.0 * (1.0 - x / 25.980762), abs=1e-9)
    # A symmetric trapezoid (an arrow's head on a stem): two slabs, w jumps at x = 4 where the head starts.
    arrow = section_strip(Geometry(shape="polygon", vertices=((0, -1), (4, -1), (4, -3), (7, 0), (4, 3), (4, 1),
                                                              (0, 1))))
    assert arrow.chord(np.array([2.0, 5.5])) == pytest.approx([2.0, 3.0])
    assert arrow.width == pytest.approx(6.0)
    # The mesh's nodes along x: cells of at most the size, the vertices' x among them (w linear in each cell).
    nodes = arrow.nodes(1.5)
    assert 4.0 in nodes and nodes[0] == 0.0 and nodes[-1] == 7.0 and np.diff(nodes).max() <= 1.5 + 1e-12
    assert section_strip(Geometry(length=20.0, width=5.0)).uniform


def test_which_outlines_the_section_takes():
    def eligibility(vertices):
        scene = _scene(SAGGING, shape="outline", outline=f'shape = "polygon"\nvertices = {vertices}')
        return section_eligibility(scene)

    assert eligibility("[[0.0, -15.0], [25.98, 0.0], [0.0, 15.0]]").allowed  # the seed's triangle
    assert eligibility("[[0.0, -10.0], [20.0, -5.0], [20.0, 5.0], [0.0, 10.0]]").allowed  # a trapezoid
    skewed = eligibility("[[0.0, -7.5], [30.0, -7.5], [40.0, 7.5], [10.0, 7.5]]")  # a parallelogram
    assert not skewed.allowed and "not mirror-symmetric about the x axis" in skewed.failed[0]


def test_a_triangular_cantilever_sags_a_third_of_the_rectangle():
    sags = {}
    for shape, outline in (("triangle", TRIANGLE), ("rectangle", RECTANGLE)):
        scene = _scene(SAGGING, shape=shape, outline=outline)
        result = solve(scene)
        assert result.completed, result.message
        area = scene.geometry.area()
        assert result.final["weight"] == pytest.approx(DENSITY * G * H * area, rel=1e-9)  # w(x) weights the mass
        sags[shape] = H / 2 - result.final["tip"][2]
    E = scene.material.E_parallel
    # EI(x) and the load both scale with w(x) = W (1 − x/L): κ(x) = 2 ρ g (L − x)² / (E h²), tip ρ g L⁴ / (2 E h²).
    assert sags["triangle"] == pytest.approx(DENSITY * G * L**4 / (2.0 * E * H**2), rel=0.02)
    assert sags["triangle"] / sags["rectangle"] == pytest.approx(1.0 / 3.0, rel=0.02)


def test_the_state_across_the_width_follows_searles_parameter():
    # The hot-plate triangle: 30 mm wide, curling to R of a few mm at h = 20 µm: far wider than √(R h).
    assert section_state(30.0, 0.3, 0.02)[0] == "plane strain"
    assert section_state(1.0, 0.1, 0.05)[0] == "plane stress"  # w² / (R h) = 2
    scene = _scene(SAGGING, shape="triangle", outline=TRIANGLE)
    assert fidelity.resolve(scene).section_state == "plane stress"  # no natural curvature: a narrow beam's state
    forced = _scene(SAGGING.replace('kind = "section"', 'kind = "section"\nacross = "plane-strain"'),
                    shape="triangle", outline=TRIANGLE)
    assert fidelity.resolve(forced).describe()["section_state"] == "plane strain"


def test_check_says_why_a_parallelogram_stays_3d(write_scene):
    parallelogram = SAGGING.format(shape="parallelogram", outline='shape = "polygon"\nvertices = '
                                   '[[0.0, -7.5], [30.0, -7.5], [40.0, 7.5], [10.0, 7.5]]')
    checked = run_cli("check", str(write_scene(parallelogram)))
    assert checked.returncode == 2
    assert "model.kind" in checked.stderr and "not mirror-symmetric about the x axis" in checked.stderr
    auto = run_cli("check", str(write_scene(parallelogram.replace('kind = "section"', 'kind = "auto"'))))
    assert auto.returncode == 0, auto.stderr
    assert "model: 3d" in auto.stdout and "section: not allowed: geometry.vertices are not mirror-symmetric" \
        in auto.stdout


def test_the_state_across_the_width_agrees_with_the_3d_film():
    """E∥/E⊥ = 100, ν = 0.3: a homeotropic/planar bilayer 20 × 5 mm, 40 µm, heated by 10 K curls to R ≈ 53 mm,
    where plane stress and plane strain part by 8 %. At w² / (R h) = 12 the 3D film is still in plane stress
    (its edge zones, ~√(R h) = 1.5 mm each, span the width); the section's auto state must say so. (Measured
    on the 3D film at fast: R 52.86 mm at w = 5 mm, 51.12 at 10 (w²/(R h) = 49: 42 % of the way to plane
    strain's 48.74), hence the switch at 50.)"""
    from dataclasses import replace

    from lcfilm.scene import Material, Thickness
    from lcfilm.validation import bilayer_case

    material = Material(E_parallel=1000.0, E_perpendicular=10.0, nu_parallel=0.3, nu_perpendicular=0.3)
    case = bilayer_case("anisotropic", 1.0, delta_T=10.0, thickness=Thickness(kind="uniform", value=0.04))
    base = replace(case.scene, material=material, layers=tuple(replace(p, material=None) for p in case.scene.layers))
    assert (base.geometry.length, base.geometry.width) == (20.0, 5.0)
    radius = {}
    for kind, across in (("3d", "auto"), ("section", "auto"), ("section", "plane-strain")):
        scene = replace(base, model=replace(base.model, kind=kind, across=across, fidelity="fast"))
        result = solve(scene)
        assert result.completed, result.message
        radius[kind, across] = 1.0 / result.final["mean_curvature"]
        if (kind, across) == ("section", "auto"):
            assert result.discretisation["section_state"] == "plane stress"
    assert radius["section", "auto"] == pytest.approx(radius["3d", "auto"], rel=0.005)
    assert radius["section", "plane-strain"] < 0.95 * radius["3d", "auto"]  # the wrong state is 8 % off


def test_the_weighted_section_gives_the_same_answer_on_two_ranks(write_scene, tmp_path):
    scene_file = write_scene(SAGGING.format(shape="triangle", outline=TRIANGLE))
    finals = []
    for ranks in (0, 2):
        out = tmp_path / f"ranks{ranks}"
        completed = run_cli("run", str(scene_file), "--out", str(out), mpi=ranks)
        assert completed.returncode == 0, completed.stderr[-2000:]
        finals.append(json.loads((out / "summary.json").read_text())["final"])
    serial, parallel = finals
    assert parallel["tip"] == pytest.approx(serial["tip"], rel=0, abs=1e-9)
    assert parallel["weight"] == pytest.approx(serial["weight"], rel=1e-12)
