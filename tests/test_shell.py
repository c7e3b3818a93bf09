"""The Kirchhoff–Love shell (``lcfilm.fem.shell``) against invariants, Timoshenko's bilayer and the splay's
laminate curvature, past the solid models' slenderness limit (L/h = 10⁴ and 10⁵). The shell is not yet a
scene's model (issue 28): the case (``lcfilm.validation.shell_strip``) drives its forms with a Newton loop
in temperature."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import dolfinx.fem
import dolfinx.mesh
import numpy as np
import pytest
from mpi4py import MPI

from lcfilm.fem.kinematics import rotation_matrix
from lcfilm.fem.shell import StackFields
from lcfilm.plan.laminate import stack_stiffness
from lcfilm.post.metrics import PointEvaluator
from lcfilm.validation.shell_strip import StripCase, StripShell, bilayer, roll, strip_mesh
from lcfilm.validation.suite import bilayer_scene

try:
    from conftest import script_on_ranks
except ImportError:  # run as a script under mpirun
    script_on_ranks = None


def test_the_shell_energy_is_that_of_the_laminate_and_blind_to_rigid_rotation():
    """A uniformly bent and stretched strip has the laminate's energy W(ε, b) times its area; the energy does
    not change when the whole deformed film is rotated (the strains are exact for any rotation)."""
    scene = bilayer(2e-3, 5.0)
    length, width = 20.0, 0.05
    # Unclamped: a clamp holds its edge's slope flat, which no rotation of the film keeps.
    shell = StripShell(scene, strip_mesh(length, width, 40), degree=3, clamp=False)
    shell.fields.set_temperature(scene.temperature.end)
    energy = dolfinx.fem.form(shell.forms.energy)

    def value() -> float:
        return shell.mesh.comm.allreduce(dolfinx.fem.assemble_scalar(energy), op=MPI.SUM)

    bend, stretch = 0.3, 1.001  # rad per mm (a third of a turn over the strip), and across it
    rotation = rotation_matrix([1.0, 2.0, 0.5], 1.1)

    def rolled(x, turn=None):  # the displacement of a rolled (and turned) strip
        position = np.vstack([np.sin(bend * x[0]) / bend, stretch * x[1], (1 - np.cos(bend * x[0])) / bend])
        return (np.eye(3) if turn is None else turn) @ position - np.vstack([x[0], x[1], np.zeros_like(x[0])])

    shell.u.interpolate(rolled)
    bent = value()
    A, B, D, N_star, M_star, W_star = (q[0] for q in stack_stiffness(scene, np.zeros((1, 2)), scene.temperature.end,
                                                                      with_energy=True))
    e, b = np.array([0.0, 0.5 * (stretch**2 - 1.0), 0.0]), np.array([bend, 0.0, 0.0])
    density = 0.5 * e @ A @ e - e @ B @ b + 0.5 * b @ D @ b - e @ N_star + b @ M_star + W_star
    assert bent == pytest.approx(density * length * width, rel=1e-3)
    shell.u.interpolate(lambda x: rolled(x, turn=rotation))
    assert value() == pytest.approx(bent, rel=1e-9)


def test_the_stack_fields_hold_each_cell_s_own_stack():
    """On a tapered strip every cell's stiffness and eigenstrain resultants, found by point evaluation at its
    midpoint, are laminate
    theory's at that midpoint, at one temperature and at one per cell (a temperature field): no cell gets
    another's (serial here, and on 2 ranks below)."""
    assert stack_fields_error() < 1e-12


def cell_temperature(points: np.ndarray) -> np.ndarray:
    """A temperature field along the strip, °C: 20 at x = 0 to 110 at its end."""
    return 20.0 + 4.5 * points[:, 0]


def stack_fields_error(comm=MPI.COMM_WORLD) -> float:
    """Largest relative difference between StackFields' A, B, D, N*, M* at every cell's midpoint and
    stack_stiffness there, on the validation suite's bilayer tapered 50 → 20 µm along 20 mm: at the scene's end
    temperature, and at each cell's own (``cell_temperature``)."""
    scene = bilayer_scene("tapered", modulus_ratio=2.0, delta_T=30.0)
    mesh = strip_mesh(20.0, 1.0, 20, comm)
    fields = StackFields(scene, mesh)
    tdim = mesh.topology.dim
    imap = mesh.topology.index_map(tdim)
    local = dolfinx.mesh.compute_midpoints(mesh, tdim, np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32))
    points = np.vstack(comm.allgather(local[: imap.size_local]))
    evaluate = PointEvaluator(mesh, points)
    error = 0.0
    for field, expected_at in ((scene.temperature.end, scene.temperature.end),
                               (cell_temperature(local), cell_temperature(points))):
        fields.set_temperature(field)
        expected = stack_stiffness(scene, points[:, :2], expected_at)
        error = max(error, *(float(np.abs(evaluate(fields.functions[name]).reshape(value.shape) - value).max()
                                   / np.abs(value).max())
                             for name, value in zip(("A", "B", "D", "N_star", "M_star"), expected)))
    return error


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
    """Within 2 % at L/h = 10⁵ (the issue's target) and 0.2 % of laminate theory; measured −0.02 %."""
    assert rolled_slender["slenderness"] == pytest.approx(1e5)
    assert "diverged_at_turns" not in rolled_slender, "Newton diverged"
    assert rolled_slender["turns"] == pytest.approx(0.8, rel=0.02)
    assert rolled_slender["curvature"] == pytest.approx(rolled_slender["laminate"], rel=2e-3)
    assert rolled_slender["curvature"] == pytest.approx(rolled_slender["analytical"], rel=2e-2)


def test_the_shell_rolls_a_splay_of_slenderness_1e4_to_laminate_theory():
    """A 90° → 0° splay (one continuous profile, integrated in 48 segments by plan.laminate) rolls to
    12 Δε / (π² h) within 1 % (the issue's target); measured in benchmarks/shell.py."""
    result = roll(StripCase(film="splay"))
    assert result["turns"] == pytest.approx(0.8, rel=0.02)
    assert result["curvature"] == pytest.approx(result["analytical"], rel=1e-2)
    assert result["curvature"] == pytest.approx(result["laminate"], rel=2e-3)


@pytest.mark.mpi
def test_the_shell_rolls_the_same_on_two_ranks(rolled_slender, tmp_path):
    parallel = script_on_ranks(__file__, tmp_path / "roll.json")
    assert parallel["stack_error"] < 1e-12  # each cell's own stack, ghosts included
    assert "diverged_at_turns" not in parallel, "Newton diverged on 2 ranks"
    # Round-off differs with the partition, and at this slenderness the tangent amplifies it (condition
    # ~1e14): measured 5e-7 apart on Debian 13, against a discretisation error of 2e-4.
    assert parallel["curvature"] == pytest.approx(rolled_slender["curvature"], rel=1e-5)
    assert parallel["turns"] == pytest.approx(rolled_slender["turns"], rel=1e-5)


if __name__ == "__main__":  # under mpirun: the slender roll, written by rank 0
    result = {**roll(SLENDER), "stack_error": stack_fields_error()}
    if MPI.COMM_WORLD.rank == 0:
        Path(sys.argv[1]).write_text(json.dumps(result))
