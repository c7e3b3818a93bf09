"""A ring (``geometry.shape = "ring"``): a strip closed on itself, its section meshed round the ring with the flat
strip as its stress-free state (``fem.ring``). Known answers: the bending energy of closing, and Roark's ring
resting on its base under its own weight; the scene's refusals; the same answer on two ranks."""

from __future__ import annotations

import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from lcfilm import solve
from lcfilm.plan.ring import RingMap
from lcfilm.post.motion import MotionCriteria, classify_ring
from lcfilm.scene import Dynamics, Geometry, Scene, SceneError, Supports, Thickness
from lcfilm.validation.ring_cases import HORIZONTAL, VERTICAL, elastic_ring

WHEEL = Path(__file__).resolve().parents[1] / "demos" / "wheel" / "wheel.toml"

try:
    from conftest import run_cli, script_on_ranks
except ImportError:  # run as a script under mpirun
    run_cli = script_on_ranks = None


def diameters(markers) -> tuple[float, float]:
    """(vertical, horizontal) diameters between the bottom/top and left/right markers."""
    m = np.asarray(markers)
    return float(m[1, 2] - m[0, 2]), float(m[3, 0] - m[2, 0])


def sag(result) -> dict:
    (v0, h0), (v1, h1) = diameters(result.steps[0]["markers"]), diameters(result.steps[-1]["markers"])
    last = result.steps[-1]
    return {"vertical": v1 - v0, "horizontal": h1 - h0, "weight": last["weight"],
            "contact_force": last["contact_force"], "completed": result.completed, "dofs": result.dofs}


# The section at 0.5 mm cells (63 round the ring, measured converged: 0.25 mm gives the same to 1e-4), the 3D
# film at its default cells (36 round it at balanced, 9 072 DOFs).
MODELS = {"section": {"size": 0.5}, "3d": {"kind": "3d"}}


@pytest.fixture(scope="module", params=sorted(MODELS))
def resting(request):
    case = elastic_ring(**MODELS[request.param])
    return case, solve(case.scene), request.param


def test_the_ring_map_and_its_inverse_agree():
    """Flat points (s, z) to the ring's polygon and back, across the joint; the lowest corner on z = 0."""
    ring = RingMap(length=30.0, mean_thickness=0.02, bottom=7.0, cells=40, before=10)
    s = np.array([0.0, 0.3, 7.0, 14.99, 29.9])
    z = np.array([0.0, 0.01, 0.02, 0.005, 0.015])
    back = ring.to_strip(*ring.to_ring(s, z).T)
    assert np.allclose(back, np.column_stack([s, z]), atol=1e-12)
    corners = ring.to_ring(ring.corners, np.zeros(40))
    assert corners[:, 1].min() == pytest.approx(0.0, abs=1e-12)
    assert corners[10] == pytest.approx([7.0, 0.0], abs=1e-12)  # the point on the plate is a corner
    # The joint's two sides are one point; a cell's own side of it is kept with near_s.
    assert np.allclose(ring.to_ring(np.array([0.0]), np.array([0.01])), ring.to_ring(np.array([30.0]),
                                                                                     np.array([0.01])))
    assert ring.to_strip(*ring.to_ring(np.array([0.0]), np.array([0.01])).T, near_s=29.5)[0, 0] == \
        pytest.approx(30.0)


def test_a_ring_reads_its_state_off_its_whole_mid_line(tmp_path):
    """With an output centerline over part of the strip, each record still has the ring's state (its centre at
    the circle's, its lowest point at geometry.bottom), and history.csv its columns in every row. A scene
    without a ring's keys keeps the fingerprint its checkpoints hold (the ring's fields are left out of it)."""
    from lcfilm.run.checkpoint import _describe

    case = elastic_ring(resting=False)
    scene = replace(case.scene, output=replace(case.scene.output, centerline=((2.0, 0.0), (20.0, 0.0))))
    result = solve(scene, out=tmp_path / "ring")
    ring = result.steps[-1]["ring"]
    assert ring["centre"][0] == pytest.approx(scene.geometry.bottom, abs=1e-6)
    assert ring["centre"][2] == pytest.approx(case.radius + 0.025, abs=1e-3)
    assert ring["contact_s"] == pytest.approx(scene.geometry.bottom, abs=0.2)
    rows = (tmp_path / "ring" / "history.csv").read_text().splitlines()
    assert len({len(row.split(",")) for row in rows}) == 1 and "ring_centre_x" in rows[0]
    assert " bottom=" not in _describe(Scene()) and " joint=" not in _describe(Scene())
    assert " bottom=" in _describe(scene)


@pytest.mark.parametrize("kind", ["section", "3d"])
def test_closing_a_strip_stores_its_bending_energy(kind):
    """A free uniform ring, unloaded: after the settling solve its energy is that of bending the straight strip to
    the radius L/2π, 2π² B / L (ν = 0; measured −1e-5 (section) and −2e-5 (3D) from it: St Venant–Kirchhoff's
    membrane correction is O((h/R)²) = 1e-4). Its centerline is closed (one turn) and is not taken for
    self-contact."""
    case = elastic_ring(resting=False, kind=kind)
    result = solve(case.scene)
    assert result.completed, result.message
    assert result.steps[-1]["energy"] == pytest.approx(case.closing_energy, rel=1e-3)
    assert result.final["turns"] == pytest.approx(1.0, abs=1e-3)
    assert result.self_intersection is None


def test_a_ring_resting_on_the_plate_sags_as_roark_says(resting):
    """q R³ / B = 0.007 (R = 5 mm, h = 50 µm): the vertical diameter shortens by (π²/4 − 2) q R⁴ / B and the
    horizontal grows by 0.4292 q R⁴ / B, within the issue's 3 % (measured: section +1.1 % and −0.7 %, 3D +0.8 %
    and −0.7 % at its 36 cells; the plate's contact patch is not Roark's point). The plate carries the
    weight."""
    case, result, _ = resting
    assert result.completed, result.message
    assert case.load_ratio < 0.01
    record = sag(result)
    assert record["vertical"] == pytest.approx(-VERTICAL * case.sag_scale, rel=0.03)
    assert record["horizontal"] == pytest.approx(HORIZONTAL * case.sag_scale, rel=0.03)
    assert record["contact_force"] == pytest.approx(record["weight"], rel=1e-6)
    ring = 2.0 * math.pi * case.radius * case.scene.geometry.width * 0.05 * 1.2e-9 * 9810.0
    assert record["weight"] == pytest.approx(ring, rel=1e-9)  # the flat strip's weight, not the polygon's


def test_a_ring_scene_reads_and_refuses_what_a_ring_cannot_be(tmp_path):
    ring = Geometry(shape="ring", length=30.0, width=3.0, thickness=Thickness(value=0.02))
    assert ring.bottom == 15.0
    assert Scene(geometry=ring).supports.clamp == "none"  # a strip scene becomes a ring by its shape alone
    assert Scene().supports.clamp == "x-min"
    with pytest.raises(SceneError, match="supports.clamp"):
        Scene(geometry=ring, supports=Supports(clamp="x-min"))
    with pytest.raises(SceneError, match="geometry.bottom"):
        replace(ring, bottom=30.0)
    with pytest.raises(SceneError, match="geometry.bottom"):
        Geometry(shape="rectangle", bottom=1.0)
    with pytest.raises(SceneError, match="geometry.length"):  # π h / L = 3.1 %: beyond small strain
        replace(ring, length=2.0, bottom=1.0)
    with pytest.raises(SceneError, match="geometry.joint"):
        replace(ring, joint="glued")
    with pytest.raises(SceneError, match="geometry.thickness.kind"):
        replace(ring, thickness=Thickness(kind="radial", inner=0.02, outer=0.01, radius=5.0))
    with pytest.raises(SceneError, match="model.kind"):
        from lcfilm.plan.fidelity import resolve

        resolve(replace(Scene(geometry=ring), model=replace(Scene().model, kind="half")))
    # TOML: a linear taper's from and to default to the strip's ends.
    path = tmp_path / "ring.toml"
    path.write_text('[geometry]\nshape = "ring"\nlength = 30.0\nwidth = 3.0\n'
                    'thickness = { kind = "linear", start = 0.03, end = 0.015 }\n')
    scene = Scene.from_toml(path)
    assert scene.geometry.thickness.end_point == (30.0, 0.0) and scene.supports.clamp == "none"
    # On the command line: exit 2, naming the key.
    path.write_text(path.read_text() + '[supports]\nclamp = "x-min"\n')
    done = run_cli("check", str(path))
    assert done.returncode == 2 and "supports.clamp" in done.stderr, done.stderr


def centre_drift(result) -> float:
    """The largest distance (mm) of the ring's centre along x from where it started."""
    x = np.array([step["ring"]["centre"][0] for step in result.steps])
    return float(np.abs(x - x[0]).max())


def test_a_uniform_ring_at_its_flat_temperature_stays_at_rest_on_the_plate():
    """Settled on the plate (run.settle), then 1 s of time steps with friction 0.3 at its flat temperature: its
    centre moves by less than 1 µm (measured: 3e-10 mm). The plate's Gauss points hold it between two of them;
    on Lobatto's it rests on one, a faceted wheel on its vertex, and rolled off it by 0.1 of a cell (measured)."""
    case = elastic_ring()
    scene = replace(case.scene, dynamics=Dynamics(end_time=1.0, time_step=1e-3, max_step=0.02, rho_infinity=0.5),
                    contact=replace(case.scene.contact, friction=0.3))
    assert scene.contact.points == "gauss"  # a ring's default
    result = solve(scene)
    assert result.completed, result.message
    assert result.settled["contact_force"] == pytest.approx(result.settled["weight"], rel=1e-6)
    assert centre_drift(result) < 1e-3
    assert result.motion["classification"] == "never lifted" and result.motion["reversals"] == 0
    assert result.steps[-1]["kinetic_energy"] < 1e-12 * result.steps[-1]["energy"]


def test_a_uniform_ring_on_the_heated_plate_picks_no_direction_unless_its_director_does():
    """The wheel's film untapered, standing on the plate as the rule heats where it touches, for 0.1 s. With its
    middle ply homeotropic, the film is mirror-symmetric about the contact and its centre drifts by round-off and
    the solver's tolerances (measured 2e-5 mm; bound 1 µm). The wheel's own middle ply, tilted 45° in the x–z
    plane, is not: heated, it shears the strip one way, and the ring moves ~100× more (measured 1.9 µm)."""
    scene = Scene.from_toml(WHEEL, {"geometry.thickness": 0.0225, "geometry.bottom": 15.0,
                                    "dynamics.end_time": 0.1})
    plies = list(scene.layers)
    assert plies[1].tilt == 45.0
    plies[1] = replace(plies[1], tilt=90.0)
    symmetric = solve(replace(scene, layers=tuple(plies)))
    assert symmetric.completed, symmetric.message
    assert symmetric.steps[-1]["temperature_max"] > 70.0  # the plate has heated the contact
    assert centre_drift(symmetric) < 1e-3
    tilted = solve(scene)
    assert tilted.completed, tilted.message
    assert centre_drift(tilted) > 10.0 * centre_drift(symmetric)


def test_the_rolling_classification_reads_the_centre():
    """A centre going 10 mm forward in 0.5 s, back 6 mm in 0.3 s and on 2 mm in 0.2 s: rolling, two reversals,
    the forward and backward mean speeds, the net travel, and the turn from the joint's unwrapped angle."""
    t = np.linspace(0.0, 1.0, 1001)
    x = np.interp(t, [0.0, 0.5, 0.8, 1.0], [0.0, 10.0, 4.0, 6.0])
    angle = np.degrees(x / 5.0 + np.pi) % 360.0 - 180.0  # a radius-5 ring, wrapped to (−180, 180]
    centres = np.column_stack([x, np.zeros_like(x), np.full_like(x, 5.0)])
    motion = classify_ring(t, centres, angle, np.zeros_like(t), MotionCriteria(swing=0.2, flat=1.0))
    assert motion["classification"] == "rolling"
    assert motion["reversals"] == 2 and motion["reversal_times_s"] == pytest.approx([0.5, 0.8], abs=2e-3)
    assert motion["travel_mm"] == pytest.approx(10.0) and motion["net_travel_mm"] == pytest.approx(6.0)
    assert motion["roll_forward_speed_mm_s"] == pytest.approx(15.0, rel=1e-3)  # (20 + 10) / 2 over the two
    assert motion["roll_backward_speed_mm_s"] == pytest.approx(20.0, rel=1e-3)
    assert motion["rotation_deg"] == pytest.approx(np.degrees(6.0 / 5.0), rel=1e-9)
    still = classify_ring(t, np.zeros((len(t), 3)), np.zeros_like(t), np.zeros_like(t),
                          MotionCriteria(swing=0.2, flat=1.0))
    assert still["classification"] == "never lifted" and still["travel_mm"] == 0.0


@pytest.mark.mpi
def test_a_resting_ring_sags_the_same_on_two_ranks(resting, tmp_path):
    case, result, kind = resting
    parallel = script_on_ranks(__file__, tmp_path / "resting.json", args=[kind])
    serial = sag(result)
    assert parallel["completed"] and parallel["dofs"] == serial["dofs"]
    for key in ("vertical", "horizontal", "contact_force"):
        assert parallel[key] == pytest.approx(serial[key], rel=1e-6)


if __name__ == "__main__":  # under mpirun: the resting ring of a model, written by rank 0
    record = sag(solve(elastic_ring(**MODELS[sys.argv[2]]).scene))
    if MPI.COMM_WORLD.rank == 0:
        Path(sys.argv[1]).write_text(json.dumps(record))
