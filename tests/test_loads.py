"""Gravity and contact with a plate, against known answers (issue 9): a cantilever's sag, a film
lying on the plate, and the heavy elastica (a curled strip lifting its ends off the plate)."""

from __future__ import annotations

import csv
import json

import dolfinx.fem
import numpy as np
import pytest
import tomllib
from conftest import run_cli
from mpi4py import MPI

from lcfilm.plan.laminate import stack_response
from lcfilm.post.metrics import point_angles
from lcfilm.run.solve import solve
from lcfilm.scene import Scene, SceneError, Supports, scene_from_dict
from lcfilm.scene.loads import Contact, Gravity

G = 9810.0  # mm/s²
DENSITY = 1.2e-9  # tonne/mm³

CANTILEVER = """
name = "sagging cantilever"
[geometry]
length = 10.0
width = 1.0
thickness = 0.05
[material]
alpha_parallel = 0.0
alpha_perpendicular = 0.0
[temperature]
start = 20.0
end = 20.0
[gravity]
g = [0.0, 0.0, -9810.0]
[model]
fidelity = "balanced"
"""

# A free disk lying on the plate under its weight; nothing heats it.
LYING_DISK = """
name = "lying disk"
[geometry]
shape = "disk"
radius = 3.0
thickness = 0.02
[material]
alpha_parallel = 0.0
alpha_perpendicular = 0.0
[temperature]
start = 20.0
end = 20.0
[supports]
clamp = "none"
[gravity]
[contact]
plane = 0.0
[model]
fidelity = "fast"
[output]
markers = [[0.0, 0.0], [2.5, 0.0]]
"""

# A 30 mm bilayer strip (homeotropic below, planar above, equal moduli: B = E h³/12) heated by 0.37 K
# curls gently (κ0 ≈ 0.01 /mm) towards +z: it lies on the plate in the middle and lifts both ends.
ELASTICA = """
name = "heavy elastica"
[geometry]
length = 30.0
width = 1.0
thickness = 0.02
[[layers]]
fraction = 0.5
tilt = 90.0
[[layers]]
fraction = 0.5
tilt = 0.0
[temperature]
start = 20.0
end = 20.37
[supports]
clamp = "none"
[gravity]
[contact]
[model]
fidelity = "fast"
"""


def _scene(text: str) -> Scene:
    return scene_from_dict(tomllib.loads(text))


@pytest.fixture(scope="module")
def elastica():
    scene = _scene(ELASTICA)
    return scene, solve(scene)


def test_cantilever_sags_by_q_l4_over_8_ei():
    scene = _scene(CANTILEVER)
    result = solve(scene)
    assert result.completed, result.message
    h, length, E = 0.05, 10.0, scene.material.E_parallel
    q = DENSITY * G * h  # weight per unit area, N/mm²
    expected = q * length**4 / (8.0 * E * h**3 / 12.0)  # small deflection: w/L = 0.7 %
    sag = result.final["tip"][2] - h / 2  # the tip's mid-thickness point started at z = h/2
    assert sag == pytest.approx(-expected, rel=0.01)
    # The static solve is a minimum: elastic energy = −½ × the weight's potential (linear response).
    assert result.final["energy"] == pytest.approx(-0.5 * result.final["gravity_energy"], rel=0.01)


@pytest.mark.parametrize("points", ["gauss", "lobatto"])
def test_film_lying_on_the_plate_carries_its_weight(points, tmp_path):
    scene = _scene(LYING_DISK.replace("plane = 0.0", f'plane = 0.0\npoints = "{points}"'))
    assert scene.contact.points == points
    result = solve(scene, out=tmp_path / "out")
    assert result.completed, result.message
    final = result.final
    problem = result.problem  # the half model: the weight is of the whole (meshed, polygonal) disk
    volume = problem.energy_factor * problem.comm.allreduce(
        dolfinx.fem.assemble_scalar(dolfinx.fem.form(1.0 * problem.dx)), op=MPI.SUM)
    assert final["weight"] == pytest.approx(DENSITY * G * volume, rel=1e-9)
    assert final["contact_force"] == pytest.approx(final["weight"], rel=1e-6)
    assert final["penetration_ratio"] <= 0.01  # it rests inside the contact law's smoothing layer, 1e-3 h
    assert final["contact_area"] == pytest.approx(volume / 0.02, rel=1e-3)
    # history.csv: one row per step, the markers' columns, the contact force of the last step.
    with open(tmp_path / "out" / "history.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(result.steps)
    assert {"m1_x", "m1_z", "contact_force", "gravity_energy", "kinetic_energy"} <= set(rows[0])
    assert float(rows[-1]["contact_force"]) == pytest.approx(final["contact_force"], rel=1e-8)
    assert float(rows[-1]["m1_x"]) == pytest.approx(2.5, abs=1e-6)
    assert float(rows[0]["contact_force"]) == 0.0  # step 0: the unloaded reference


@pytest.mark.parametrize("kind", ["half", "section"])
def test_the_plate_pushes_a_lying_triangle_through_its_centre_of_mass(kind):
    # An equilateral triangle (apex at +x), as its half or as its section weighted by its width: at rest, the
    # plate's push balances the weight's moment, so the centre of pressure lies under the centroid, a third of
    # the way from the base to the apex.
    apex = 15.0 * 3.0**0.5
    scene = _scene(LYING_DISK.replace('shape = "disk"\nradius = 3.0', f'shape = "polygon"\nvertices = '
                                      f'[[0.0, -15.0], [{apex}, 0.0], [0.0, 15.0]]').replace(
        "markers = [[0.0, 0.0], [2.5, 0.0]]", "markers = [[0.0, 15.0]]").replace(
        'fidelity = "fast"', f'fidelity = "fast"\nkind = "{kind}"'))
    assert scene.geometry.shape == "polygon"
    result = solve(scene)
    assert result.completed, result.message
    assert result.problem.disc.model == kind
    assert result.final["markers"][0][1] == pytest.approx(15.0)  # a corner stays where it is across the width
    assert result.final["contact_force"] == pytest.approx(result.final["weight"], rel=1e-6)
    assert result.final["contact_center"] == pytest.approx([apex / 3.0, 0.0], abs=1e-6 * apex)
    assert result.steps[0]["contact_center"] is None  # the unloaded reference touches nowhere


def test_heavy_elastica_lifts_its_ends(elastica):
    scene, result = elastica
    assert result.completed, result.message
    h = 0.02
    # Natural curvature of the stack (laminate theory, at ΔT = 0.37 K: linear), bending stiffness of a
    # narrow strip and its weight per unit area.
    kappa0 = stack_response(scene, np.array([[15.0, 0.0]]), scene.temperature.end).curvature[0, 0, 0]
    B, q = scene.material.E_parallel * h**3 / 12.0, DENSITY * G * h
    lift, length = B * kappa0**2 / (2.0 * q), np.sqrt(2.0 * B * kappa0 / q)
    assert kappa0 * length < 0.1  # small slopes, where the formulas hold
    shape = result.shape
    z = shape.position[:, 2] - h / 2
    assert z[-1] == pytest.approx(lift, rel=0.01)
    assert z[0] == pytest.approx(lift, rel=0.01)
    assert abs(z[len(z) // 2]) < 1e-3 * lift  # the middle lies on the plate
    # The lifted end's curvature runs from 0 at lift-off to κ0 at the tip: it turns by 2κ0ℓ/3.
    angles = point_angles(shape.tangent_angle)
    lifted = 1.5 * (angles[-1] - angles[len(angles) // 2]) / kappa0
    assert lifted == pytest.approx(length, rel=0.02)
    assert result.final["contact_force"] == pytest.approx(result.final["weight"], rel=1e-6)
    assert result.final["penetration_ratio"] <= 0.01


def test_loads_on_two_ranks(elastica, write_scene, tmp_path):
    _, serial = elastica
    for name, text, reference in (("elastica", ELASTICA, serial), ("disk", LYING_DISK, None)):
        out = tmp_path / name
        completed = run_cli("run", str(write_scene(text, f"{name}.toml")), "--out", str(out), mpi=2)
        assert completed.returncode == 0, completed.stderr[-2000:]
        final = json.loads((out / "summary.json").read_text())["final"]
        if reference is None:
            reference = solve(_scene(text)).final
        else:
            reference = reference.final
        for key in ("contact_force", "weight", "gravity_energy", "energy", "contact_center"):
            assert final[key] == pytest.approx(reference[key], rel=1e-6), key
        assert np.allclose(final["tip"], reference["tip"], rtol=0, atol=1e-7)  # Newton tolerance


def test_load_sections_are_checked():
    with pytest.raises(SceneError, match="gravity: a free film"):
        Scene(supports=Supports(clamp="none"), gravity=Gravity())
    with pytest.raises(SceneError, match="contact: a free film on a plate needs"):
        Scene(supports=Supports(clamp="none"), contact=Contact())
    with pytest.raises(SceneError, match="contact.plane"):
        Scene(supports=Supports(clamp="none"), gravity=Gravity(), contact=Contact(plane=-0.1))
    with pytest.raises(SceneError, match="contact.friction"):
        Contact(friction=-0.3)
    with pytest.raises(SceneError, match="contact.friction: friction needs"):
        Scene(supports=Supports(clamp="none"), gravity=Gravity(), contact=Contact(friction=0.3))
    with pytest.raises(SceneError, match="contact.slip_speed"):
        Contact(friction=0.3, slip_speed=0.0)
    with pytest.raises(SceneError, match="contact.penalty"):
        Contact(penalty="stiff")
    with pytest.raises(SceneError, match="contact.points"):
        Contact(points="vertex")
    with pytest.raises(SceneError, match=r"gravity.g\[2\]"):
        Gravity(g=(0.0, 0.0, float("nan")))
    with pytest.raises(SceneError, match="gravity.g"):
        _scene(CANTILEVER.replace("g = [0.0, 0.0, -9810.0]", "g = -9810.0"))
    with pytest.raises(SceneError, match="contact.plate"):
        _scene(LYING_DISK.replace("plane = 0.0", "plate = 0.0"))
    with pytest.raises(SceneError, match=r"output.markers\[0\]"):
        _scene(LYING_DISK.replace("[[0.0, 0.0], [2.5, 0.0]]", "[[0.0]]"))
