"""Time integration of a film with inertia: generalized-α steps with step control and cut-back.

The integrator's algebra lives in ``physics.inertia`` (the forms are written on the mid-point
displacement, so the static terms and the mixed-integration-point Newton are used unchanged); this
module owns the state (u_n, v_n, a_n, t, Δt) and the loop. A step that converges in fewer Newton
iterations than the target grows the next one (up to ``dynamics.max_step``), one that fails is rolled
back and retried at half the size (with the error control below, a step shrinks for its Newton count only
beyond ``NEWTON_TARGET_FACTOR`` × the target), and below ``dynamics.min_step`` the run stops with a message and
keeps everything up to the last converged step. Steps land exactly on ``end_time``.

Adaptive steps are also held to an accuracy: each step's local error is estimated as
e = |β − 1/6| Δt² max|a_{n+1} − a_n| (Zienkiewicz & Xie 1991: the leading term of the Newmark family's
truncation error, taken as it is for generalized-α, where it is an approximation; in mm, the largest
component), and the next step is shortened to aim at e = 0.9³ ``dynamics.step_error`` × √area, with
Δt ∝ e^{1/3}. The Newton-count controller alone let the triangle on the plate take 2 ms steps through its
fast flip (estimates 0.2–0.6 mm a step), and its tips then ran up to 0.9 mm from a run at 0.25 ms within
40 ms. A step is not rejected for its estimate (its Newton solve is spent): the next one is shortened, so
the largest estimate can exceed the tolerance (2–3× on the triangle). Fixed steps (``max_step =
time_step``) are the user's choice: the largest estimate is reported, and a run whose steps exceed the
tolerance says so. The estimate needs ρ∞ < 1: without numerical
dissipation the modes no step resolves (membrane and through-thickness vibrations, which a sudden
eigenstrain or an impact excites) never die out and their accelerations dominate it (measured: a
cantilever's steps collapsed by orders of magnitude under a 0.1 K step), so with ρ∞ = 1 it is only
reported.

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
from mpi4py import MPI
from petsc4py import PETSc

from .. import _compat
from ..fem.problem import FilmProblem
from .energy import EnergyLedger
from .newton import NewtonSolver, direct_solver_package
from .step_control import GROWTH, ContinuationResult, StepOutcome, StepSize, finite

logger = logging.getLogger(__name__)


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be resumed here (missing, other ranks, another scene, another mesh)."""

# Error-controlled steps: Newton stops once an iteration moves u_{n+1} by less than this fraction of the step's
# error tolerance (NewtonSolver.hold_updates_to), instead of going on to a residual 1e-8 of its first. Measured
# on the triangle on the plate, first 40 ms, 1 rank, against a run at steps of 0.25 ms:
# see benchmarks/results/dynamics.md.
NEWTON_UPDATE = 1e-3
# Error-controlled steps: the Newton-count controller shrinks a step only beyond this multiple of
# solver.target_iterations. The error estimate sets the step; a step's Newton count hardly falls with its size
# on a plate (the contact's stall), so shrinking for it bought only more steps. Measured on the triangle on the
# plate, first 40 ms, 1 rank: 81 steps, 620 Newton and 10407 GMRES iterations at 1×; 66, 538 and 9095 at 2×
# (and the same at 3×); the tips 0.24 mm from a run at 0.25 ms steps at 40 ms, against 0.33
# (benchmarks/results/dynamics.md).
NEWTON_TARGET_FACTOR = 2


class TimeStepper:
    """Integrate ``problem`` (which has an inertia term) from its current state to ``dynamics.end_time``."""

    def __init__(self, problem: FilmProblem, solver: NewtonSolver):
        if problem.inertia is None:
            raise ValueError("the scene has no [dynamics]: nothing to integrate in time")
        self.problem, self.solver = problem, solver
        self.inertia = problem.inertia
        self.settings = problem.scene.dynamics
        self.time = 0.0
        self.step_size = StepSize(self.settings.time_step, self.settings.smallest_step, self.settings.largest_step,
                                  problem.scene.solver.target_iterations, name="time step", unit=" s")
        # The local error a step may leave (mm), and the largest estimate so far; the estimate counts where the
        # unresolved modes are damped (ρ∞ < 1).
        self.error_tolerance = self.settings.step_error * problem.scene.geometry.area() ** 0.5
        self.largest_error = 0.0
        self.error_counts = self.settings.rho_infinity < 1.0
        self.adaptive = self.settings.largest_step > self.settings.time_step
        self.error_controlled = self.adaptive and self.error_counts
        self.ledger = EnergyLedger(problem)  # the mechanical energy balance (solvers.energy)
        if self.error_controlled:  # Newton solves for the mid-point w, whose update is (1 − αf) that of u_{n+1}
            solver.hold_updates_to(NEWTON_UPDATE * self.error_tolerance * (1.0 - self.inertia.parameters["alpha_f"]))

    @property
    def step(self) -> float:
        """The next time step (s)."""
        return self.step_size.size

    @step.setter
    def step(self, size: float) -> None:
        self.step_size.size = size

    # ------------------------------------------------------------------ state
    def initial_acceleration(self) -> None:
        """a_0 from M a_0 = −R(u_0) (gravity, contact, elastic forces at the start; zero on the supports). u_n is
        u_0 there: the terms that act on the step's end (contact) read u_{n+1} from u and u_n, and a model whose
        start is not the mesh (a ring's) has u_0 ≠ 0."""
        problem = self.problem
        self.inertia.u_n.x.array[:] = problem.u.x.array
        self.inertia.u_n.x.scatter_forward()
        mass = dolfinx.fem.form(self.inertia.mass_form())
        rhs_form = dolfinx.fem.form(problem.forms.static_residual)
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
                 "time": self.time, "step": self.step, "largest_step_error": self.largest_error}
        if self.problem.thermal.heat is not None:
            state["heat"] = self.problem.thermal.heat.values.copy()
        if self.problem.thermal.contact_region is not None:
            state["contact_region"] = self.problem.thermal.contact_region.copy()
        return state

    def restore(self, state: dict) -> None:
        i = self.inertia
        pairs = ((self.problem.u, "u"), (i.v_n, "v"), (i.a_n, "a"))
        local = [key for function, key in pairs if len(state[key]) != len(function.x.array)]
        mismatched = [key for keys in self.problem.comm.allgather(local) for key in keys]  # every rank raises
        if mismatched:
            raise CheckpointError(f"the checkpoint's {mismatched[0]} does not fit this model on every rank: another "
                                  "mesh or partition (fidelity, model or ranks changed)")
        for function, key in pairs:
            function.x.array[:] = state[key]
            function.x.scatter_forward()
        i.u_n.x.array[:] = self.problem.u.x.array
        i.u_n.x.scatter_forward()
        self.time, self.step = float(state["time"]), float(state["step"])
        self.largest_error = float(state["largest_step_error"])
        if self.problem.thermal.heat is not None:
            heat = state.get("heat")
            unfit = heat is None or len(heat) != len(self.problem.thermal.heat.values)
            if any(self.problem.comm.allgather(unfit)):  # every rank raises
                raise CheckpointError("the checkpoint holds no lagging temperatures (heat exchange, hot-plate "
                                      "lag) for this model's cells")
            self.problem.thermal.heat.values = np.asarray(heat, dtype=float).copy()
        if "contact_region" in state:
            self.problem.thermal.contact_region = np.asarray(state["contact_region"], dtype=float).copy()
        self._set_time(self.time)

    def _set_time(self, t: float) -> None:
        self.problem.time = t
        self.problem.set_temperature(self.problem.thermal.at(t))

    # ------------------------------------------------------------------ step control
    def _local_error(self, a_new: np.ndarray, a_old: np.ndarray, dt: float, beta: float) -> float:
        """|β − 1/6| Δt² max|a_{n+1} − a_n| (mm), all ranks; recorded as the largest so far."""
        local = float(np.abs(a_new - a_old).max()) if len(a_new) else 0.0
        error = abs(beta - 1.0 / 6.0) * dt**2 * self.problem.comm.allreduce(local, op=MPI.MAX)
        self.largest_error = max(self.largest_error, error)
        return error

    def _next_step(self, dt: float, iterations: int, target: int, error: float) -> float:
        """The Newton-count controller's step, shortened where the last step's error estimate asks for it
        (adaptive steps, ρ∞ < 1): Δt (tolerance / e)^{1/3} × 0.9, by a factor of at most 4 a step. There the
        Newton count shrinks a step only beyond ``NEWTON_TARGET_FACTOR`` × ``target``."""
        planned = dt if dt == self.step else self.step  # a step cut short to land on end_time does not count
        if self.error_controlled:
            target *= NEWTON_TARGET_FACTOR
        step = self.step_size.next_size(iterations, size=planned, target=target)
        if self.error_controlled and error > 0.0:
            factor = min(GROWTH, max(0.25, 0.9 * (self.error_tolerance / error) ** (1.0 / 3.0)))
            step = min(step, max(self.step_size.smallest, dt * factor))
        return step

    def error_record(self) -> dict:
        """The summary's account of the time steps' accuracy."""
        return {"step_error_tolerance_mm": self.error_tolerance, "largest_step_error_mm": self.largest_error,
                "adaptive_steps": self.adaptive, "step_error_controlled": self.error_controlled}

    def _predict(self, u, extrapolated, choose: bool, base) -> None:
        """Start Newton from the extrapolated state, or (``choose``) from whichever of it and the last converged
        state has the smaller residual."""
        if choose:
            at_base = self.solver.residual_norm(base)
        u.x.array[:] = extrapolated
        u.x.scatter_forward()
        if choose and self.solver.residual_norm(u) > at_base:
            u.x.array[:] = base.x.array
            u.x.scatter_forward()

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
            T_start = problem.thermal.state
            # The balance holds at t_{n+1−αf}. Newton starts there from the last converged state, or from its
            # constant-velocity extrapolation, or the better of the two (dynamics.predictor; its measurements are in
            # scene.loads.Dynamics).
            problem.set_temperature(problem.thermal.at(self.time + (1.0 - af) * dt))
            if settings.predictor != "previous":
                self._predict(u, u_n.x.array + (1.0 - af) * dt * v_n.x.array, settings.predictor == "auto", u_n)
            T_step = problem.thermal.state
            tick = time.perf_counter()
            try:
                report = self.solver.solve(T_start, base=u_n)
            except BaseException:  # Ctrl-C inside Newton: leave the last converged state, not an iterate
                u.x.array[:] = u_n.x.array
                u.x.scatter_forward()
                problem.set_temperature(T_start)
                raise
            elapsed = time.perf_counter() - tick
            if report.converged and finite(problem.u, problem.comm):
                self.ledger.losses(dt)  # at the balance point, before the state moves on
                u_start = u_n.x.array.copy()
                w = u.x.array
                u_new = (w - af * u_n.x.array) / (1.0 - af)
                a_new = ((u_new - u_n.x.array - dt * v_n.x.array) / (beta * dt**2)
                         - (1.0 - 2.0 * beta) / (2.0 * beta) * a_n.x.array)
                error = self._local_error(a_new, a_n.x.array, dt, beta)
                v_n.x.array[:] = v_n.x.array + dt * ((1.0 - gamma) * a_n.x.array + gamma * a_new)
                a_n.x.array[:] = a_new
                u.x.array[:] = u_new
                u_n.x.array[:] = u_new  # the state is now u_{n+1}: forms written on u_{n+1} read it as u
                for function in (u, u_n, v_n, a_n):
                    function.x.scatter_forward()
                self.time += dt
                if problem.thermal.heat is not None:
                    problem.thermal.advance_heat(dt, self.time)
                self._set_time(self.time)
                self.ledger.thermal_work(u_start, T_start, T_step, problem.thermal.state)
                outcome = StepOutcome(temperature=problem.temperature, newton_iterations=report.iterations,
                                      step=dt, wall_time_s=elapsed, time=self.time, energy=self.ledger.record())
                result.steps.append(outcome)
                # Adapted before the step is reported: a checkpoint written there holds the next step size.
                self.step = self._next_step(dt, report.iterations, target_iterations, error)
                if on_step is not None:
                    on_step(outcome)
                continue
            u.x.array[:] = u_n.x.array
            u.x.scatter_forward()
            problem.set_temperature(T_start)
            self.step_size.cut_back(dt)
            logger.warning("time step to t = %.6g s failed (SNES reason %d after %d iterations); cutting back to "
                           "%.3g s", self.time + dt, report.reason, report.iterations, self.step)
            if self.step_size.exhausted:
                result.completed = False
                result.message = self.step_size.message(f"Newton did not converge beyond t = {self.time:.6g} s",
                                                        f" (SNES reason {report.reason})")
                return result
        result.message = f"reached t = {self.time:.6g} s in {len(result.steps)} time steps"
        return result
