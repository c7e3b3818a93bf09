"""Time integration of a film with inertia: generalized-α steps with step control and cut-back.

The integrator's algebra lives in ``physics.inertia`` (the forms are written on the mid-point
displacement, so the static terms and the mixed-integration-point Newton are used unchanged); this
module owns the state (u_n, v_n, a_n, t, Δt) and the loop. A step that converges in fewer Newton
iterations than the target grows the next one (up to ``dynamics.max_step``), one that fails is rolled
back and retried at half the size, and below ``dynamics.min_step`` the run stops with a message and
keeps everything up to the last converged step. Steps land exactly on ``end_time``.

Why not PETSc's TS ``alpha2``: the step's state, its roll-back, the restart checkpoint (u, v, a, t, Δt)
and the per-step refresh of temperatures and contact all sit in this loop, and the mixed Newton's base
state needs the step's start, which TS's I2Jacobian callback does not see; the algebra is the same
Chung–Hulbert method that ``alpha2`` implements.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

import dolfinx.fem
import dolfinx.fem.petsc
import numpy as np
from petsc4py import PETSc

from . import _compat
from .checkpoint import CheckpointError
from .continuation import CUT_BACK, ContinuationResult, StepOutcome, _finite, adapt
from .forms import FilmProblem
from .solver import NewtonSolver, direct_solver_package

logger = logging.getLogger(__name__)


class TimeStepper:
    """Integrate ``problem`` (which has an inertia term) from its current state to ``dynamics.end_time``."""

    def __init__(self, problem: FilmProblem, solver: NewtonSolver):
        if problem.inertia is None:
            raise ValueError("the scene has no [dynamics]: nothing to integrate in time")
        self.problem, self.solver = problem, solver
        self.inertia = problem.inertia
        self.settings = problem.scene.dynamics
        self.time = 0.0
        self.step = self.settings.time_step

    # ------------------------------------------------------------------ state
    def initial_acceleration(self) -> None:
        """a_0 from M a_0 = −R(u_0) (gravity, contact, elastic forces at the start; zero on the supports)."""
        problem = self.problem
        mass = dolfinx.fem.form(self.inertia.mass_form())
        rhs_form = dolfinx.fem.form(problem.static_residual_form)
        M = dolfinx.fem.petsc.assemble_matrix(mass, bcs=problem.bcs)
        M.assemble()
        b = dolfinx.fem.petsc.assemble_vector(rhs_form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        b.scale(-1.0)
        _compat.set_bc(b, problem.bcs, None, 0.0)
        ksp = PETSc.KSP().create(problem.comm)
        ksp.setOperators(M)
        ksp.setType("preonly")
        ksp.getPC().setType("lu")
        ksp.getPC().setFactorSolverType(direct_solver_package())
        x = b.duplicate()
        ksp.solve(b, x)
        x.copy(_compat.petsc_vec(self.inertia.a_n))
        self.inertia.a_n.x.scatter_forward()
        for obj in (ksp, M, b, x):
            obj.destroy()

    def state(self) -> dict[str, np.ndarray | float]:
        """What a restart needs (this rank's arrays)."""
        i = self.inertia
        state = {"u": self.problem.u.x.array.copy(), "v": i.v_n.x.array.copy(), "a": i.a_n.x.array.copy(),
                 "time": self.time, "step": self.step}
        if self.problem.heat is not None:
            state["heat"] = self.problem.heat.values.copy()
        if self.problem.contact_region is not None:
            state["contact_region"] = self.problem.contact_region.copy()
        return state

    def restore(self, state: dict) -> None:
        i = self.inertia
        for function, key in ((self.problem.u, "u"), (i.v_n, "v"), (i.a_n, "a")):
            if len(state[key]) != len(function.x.array):
                raise CheckpointError(f"the checkpoint's {key} has {len(state[key])} values on rank "
                                      f"{self.problem.comm.rank}, the model {len(function.x.array)}: another mesh "
                                      "or partition (fidelity, model or ranks changed)")
            function.x.array[:] = state[key]
            function.x.scatter_forward()
        i.u_n.x.array[:] = self.problem.u.x.array
        i.u_n.x.scatter_forward()
        self.time, self.step = float(state["time"]), float(state["step"])
        if self.problem.heat is not None:
            heat = state.get("heat")
            if heat is None or len(heat) != len(self.problem.heat.values):
                raise CheckpointError("the checkpoint holds no heat-exchange temperatures for this model's cells")
            self.problem.heat.values = np.asarray(heat, dtype=float).copy()
        if "contact_region" in state:
            self.problem.contact_region = np.asarray(state["contact_region"], dtype=float).copy()
        self._set_time(self.time)

    def _set_time(self, t: float) -> None:
        self.problem.time = t
        self.problem.set_temperature(self.problem.temperature_at(t))

    # ------------------------------------------------------------------ loop
    def run(self, on_step: Callable[[StepOutcome], None] | None = None) -> ContinuationResult:
        """Step to the end time."""
        problem, settings, inertia = self.problem, self.settings, self.inertia
        af = inertia.parameters["alpha_f"]
        beta, gamma = inertia.parameters["beta"], inertia.parameters["gamma"]
        end = settings.end_time
        u, u_n, v_n, a_n = problem.u, inertia.u_n, inertia.v_n, inertia.a_n
        target_iterations = problem.scene.solver.target_iterations
        result = ContinuationResult(completed=True, message="")
        while end - self.time > 1e-12 * end:
            remaining = end - self.time
            dt = remaining if remaining <= 1.05 * self.step else self.step
            u_n.x.array[:] = u.x.array
            inertia.dt.value = dt
            T_start = problem.temperature_state
            # The balance holds at t_{n+1−αf}; Newton starts from the constant-velocity prediction there.
            problem.set_temperature(problem.temperature_at(self.time + (1.0 - af) * dt))
            u.x.array[:] = u_n.x.array + (1.0 - af) * dt * v_n.x.array
            u.x.scatter_forward()
            tick = time.perf_counter()
            try:
                report = self.solver.solve(T_start, base=u_n)
            except BaseException:  # Ctrl-C inside Newton: leave the last converged state, not an iterate
                u.x.array[:] = u_n.x.array
                u.x.scatter_forward()
                problem.set_temperature(T_start)
                raise
            elapsed = time.perf_counter() - tick
            if report.converged and _finite(problem):
                w = u.x.array
                u_new = (w - af * u_n.x.array) / (1.0 - af)
                a_new = ((u_new - u_n.x.array - dt * v_n.x.array) / (beta * dt**2)
                         - (1.0 - 2.0 * beta) / (2.0 * beta) * a_n.x.array)
                v_n.x.array[:] = v_n.x.array + dt * ((1.0 - gamma) * a_n.x.array + gamma * a_new)
                a_n.x.array[:] = a_new
                u.x.array[:] = u_new
                u_n.x.array[:] = u_new  # the state is now u_{n+1}: forms written on u_{n+1} read it as u
                for function in (u, u_n, v_n, a_n):
                    function.x.scatter_forward()
                self.time += dt
                if problem.heat is not None:
                    problem.advance_heat(dt)
                self._set_time(self.time)
                outcome = StepOutcome(temperature=problem.temperature, newton_iterations=report.iterations,
                                      step=dt, wall_time_s=elapsed, time=self.time)
                result.steps.append(outcome)
                # Adapted before the step is reported: a checkpoint written there holds the next step size.
                self.step = adapt(dt if dt == self.step else self.step, report.iterations, target_iterations,
                                  settings.smallest_step, settings.largest_step)
                if on_step is not None:
                    on_step(outcome)
                continue
            u.x.array[:] = u_n.x.array
            u.x.scatter_forward()
            problem.set_temperature(T_start)
            self.step = dt * CUT_BACK
            logger.warning("time step to t = %.6g s failed (SNES reason %d after %d iterations); cutting back to "
                           "%.3g s", self.time + dt, report.reason, report.iterations, self.step)
            if self.step < settings.smallest_step:
                result.completed = False
                result.message = (f"Newton did not converge beyond t = {self.time:.6g} s: the time step fell below "
                                  f"{settings.smallest_step:g} s (SNES reason {report.reason})")
                return result
        result.message = f"reached t = {self.time:.6g} s in {len(result.steps)} time steps"
        return result
