"""The Kirchhoff–Love shell (``lcfilm.fem.shell``) against invariants and Timoshenko's bilayer, past the 3D
model's slenderness limit (L/h = 10⁴). The shell is not yet a scene's model (issue 28): these tests drive
its forms with a plain Newton loop in temperature."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import dolfinx.fem
import dolfinx.fem.petsc
import dolfinx.mesh
import numpy as np
import pytest
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from lcfilm import _compat
from lcfilm.fem.kinematics import rotation_matrix
from lcfilm.fem.shell import StackFields, shell_forms
from lcfilm.plan.laminate import stack_response
from lcfilm.post.metrics import PointEvaluator
from lcfilm.scene import Thickness
from lcfilm.validation.analytical import timoshenko_curvature
from lcfilm.validation.suite import bilayer_scene

try:
    from conftest import mpirun
except ImportError:  # run as a script under mpirun
    mpirun = None

LENGTH, THICKNESS = 20.0, 2e-3  # L/h = 10⁴: five times the solid models' limit
DEGREE = 3  # P2 needs cells below √(R h) ≈ 0.09 mm here, or its Newton stalls (docs/notes/shell.md)


def strip(width: float, cells_along: int, comm=MPI.COMM_WORLD):
    mesh = dolfinx.mesh.create_rectangle(comm, [np.array([0.0, -width / 2]), np.array([LENGTH, width / 2])],
                                         [cells_along, 1], dolfinx.mesh.CellType.triangle,
                                         diagonal=dolfinx.mesh.DiagonalType.crossed)
    return mesh


class StripShell:
    """A bilayer strip clamped at x = 0 as a shell, heated in steps by Newton with a secant predictor."""

    def __init__(self, scene, mesh, clamp: bool = True):
        self.mesh = mesh
        self.V = _compat.vector_space(mesh, "Lagrange", DEGREE, dim=3)
        self.u = dolfinx.fem.Function(self.V)
        self.u_base = dolfinx.fem.Function(self.V)
        self.fields = StackFields(scene, mesh)
        self.fields.set_temperature(scene.temperature.start)
        vectors = _compat.vector_space(mesh, "DG", 0, dim=3)
        fdim = mesh.topology.dim - 1
        facets = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda p: np.isclose(p[0], 0.0))
        tags = dolfinx.mesh.meshtags(mesh, fdim, facets, np.ones(len(facets), dtype=np.int32))
        clamped = ufl.Measure("ds", domain=mesh, subdomain_data=tags, metadata={"quadrature_degree": 2 * DEGREE})(1)
        self.forms = shell_forms(self.fields.stack, mesh, self.u, self.u_base, ufl.TestFunction(self.V),
                                 ufl.TrialFunction(self.V), 2 * DEGREE, clamped=clamped if clamp else None,
                                 placeholders=(dolfinx.fem.Function(vectors), dolfinx.fem.Function(vectors)))
        dofs = dolfinx.fem.locate_dofs_topological(self.V, fdim, facets)
        self.bcs = [dolfinx.fem.dirichletbc(np.zeros(3, dtype=PETSc.ScalarType), dofs, self.V)]
        self.residual = dolfinx.fem.form(self.forms.residual)
        self.jacobian = dolfinx.fem.form(self.forms.jacobian)
        self.b = dolfinx.fem.petsc.create_vector(self.residual)
        self.A = dolfinx.fem.petsc.create_matrix(self.jacobian)
        self.ksp = PETSc.KSP().create(mesh.comm)
        self.ksp.setOperators(self.A)
        self.ksp.setType("preonly")
        self.ksp.getPC().setType("lu")
        self.ksp.getPC().setFactorSolverType("mumps")
        self.newton_iterations = 0

    def _vec(self, f):
        return _compat.petsc_vec(f)

    def _residual_norm(self) -> float:
        with self.b.localForm() as local:
            local.set(0.0)
        dolfinx.fem.petsc.assemble_vector(self.b, self.residual)
        self.b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        _compat.set_bc(self.b, self.bcs, self._vec(self.u), -1.0)
        return self.b.norm()

    def heat(self, temperatures) -> None:
        u, base = self._vec(self.u), self._vec(self.u_base)
        previous = u.copy()
        correction = u.duplicate()
        for k, T in enumerate(temperatures):
            self.fields.set_temperature(T)
            if k > 0:  # secant predictor: a constant increment of curvature is nearly one of displacement
                current = u.copy()
                u.scale(2.0)
                u.axpy(-1.0, previous)
                previous = current
            self.u.x.scatter_forward()
            u.copy(base)
            self.u_base.x.scatter_forward()
            first = self._residual_norm()
            for _ in range(30):
                self.A.zeroEntries()
                dolfinx.fem.petsc.assemble_matrix(self.A, self.jacobian, bcs=self.bcs)
                self.A.assemble()
                u.copy(base)  # the next Jacobian's mixed stress: this iterate's linearised strains
                self.u_base.x.scatter_forward()
                self.ksp.solve(self.b, correction)
                u.axpy(-1.0, correction)
                self.u.x.scatter_forward()
                self.newton_iterations += 1
                if self._residual_norm() < 1e-6 * first:
                    break
            else:
                raise AssertionError(f"Newton did not converge at T = {T}")


def centreline_curvature(shell: StripShell) -> tuple[float, float]:
    """Curvature per reference length over 30–80 % of the strip (the fitted slope of the tangent angle), and
    the turns of the whole strip."""
    x = np.linspace(0.0, LENGTH, 401)
    points = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    position = points + PointEvaluator(shell.mesh, points)(shell.u)
    angle = np.unwrap(np.arctan2(np.diff(position[:, 2]), np.diff(position[:, 0])))
    s = 0.5 * (x[1:] + x[:-1])
    window = (s > 0.3 * LENGTH) & (s < 0.8 * LENGTH)
    return float(np.polyfit(s[window], angle[window], 1)[0]), float(angle[-1] / (2 * math.pi))


def bilayer(delta_T: float):
    return bilayer_scene("shell bilayer", modulus_ratio=2.0, delta_T=delta_T,
                         thickness=Thickness(kind="uniform", value=THICKNESS))


def test_the_shell_energy_is_that_of_the_laminate_and_blind_to_rigid_rotation():
    """The flat film has zero energy at any temperature (the constant ½∫ε*·Qε* is left out); a bent state's
    energy does not change when the whole deformed film is rotated (the strains are exact for any
    rotation), and does change when it is bent more."""
    scene = bilayer(5.0)
    shell = StripShell(scene, strip(0.05, 8), clamp=False)  # a clamp holds its edge's slope: not invariant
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


def roll() -> dict:
    """A strip 20 mm long and 2 µm thick (L/h = 10⁴), modulus ratio 2, heated in 40 steps until it rolls 0.8
    turns; narrow (w² / (R h) = 0.1), so that Timoshenko's beam is the reference."""
    probe = bilayer(1.0)
    natural = stack_response(probe, np.zeros((1, 2)), probe.temperature.end).curvature[0, 0, 0]
    delta_T = 0.8 * 2 * math.pi / LENGTH / natural
    scene = bilayer(delta_T)
    expected = stack_response(scene, np.zeros((1, 2)), scene.temperature.end).curvature[0, 0, 0]
    width = math.sqrt(0.1 * THICKNESS / expected)
    shell = StripShell(scene, strip(width, 100))
    shell.heat(np.linspace(scene.temperature.start, scene.temperature.end, 41)[1:])
    curvature, turns = centreline_curvature(shell)
    mismatch = 3.6e-4 * delta_T  # homeotropic ε⊥ − planar ε∥ along the strip
    return {"curvature": curvature, "turns": turns, "laminate": float(expected),
            "timoshenko": float(timoshenko_curvature(THICKNESS, mismatch, 1.0, 2.0)),
            "newton_iterations": shell.newton_iterations}


@pytest.fixture(scope="module")
def rolled() -> dict:
    return roll()


def test_the_shell_rolls_a_bilayer_of_slenderness_1e4_to_timoshenko(rolled):
    """The curvature is Timoshenko's within 1 % and laminate theory's (the free plate: here the same
    number) within 0.2 %; measured −0.03 % with P3 on 100 cells."""
    assert rolled["turns"] == pytest.approx(0.8, rel=0.02)
    assert rolled["curvature"] == pytest.approx(rolled["laminate"], rel=2e-3)
    assert rolled["curvature"] == pytest.approx(rolled["timoshenko"], rel=1e-2)


def test_the_shell_rolls_the_same_on_two_ranks(rolled, tmp_path):
    out = tmp_path / "roll.json"
    # Python's own copy of the environment: the one MPI's initialisation here has added to would make the
    # launcher fail.
    done = subprocess.run(mpirun(2) + [sys.executable, __file__, str(out)], capture_output=True, text=True,
                          timeout=900, env=dict(os.environ))
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    parallel = json.loads(out.read_text())
    assert parallel["curvature"] == pytest.approx(rolled["curvature"], rel=1e-7)
    assert parallel["turns"] == pytest.approx(rolled["turns"], rel=1e-7)


if __name__ == "__main__":  # under mpirun: the roll, written by rank 0
    result = roll()
    if MPI.COMM_WORLD.rank == 0:
        Path(sys.argv[1]).write_text(json.dumps(result))
