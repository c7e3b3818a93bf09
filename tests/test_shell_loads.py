"""The shell under its weight, on the plate and moving (issue 28): gravity, contact and inertia are the solid
models' terms written on the shell's bottom face with its mass per area. Known answers: a triangular and a
rectangular cantilever sagging under their own weight (the beam's tip deflections), and a film dropped onto
the plate (its fall, its landing flat, and its rest on its weight)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import tomllib
from mpi4py import MPI
from test_dynamics import DROPPED, PERIOD, VIBRATING, _upward_crossings
from test_section_outlines import DENSITY, RECTANGLE, SAGGING, TRIANGLE, G, H, L

from lcfilm.run.solve import solve
from lcfilm.scene import scene_from_dict

try:
    from conftest import script_on_ranks
except ImportError:  # run as a script under mpirun
    script_on_ranks = None


def test_a_shell_cantilever_sags_as_the_beam_under_its_weight():
    """ν = 0 and ρ g L³/(E h²) ≪ 1 (test_section_outlines): the tip of the triangle (clamped at its base) sags by
    ρ g L⁴/(2 E h²), the rectangle's by 3 ρ g L⁴/(2 E h²). Measured at balanced: +0.003 % and +0.005 %; held to
    1 %. The weight is the film's mass per area, ∫ ρ dz, over its outline."""
    sags = {}
    for shape, outline in (("triangle", TRIANGLE), ("rectangle", RECTANGLE)):
        text = SAGGING.format(shape=shape, outline=outline).replace('kind = "section"', 'kind = "shell"')
        scene = scene_from_dict(tomllib.loads(text))
        result = solve(scene)
        assert result.completed, result.message
        assert result.discretisation["kind"] == "shell"
        assert result.final["weight"] == pytest.approx(DENSITY * G * H * scene.geometry.area(), rel=1e-9)
        sags[shape] = H / 2 - result.final["tip"][2]  # the tip's mid-thickness, which starts at h/2
    beam = DENSITY * G * L**4 / (scene.material.E_parallel * H**2)
    assert sags["triangle"] == pytest.approx(beam / 2.0, rel=0.01)
    assert sags["rectangle"] == pytest.approx(3.0 * beam / 2.0, rel=0.01)


# test_dynamics' strip 0.5 mm above the plate, as a shell, in air drag c = 100 /s.
DRAG = 100.0
DROPPED_SHELL = (DROPPED.format(end_time=0.05)
                 .replace("max_step = 4e-4", f"max_step = 2e-3\nrho_infinity = 0.5\ndamping = {{ mass = {DRAG} }}")
                 .replace('fidelity = "fast"', 'kind = "shell"\nfidelity = "fast"')
                 .replace("markers = [[5.0, 0.0]]", "markers = [[5.0, 0.0], [0.0, 0.5]]"))


@pytest.fixture(scope="module")
def dropped():
    scene = scene_from_dict(tomllib.loads(DROPPED_SHELL))
    return scene, solve(scene)


def test_a_shell_film_dropped_on_the_plate_falls_lands_flat_and_rests_on_its_weight(dropped):
    """A flat strip 0.5 mm above the plate, in air drag c: it falls as z₀ − (g/c)(t − (1 − e^{−ct})/c)
    until it lands (about 11 ms), lands flat, and comes to rest on the plate, its mid-thickness h/2 above it
    within the contact's at-rest bound (1 % of h). Measured: the fall within 0.9 % of its depth at 4 and 6 ms
    (steps of up to 2 ms; held to 2 %), at rest 0.04–0.1 % of h down, the markers level (held to 1e-4 h). The plate's
    push at a step's end is not asserted: at rest it alternates from step to step about the weight (2.2 and
    8.3 µN about 5.9 here at ρ∞ = 0.5, 1.4 and 2.4 about 1.9 for a 4 mm film at ρ∞ = 1), in the section too;
    the contact law is taken at the step's end and the balance at its mid-point, and that two-step mode is not
    damped (docs/notes/shell.md)."""
    scene, result = dropped
    assert result.completed, result.message
    steps = result.steps
    h, plane = scene.geometry.thickness.minimum(), scene.contact.plane
    weight = scene.material.density * G * h * scene.geometry.area()
    assert result.final["weight"] == pytest.approx(weight, rel=1e-9)
    for step in steps:
        t = step["time"]
        if 0.004 <= t <= 0.008:  # falling, well before the landing
            fall = (G / DRAG) * (t - (1.0 - np.exp(-DRAG * t)) / DRAG)
            assert step["markers"][0][2] == pytest.approx(h / 2 - fall, abs=0.02 * fall)
    last, before = steps[-2], steps[-3]  # the last whole steps (the final one is cut to land on end_time)
    for step in (last, before):
        centre, corner = step["markers"]
        assert centre[2] == pytest.approx(plane + h / 2, abs=0.01 * h)  # on the plate (its at-rest bound)
        assert corner[2] == pytest.approx(centre[2], abs=1e-4 * h)  # flat
    # At rest: its kinetic energy a ten-thousandth of the fall's m g Δz (measured 7e-6).
    assert result.final["kinetic_energy"] < 1e-4 * weight * abs(plane)


def test_a_shell_cantilever_swings_at_its_euler_bernoulli_period_and_keeps_its_energy():
    """test_dynamics' bilayer cantilever, heated 0.1 K in 0.1 ms, swinging at ρ∞ = 1 for 3.25 periods, as a
    shell at fast: its period is Euler–Bernoulli's (measured +0.07 %; held to 1 %, the 3D model's bound) and
    its energy, once the temperature holds, grows by 0.44 % of the largest (held to 1 %): with the membrane's
    energy-momentum stress left out it grew by 25 %. The balance of thermal work against the change of
    mechanical energy closes to 4e-4 (held to 1e-2)."""
    text = (VIBRATING.replace('fidelity = "balanced"', 'fidelity = "fast"\nkind = "shell"')
            .replace(f"end_time = {10.25 * PERIOD}", f"end_time = {3.25 * PERIOD}"))
    result = solve(scene_from_dict(tomllib.loads(text)))
    assert result.completed, result.message
    t = np.array([s["time"] for s in result.steps])
    z = np.array([s["tip"][2] for s in result.steps])
    swinging = t > 0.5 * PERIOD
    crossings = _upward_crossings(t[swinging], z[swinging] - 0.5 * (z[swinging].max() + z[swinging].min()))
    assert len(crossings) >= 3
    assert np.diff(crossings).mean() == pytest.approx(PERIOD, rel=0.01)
    assert result.dynamics["energy_growth"] < 0.01
    assert abs(result.dynamics["energy_balance"]["numerical_dissipation_share"]) < 0.01


def final_state(result) -> dict:
    return {"completed": result.completed, "steps": len(result.steps), "markers": result.final["markers"],
            "kinetic_energy": result.final["kinetic_energy"]}


@pytest.mark.mpi
def test_the_dropped_shell_lands_the_same_on_two_ranks(dropped, tmp_path):
    """Measured: the same number of steps, whose sizes the partition's round-off moves by 1e-5 of a step (the
    error control feeds on it), and the markers within 7e-9 mm (held to 1e-6 mm, 2e-5 h); the hot-plate
    triangle's shell over 5 ms agreed to 1e-12 mm."""
    parallel, serial = script_on_ranks(__file__, tmp_path / "dropped.json"), final_state(dropped[1])
    assert parallel["completed"] and parallel["steps"] == serial["steps"]
    assert np.array(parallel["markers"]) == pytest.approx(np.array(serial["markers"]), abs=1e-6)


if __name__ == "__main__":  # under mpirun: the dropped strip, written by rank 0
    state = final_state(solve(scene_from_dict(tomllib.loads(DROPPED_SHELL))))
    if MPI.COMM_WORLD.rank == 0:
        Path(sys.argv[1]).write_text(json.dumps(state))
