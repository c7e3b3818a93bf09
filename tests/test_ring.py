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
from lcfilm.scene import Geometry, Scene, SceneError, Supports, Thickness
from lcfilm.validation.ring_cases import HORIZONTAL, VERTICAL, elastic_ring

try:
    from conftest import script_on_ranks
except ImportError:  # run as a script under mpirun
    script_on_ranks = None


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
# film at its default cells (24 round it, 6 048 DOFs).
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
    horizontal grows by 0.4292 q R⁴ / B, within the issue's 3 % (measured: section +1.1 % and −0.7 %, 3D −0.4 %
    and −1.1 % at its 24 cells, +1.0 % and −0.7 % at 40; the plate's contact patch is not Roark's point). The
    plate carries the weight."""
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
