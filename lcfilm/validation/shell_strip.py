"""The shell's validation case: a bilayer or splay strip, clamped at x = 0, heated until it rolls, against
Timoshenko's curvature or the splay's 12 Δε / (π² h) (``fem.shell``; not yet a scene's model, so the case
drives the forms itself).

Both films are isotropic in stiffness, with one Poisson ratio and the same eigenstrain across the strip at
every height, so their natural curvature across the strip is zero and the beam formulas are exact for a strip
of any width: the shell's answer must not depend on it. The strip is by default one square cell wide, as
docs/notes/shell.md measured it.

A Newton loop in temperature steps with the mixed-Newton Jacobian of ``fem.shell`` and a choice of predictor:
the previous state, or the secant 2 u_k − u_{k−1} (a constant increment of curvature is nearly one of
displacement, which leaves Newton little to correct; docs/notes/shell.md measures why that matters).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import dolfinx.fem
import dolfinx.fem.petsc
import dolfinx.mesh
import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from .. import _compat
from ..fem.shell import StackFields, shell_forms
from ..plan.laminate import stack_response
from ..post.metrics import PointEvaluator
from ..scene import Thickness
from .analytical import splay_curvature, timoshenko_curvature
from .suite import bilayer_scene, splay_scene

MODULUS_RATIO = 2.0
MISMATCH_PER_KELVIN = 3.6e-4  # the seed bilayer's homeotropic ε⊥ − planar ε∥ along the strip, per K


class ShellDiverged(RuntimeError):
    """Newton did not converge at a step (the last converged state is kept in ``u``)."""


@dataclass(frozen=True)
class StripCase:
    film: str = "bilayer"  # the seed's homeotropic/planar bilayer (modulus ratio 2), or "splay" (90° → 0°)
    length: float = 20.0  # mm
    thickness: float = 2e-3  # mm: L/h = 10⁴
    turns: float = 0.8  # how far it is heated to roll
    degree: int = 3
    cells_along: int = 100
    steps: int = 40
    predictor: str = "secant"  # or "previous"
    width: float | None = None  # mm; by default one cell's length, so that the cells are not stretched

    def __post_init__(self):
        if self.film not in ("bilayer", "splay"):
            raise ValueError(f"film: expected 'bilayer' or 'splay', got {self.film!r}")
        if self.predictor not in ("secant", "previous"):
            raise ValueError(f"predictor: expected 'secant' or 'previous', got {self.predictor!r}")


class StripShell:
    """The strip's shell: forms, clamp, and the Newton loop in temperature."""

    def __init__(self, scene, mesh, degree: int, clamp: bool = True):
        self.mesh = mesh
        self.V = _compat.vector_space(mesh, "Lagrange", degree, dim=3)
        self.u = dolfinx.fem.Function(self.V, name="displacement")
        self.u_base = dolfinx.fem.Function(self.V, name="mixed_newton_base")
        self.fields = StackFields(scene, mesh)
        self.fields.set_temperature(scene.temperature.start)
        vectors = _compat.vector_space(mesh, "DG", 0, dim=3)
        fdim = mesh.topology.dim - 1
        facets = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda p: np.isclose(p[0], 0.0))
        tags = dolfinx.mesh.meshtags(mesh, fdim, facets, np.ones(len(facets), dtype=np.int32))
        quadrature = 2 * degree
        clamped = ufl.Measure("ds", domain=mesh, subdomain_data=tags, metadata={"quadrature_degree": quadrature})
        tick = time.perf_counter()
        self.forms = shell_forms(self.fields.stack, mesh, self.u, self.u_base, ufl.TestFunction(self.V),
                                 ufl.TrialFunction(self.V), quadrature, clamped=clamped(1) if clamp else None,
                                 placeholders=(dolfinx.fem.Function(vectors), dolfinx.fem.Function(vectors)))
        self.residual = dolfinx.fem.form(self.forms.residual)
        self.jacobian = dolfinx.fem.form(self.forms.jacobian)
        self.compile_s = time.perf_counter() - tick
        dofs = dolfinx.fem.locate_dofs_topological(self.V, fdim, facets)
        self.bcs = [dolfinx.fem.dirichletbc(np.zeros(3, dtype=PETSc.ScalarType), dofs, self.V)] if clamp else []
        self.b = dolfinx.fem.petsc.create_vector(self.residual)
        self.A = dolfinx.fem.petsc.create_matrix(self.jacobian)
        self.ksp = PETSc.KSP().create(mesh.comm)
        self.ksp.setOperators(self.A)
        self.ksp.setType("preonly")
        self.ksp.getPC().setType("lu")
        self.ksp.getPC().setFactorSolverType("mumps")
        self.newton_iterations = 0

    def num_dofs(self) -> int:
        return self.V.dofmap.index_map.size_global * self.V.dofmap.index_map_bs

    def _residual_norm(self) -> float:
        with self.b.localForm() as local:
            local.set(0.0)
        dolfinx.fem.petsc.assemble_vector(self.b, self.residual)
        self.b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        _compat.set_bc(self.b, self.bcs, _compat.petsc_vec(self.u), -1.0)
        return self.b.norm()

    def _newton(self, first: float, correction: PETSc.Vec, max_iterations: int) -> bool:
        """Newton from the current state; whether the residual fell to 1e-6 of ``first``."""
        u, base = _compat.petsc_vec(self.u), _compat.petsc_vec(self.u_base)
        for _ in range(max_iterations):
            self.A.zeroEntries()
            dolfinx.fem.petsc.assemble_matrix(self.A, self.jacobian, bcs=self.bcs)
            self.A.assemble()
            u.copy(base)  # the next Jacobian's mixed stress: this iterate's linearised strains
            self.u_base.x.scatter_forward()
            self.ksp.solve(self.b, correction)
            u.axpy(-1.0, correction)
            self.u.x.scatter_forward()
            self.newton_iterations += 1
            # The residual alone decides: a test on the updates' size also passed wrong shapes past the
            # shell's window, where even the residual's can (docs/notes/shell.md): that window is the guard.
            if self._residual_norm() < 1e-6 * first:
                return True
        return False

    def heat(self, temperatures, predictor: str = "secant", on_step=None, max_iterations: int = 30) -> None:
        """Newton at each temperature in turn; ``on_step()`` after each."""
        u, base = _compat.petsc_vec(self.u), _compat.petsc_vec(self.u_base)
        previous = u.copy()
        correction = u.duplicate()
        for k, T in enumerate(temperatures):
            self.fields.set_temperature(T)
            converged = u.copy()
            if k > 0 and predictor == "secant":
                u.scale(2.0)
                u.axpy(-1.0, previous)
            previous = converged
            self.u.x.scatter_forward()
            u.copy(base)
            self.u_base.x.scatter_forward()
            first = self._residual_norm()
            if first > 0 and not self._newton(first, correction, max_iterations):
                converged.copy(u)
                self.u.x.scatter_forward()
                raise ShellDiverged(f"Newton did not converge at T = {T:.6g} (step {k + 1})")
            if on_step is not None:
                on_step()


def strip_mesh(length: float, width: float, cells_along: int, comm=MPI.COMM_WORLD):
    """One row of crossed triangles (four per cell) along the strip."""
    return dolfinx.mesh.create_rectangle(comm, [np.array([0.0, -width / 2]), np.array([length, width / 2])],
                                         [cells_along, 1], dolfinx.mesh.CellType.triangle,
                                         diagonal=dolfinx.mesh.DiagonalType.crossed)


class StripCentreline:
    """The strip's centreline y = 0 at 401 points (their cells found once): curvature per reference length
    over 30–80 % of the strip (the fitted slope of the tangent angle), and the turns of the whole strip."""

    def __init__(self, mesh, length: float):
        self.x = np.linspace(0.0, length, 401)
        self.points = np.column_stack([self.x, np.zeros_like(self.x), np.zeros_like(self.x)])
        self.evaluate = PointEvaluator(mesh, self.points)
        s = 0.5 * (self.x[1:] + self.x[:-1])
        self.s, self.window = s, (s > 0.3 * length) & (s < 0.8 * length)

    def __call__(self, u) -> tuple[float, float]:
        position = self.points + self.evaluate(u)
        angle = np.unwrap(np.arctan2(np.diff(position[:, 2]), np.diff(position[:, 0])))
        curvature = np.polyfit(self.s[self.window], angle[self.window], 1)[0]
        return float(curvature), float(angle[-1] / (2 * math.pi))


def bilayer(thickness: float, delta_T: float):
    return bilayer_scene("shell bilayer", modulus_ratio=MODULUS_RATIO, delta_T=delta_T,
                         thickness=Thickness(kind="uniform", value=thickness))


def film_scene(case: StripCase, delta_T: float):
    if case.film == "splay":
        scene = splay_scene("shell splay", case.thickness, delta_T)
        return replace(scene, geometry=replace(scene.geometry, length=case.length))
    return bilayer(case.thickness, delta_T)


def analytical_curvature(case: StripCase, scene) -> float:
    """Timoshenko's (equal plies, modulus ratio 2) or the splay's, at the scene's end temperature."""
    if case.film == "splay":
        eps_parallel, eps_perpendicular = scene.material.strains(scene.temperature.end)
        return float(splay_curvature(eps_parallel - eps_perpendicular, case.thickness))
    delta_T = scene.temperature.end - scene.temperature.start
    return float(timoshenko_curvature(case.thickness, MISMATCH_PER_KELVIN * delta_T, 1.0, MODULUS_RATIO))


def roll(case: StripCase | None = None, comm=MPI.COMM_WORLD) -> dict:
    """The case's roll: its curvature and turns against laminate theory and the analytical formula, and its
    cost. A step that does not converge ends the roll with ``diverged_at_turns``."""
    case = case or StripCase()
    probe = film_scene(case, 1.0)
    per_kelvin = stack_response(probe, np.zeros((1, 2)), probe.temperature.end).curvature[0, 0, 0]
    delta_T = case.turns * 2 * math.pi / case.length / per_kelvin
    scene = film_scene(case, delta_T)
    expected = float(stack_response(scene, np.zeros((1, 2)), scene.temperature.end).curvature[0, 0, 0])
    width = case.width or case.length / case.cells_along
    shell = StripShell(scene, strip_mesh(case.length, width, case.cells_along, comm), case.degree)
    row = {"film": case.film, "slenderness": case.length / case.thickness, "degree": case.degree,
           "cells": case.cells_along, "width": width, "predictor": case.predictor, "steps": case.steps,
           "dofs": shell.num_dofs(), "compile_s": shell.compile_s, "laminate": expected,
           "analytical": analytical_curvature(case, scene)}
    centreline = StripCentreline(shell.mesh, case.length)
    reached = [0.0]

    def record():
        reached.append(centreline(shell.u)[1])

    tick = time.perf_counter()
    try:
        shell.heat(np.linspace(scene.temperature.start, scene.temperature.end, case.steps + 1)[1:],
                   predictor=case.predictor, on_step=record)
        row["curvature"], row["turns"] = centreline(shell.u)
    except ShellDiverged:
        row["diverged_at_turns"] = reached[-1]
    row["solve_s"] = time.perf_counter() - tick
    row["newton_iterations"] = shell.newton_iterations
    return row
