"""The Kirchhoff–Love shell (``lcfilm.fem.shell``) against invariants, Timoshenko's bilayer and the splay's
laminate curvature, past the solid models' slenderness limit (L/h = 10⁴ and 10⁵). The shell is not yet a
scene's model (issue 28): the case (``lcfilm.validation.shell_strip``) drives its forms with a Newton loop
in temperature."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import dolfinx.fem
import numpy as np
import pytest
from mpi4py import MPI

from lcfilm.fem.kinematics import rotation_matrix
from lcfilm.validation.shell_strip import StripCase, StripShell, bilayer, roll, strip_mesh

try:
    from conftest import mpirun
except ImportError:  # run as a script under mpirun
    mpirun = None


def test_the_shell_energy_is_that_of_the_laminate_and_blind_to_rigid_rotation():
    """The flat film has zero energy at any temperature (the constant ½∫ε*·Qε* is left out); a bent state's
    energy does not change when the whole deformed film is rotated (the strains are exact for any
    rotation), and does change when it is bent more."""
    scene = bilayer(2e-3, 5.0)
    # Unclamped: a clamp holds its edge's slope flat, which no rotation of the film keeps.
    shell = StripShell(scene, strip_mesh(20.0, 0.05, 8), degree=3, clamp=False)
    shell.fields.set_temperature(scene.temperature.end)
    energy = dolfinx.fem.form(shell.forms.energy)

    def value() -> float:
        return shell.mesh.comm.allreduce(dolfinx.fem.assemble_scalar(energy), op=MPI.SUM)

    assert value() == pytest.approx(0.0, abs=1e-30)
    bend = 0.3  # rad per mm: a third of a turn over the strip
    rotation = rotation_matrix([1.0, 2.0, 0.5], 1.1)

    def rolled(x, curvature=bend, turn=None):  # the displacement of a rolled (and turned) strip
        position = np.vstack([np.sin(curvature * x[0]) / curvature, 1.001 * x[1],
                              (1 - np.cos(curvature * x[0])) / curvature])
        return (np.eye(3) if turn is None else turn) @ position - np.vstack([x[0], x[1], np.zeros_like(x[0])])

    shell.u.interpolate(rolled)
    bent = value()
    shell.u.interpolate(lambda x: rolled(x, turn=rotation))
    rotated = value()
    shell.u.interpolate(lambda x: rolled(x, curvature=1.2 * bend))
    assert bent > 0
    assert rotated == pytest.approx(bent, rel=1e-9)
    assert abs(value() - bent) > 1e-3 * bent


# L/h = 10⁵, fifty times the solid models' limit, on 0.5 mm cells: the shell resolves a film while
# (L/h)(L/h_e) < 5e6 (measured: docs/notes/shell.md); here it is 4e6.
SLENDER = StripCase(thickness=2e-4, cells_along=40)


@pytest.fixture(scope="module")
def rolled() -> dict:
    return roll()  # 20 mm long, 2 µm thick (L/h = 10⁴), P3 on 100 cells, heated in 40 steps to 0.8 turns


@pytest.fixture(scope="module")
def rolled_slender() -> dict:
    return roll(SLENDER)


def test_the_shell_rolls_a_bilayer_of_slenderness_1e4_to_timoshenko(rolled):
    """The curvature is Timoshenko's within 1 % and laminate theory's (the free plate: here the same
    number) within 0.2 %; measured −0.03 % (benchmarks/shell.py)."""
    assert rolled["turns"] == pytest.approx(0.8, rel=0.02)
    assert rolled["curvature"] == pytest.approx(rolled["laminate"], rel=2e-3)
    assert rolled["curvature"] == pytest.approx(rolled["analytical"], rel=1e-2)


def test_the_shell_rolls_a_bilayer_of_slenderness_1e5_to_timoshenko(rolled_slender):
    """Within 2 % at L/h = 10⁵ (the issue's target); measured −0.02 %."""
    assert rolled_slender["slenderness"] == pytest.approx(1e5)
    assert rolled_slender["turns"] == pytest.approx(0.8, rel=0.02)
    assert rolled_slender["curvature"] == pytest.approx(rolled_slender["analytical"], rel=2e-2)


def test_the_shell_rolls_a_splay_of_slenderness_1e4_to_laminate_theory():
    """A 90° → 0° splay (one continuous profile, integrated in 48 segments by plan.laminate) rolls to
    12 Δε / (π² h) within 1 % (the issue's target); measured in benchmarks/shell.py."""
    result = roll(StripCase(film="splay"))
    assert result["turns"] == pytest.approx(0.8, rel=0.02)
    assert result["curvature"] == pytest.approx(result["analytical"], rel=1e-2)
    assert result["curvature"] == pytest.approx(result["laminate"], rel=2e-3)


def test_the_shell_rolls_the_same_on_two_ranks(rolled_slender, tmp_path):
    out = tmp_path / "roll.json"
    # Python's own copy of the environment: the one MPI's initialisation here has added to would make the
    # launcher fail.
    done = subprocess.run(mpirun(2) + [sys.executable, __file__, str(out)], capture_output=True, text=True,
                          timeout=900, env=dict(os.environ))
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    parallel = json.loads(out.read_text())
    # Round-off differs with the partition, and at this slenderness the tangent amplifies it (condition
    # ~1e14): measured 5e-7 apart on Debian 13, against a discretisation error of 2e-4.
    assert parallel["curvature"] == pytest.approx(rolled_slender["curvature"], rel=1e-5)
    assert parallel["turns"] == pytest.approx(rolled_slender["turns"], rel=1e-5)


if __name__ == "__main__":  # under mpirun: the slender roll, written by rank 0
    result = roll(SLENDER)
    if MPI.COMM_WORLD.rank == 0:
        Path(sys.argv[1]).write_text(json.dumps(result))
