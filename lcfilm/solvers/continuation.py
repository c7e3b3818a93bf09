"""Temperature continuation: adaptive steps, roll-back and cut-back on failure.

Step control follows the usual target-iteration rule (as FESTIM does): a
step that converged in fewer Newton iterations than the target grows the
next one, one that needed more shrinks it, and a failed step is rolled back
to the last converged state and retried at half the size until it falls
below the minimum, which ends the run with a clear message. The last step
lands exactly on the end temperature.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import dolfinx.fem
import dolfinx.fem.petsc
import numpy as np
from mpi4py import MPI

from .. import _compat
from ..fem.problem import FilmProblem
from ..scene import Solver as SolverSettings
from .newton import NewtonSolver, assemble_temperature_derivative

logger = logging.getLogger(__name__)

GROWTH = 1.5
MAX_STRETCH = 1.5  # arc-length steps: converged length / requested length above which a step is refused
SHRINK = 0.7
CUT_BACK = 0.5


@dataclass
class StepOutcome:
    temperature: float
    newton_iterations: int
    step: float
    wall_time_s: float
    arc_length: float = 0.0  # along the path, in K-equivalent units (arc-length continuation)
    load_factor: float = 1.0  # the share of the static loads (gravity) applied
    time: float = 0.0  # physical time of a dynamic run (s)


@dataclass
class ContinuationResult:
    completed: bool
    message: str
    steps: list[StepOutcome] = field(default_factory=list)
    # The last converged step as (Δu array, ΔT): where a stalled stepping run hands over to arc-length.
    secant: tuple[np.ndarray, float] | None = None


def adapt(size: float, iterations: int, target: int, smallest: float, largest: float) -> float:
    """Next step size: grow after an easy step, shrink after a hard one (target Newton iterations)."""
    if iterations < target:
        return min(largest, size * GROWTH)
    if iterations > target:
        return max(smallest, size * SHRINK)
    return size


def _finite(problem: FilmProblem) -> bool:
    """True on every rank when no rank holds a NaN or Inf displacement."""
    bad = 0 if np.all(np.isfinite(problem.u.x.array)) else 1
    return problem.comm.allreduce(bad, op=MPI.SUM) == 0


class TemperatureStepper:
    """Drive ``problem`` from its current temperature to ``end`` in adaptive steps."""

    def __init__(self, problem: FilmProblem, solver: NewtonSolver, settings: SolverSettings,
                 min_step: float | None = None, stability=None):
        self.problem = problem
        self.solver = solver
        self.settings = settings
        self.min_step = settings.min_step if min_step is None else min_step
        self.stability = stability  # a stability.StabilityMonitor, or None

    def run(self, end: float, on_step: Callable[[StepOutcome], None] | None = None) -> ContinuationResult:
        problem, settings = self.problem, self.settings
        min_step = self.min_step
        start = problem.temperature
        direction = 1.0 if end >= start else -1.0
        step = settings.initial_step
        converged_T = start
        converged_u = problem.u.x.array.copy()
        result = ContinuationResult(completed=True, message="")
        if math.isclose(start, end, rel_tol=0.0, abs_tol=1e-12):
            result.message = "start and end temperatures coincide"
            return result
        while True:
            remaining = abs(end - converged_T)
            if remaining <= 1e-12 * max(1.0, abs(end)):
                break
            # Land exactly on the end; avoid a sliver of a last step.
            this_step = remaining if remaining <= 1.05 * step else step
            target = end if this_step == remaining else converged_T + direction * this_step
            problem.set_temperature(target)
            tick = time.perf_counter()
            report = self.solver.solve(converged_T)
            elapsed = time.perf_counter() - tick
            ok = report.converged and _finite(problem)
            switched = None
            if ok and self.stability is not None:
                # May move the state onto a buckled branch, at a temperature inside this step.
                planned = this_step  # the step size that worked: the next one grows from it, not from the bracket
                moved = self.stability.after_step(converged_T, converged_u, target)
                if moved is not None:
                    this_step, target, switched = abs(moved - converged_T), moved, moved
            if ok:
                # After a switch the secant is the jump onto the new branch, no tangent to follow.
                result.secant = None if switched is not None else (problem.u.x.array - converged_u,
                                                                   target - converged_T)
                converged_T = target
                converged_u[:] = problem.u.x.array
                outcome = StepOutcome(temperature=target, newton_iterations=report.iterations, step=this_step,
                                      wall_time_s=elapsed)
                result.steps.append(outcome)
                logger.debug("T = %.4g °C  step %.3g K  %d Newton iterations  %.1f s", target, this_step,
                            report.iterations, elapsed)
                if on_step is not None:
                    on_step(outcome)
                step = adapt(planned if self.stability is not None else this_step, report.iterations,
                             settings.target_iterations, min_step, settings.max_step)
                continue
            problem.u.x.array[:] = converged_u
            problem.u.x.scatter_forward()
            problem.set_temperature(converged_T)
            step = this_step * CUT_BACK
            logger.warning("step to T = %.6g °C failed (SNES reason %d after %d iterations); cutting back to %.3g K",
                           target, report.reason, report.iterations, step)
            if step < min_step:
                result.completed = False
                result.message = (f"Newton did not converge beyond T = {converged_T:.6g} °C: the temperature step "
                                  f"fell below {min_step:g} K (last attempt: T = "
                                  f"{target:.6g} °C, SNES reason {report.reason})")
                return result
        result.message = f"reached T = {converged_T:.6g} °C in {len(result.steps)} steps"
        return result


class LoadRamp:
    """A static solve's loads (gravity; contact follows them) and temperature field ramped on from 0 to 1
    at the start: one step when Newton takes it, halved on failure and grown again after an easy step."""

    def __init__(self, problem: FilmProblem, solver: NewtonSolver, settings: SolverSettings,
                 min_step: float = 1e-4):
        self.problem, self.solver, self.settings, self.min_step = problem, solver, settings, min_step

    def run(self, on_step: Callable[[StepOutcome], None] | None = None) -> ContinuationResult:
        problem, settings = self.problem, self.settings
        result = ContinuationResult(completed=True, message="nothing to ramp")
        if not problem.needs_ramp:
            return result
        converged = 0.0
        converged_u = problem.u.x.array.copy()
        step = 1.0
        while converged < 1.0:
            target = min(1.0, converged + step)
            start = problem.thermal.state
            problem.apply_ramp(target)
            tick = time.perf_counter()
            report = self.solver.solve(start)
            elapsed = time.perf_counter() - tick
            if report.converged and _finite(problem):
                converged = target
                converged_u[:] = problem.u.x.array
                outcome = StepOutcome(temperature=problem.temperature, newton_iterations=report.iterations,
                                      step=0.0, wall_time_s=elapsed, load_factor=target)
                result.steps.append(outcome)
                if on_step is not None:
                    on_step(outcome)
                step = adapt(step, report.iterations, settings.target_iterations, self.min_step, 1.0)
                continue
            problem.u.x.array[:] = converged_u
            problem.u.x.scatter_forward()
            problem.apply_ramp(converged)
            step *= CUT_BACK
            logger.warning("ramp step to %.4g of the loads and temperature field failed (SNES reason %d); cutting "
                           "back to %.3g", target, report.reason, step)
            if step < self.min_step:
                result.completed = False
                result.message = (f"Newton did not converge beyond {converged:.4g} of the loads and temperature "
                                  f"field: the ramp step fell below {self.min_step:g}")
                return result
        result.message = f"loads and temperature field applied in {len(result.steps)} steps"
        return result


class ArcLengthContinuation:
    """Pseudo-arc-length (Riks) continuation in temperature, on PETSc objects.

    The unknowns are (u, T); each step adds the linear constraint
    t_u·(u − u_n)/U² + t_T (T − T_n)/Θ² = Δs along the unit tangent t of the
    path (scaled by a displacement scale U and a temperature scale Θ), and
    solves the bordered Newton system with one factorisation of the tangent
    K and two solves per iteration (K a = −R, K b = ∂R/∂T), so it needs no
    arc-length SNES (PETSc 3.18 has none). The corrector starts from the
    converged point, so its first iteration is the tangent predictor. The
    tangent of the next step is the secant of the last one, which never
    reverses along the path; a temperature that passes the end is replaced by
    a fixed-temperature Newton step landing exactly on it.
    """

    def __init__(self, problem: FilmProblem, solver: NewtonSolver, settings: SolverSettings, stability=None):
        self.problem = problem
        self.solver = solver
        self.settings = settings
        self.stability = stability  # a stability.StabilityMonitor (records, never switches), or None
        create = solver.b.duplicate
        self.rhs, self.a, self.b, self.du, self.t_u, self.u_n, self.b_T = (create() for _ in range(7))
        self.dRdT_form = dolfinx.fem.form(problem.forms.temperature_derivative)
        self.arc_length = 0.0

    def _assemble_dRdT(self) -> None:
        assemble_temperature_derivative(self.b_T, self.dRdT_form, self.problem.bcs)

    def run(self, end: float, on_step: Callable[[StepOutcome], None] | None = None,
            secant: tuple[np.ndarray, float] | None = None) -> ContinuationResult:
        """Continue to ``end``. ``secant`` (Δu array, ΔT) of a step that led to the current state sets the
        first direction, scale and length (a hand-over from temperature steps that stalled)."""
        problem, settings, solver = self.problem, self.settings, self.solver
        start = problem.temperature
        direction = 1.0 if end >= start else -1.0
        theta = abs(end - start)
        result = ContinuationResult(completed=True, message="")
        if theta <= 1e-12:
            result.message = "start and end temperatures coincide"
            return result
        u_vec = _compat.petsc_vec(problem.u)
        x = solver.x
        ksp = solver.snes.getKSP()
        converged_T = start
        u_vec.copy(self.u_n)
        # Unit tangent in the scaled norm ‖(du, dT)‖² = du·du/U² + dT²/Θ²: the first step is along T
        # alone (a plain temperature step); later ones follow the secant of the last step.
        t_T = direction * theta
        self.t_u.set(0.0)
        scale_u = None  # U, fixed at the first solve
        ds = settings.initial_step / theta
        ds_min = settings.min_step / theta
        ds_max = math.sqrt(2.0) * settings.max_step / theta
        if secant is not None and secant[1] != 0.0:
            # Equal weight to u and T along the secant, as along the first tangent below.
            du, dT_last = secant
            with self.t_u.localForm() as local:
                local.array[:] = du  # owned and ghost values, the layout of the Function's array
            du_norm = self.t_u.norm()
            scale_u = theta * max(du_norm, 1e-300) / abs(dT_last)
            length = math.sqrt(du_norm**2 / scale_u**2 + dT_last**2 / theta**2)
            self.t_u.scale(1.0 / length)
            t_T = dT_last / length
            ds = min(length, ds_max)
        while True:
            if abs(end - converged_T) <= 1e-12 * max(1.0, abs(end)):
                break
            tick = time.perf_counter()
            outcome = self._corrector(x, ksp, converged_T, t_T, scale_u, theta, ds)
            ok, iterations, T_new, scale = outcome
            if scale_u is None and scale is not None:
                scale_u = scale
            elapsed = time.perf_counter() - tick
            if ok and (T_new - end) * direction > 0:
                # Past the end: land on it with a fixed-temperature step from the last converged state.
                self.u_n.copy(u_vec)
                problem.u.x.scatter_forward()
                problem.set_temperature(end)
                report = solver.solve(converged_T)
                ok, iterations, T_new = report.converged and _finite(problem), iterations + report.iterations, end
            if ok:
                x_new = u_vec.copy()
                x_new.axpy(-1.0, self.u_n)  # secant u part
                dT = T_new - converged_T
                step_norm = math.sqrt(x_new.dot(x_new) / scale_u**2 + dT**2 / theta**2)
                # The first step's constraint fixes ΔT alone: nothing to compare with.
                first = result.steps == [] and secant is None
                if not first and T_new != end and step_norm > MAX_STRETCH * ds:
                    # The corrector wandered far off the predicted arc (jumped to another branch): retry
                    # with a shorter arc instead of skipping part of the path.
                    x_new.destroy()
                    ok = False
            if ok:
                if step_norm > 0:
                    x_new.copy(self.t_u)
                    self.t_u.scale(1.0 / step_norm)
                    t_T = dT / step_norm
                x_new.destroy()
                self.arc_length += step_norm * theta
                if self.stability is not None:
                    self.stability.observe(converged_T, T_new)
                converged_T = T_new
                u_vec.copy(self.u_n)
                step = StepOutcome(temperature=T_new, newton_iterations=iterations, step=dT, wall_time_s=elapsed,
                                   arc_length=self.arc_length)
                result.steps.append(step)
                logger.debug("T = %.5g °C  arc length %.4g  %d iterations  %.1f s", T_new, self.arc_length,
                            iterations, elapsed)
                if on_step is not None:
                    on_step(step)
                ds = adapt(ds, iterations, settings.target_iterations, ds_min, ds_max)
                continue
            self.u_n.copy(u_vec)
            problem.u.x.scatter_forward()
            problem.set_temperature(converged_T)
            ds *= CUT_BACK
            logger.warning("arc-length step from T = %.6g °C failed; cutting back to %.3g", converged_T, ds)
            if ds < ds_min:
                result.completed = False
                result.message = (f"arc-length continuation did not converge beyond T = {converged_T:.6g} °C: the "
                                  f"arc-length step fell below solver.min_step")
                return result
        result.message = f"reached T = {converged_T:.6g} °C in {len(result.steps)} arc-length steps"
        return result

    def _corrector(self, x, ksp, T_n: float, t_T: float, scale_u, theta: float, ds: float):
        """Bordered Newton from (u_n, T_n); returns (converged, iterations, T, displacement scale)."""
        tick = time.perf_counter()
        try:
            return self._bordered_newton(x, ksp, T_n, t_T, scale_u, theta, ds)
        finally:
            self.solver.timings["newton"] += time.perf_counter() - tick

    def _bordered_newton(self, x, ksp, T_n: float, t_T: float, scale_u, theta: float, ds: float):
        problem, solver, settings = self.problem, self.solver, self.settings
        self.u_n.copy(x)
        solver.begin_step(T_n)
        T = T_n
        reference = None
        for iteration in range(1, settings.max_iterations + 1):
            problem.set_temperature(T)
            solver._assemble_residual(None, x, self.rhs)
            norm = self.rhs.norm()
            if reference is not None and (norm <= settings.rtol * reference or norm <= settings.atol):
                return True, iteration - 1, T, scale_u
            if not math.isfinite(norm):
                return False, iteration, T, scale_u
            solver._assemble_jacobian(None, x, solver.A, solver.A)
            self._assemble_dRdT()
            ksp.setOperators(solver.A)
            self.rhs.scale(-1.0)
            ksp.solve(self.rhs, self.a)
            ksp.solve(self.b_T, self.b)
            if ksp.getConvergedReason() < 0:
                return False, iteration, T, scale_u
            if scale_u is None:
                # Equal weight to u and T along the first tangent: U = Θ ‖K⁻¹ ∂R/∂T‖.
                scale_u = theta * max(self.b.norm(), 1e-300)
            # Constraint g = t_u·(x − u_n)/U² + t_T (T − T_n)/Θ² − Δs, linear: its Newton update is exact.
            x.copy(self.du)
            self.du.axpy(-1.0, self.u_n)
            g = self.t_u.dot(self.du) / scale_u**2 + t_T * (T - T_n) / theta**2 - ds
            denominator = t_T / theta**2 - self.t_u.dot(self.b) / scale_u**2
            dT = (-g - self.t_u.dot(self.a) / scale_u**2) / denominator
            # du = a − b dT
            self.a.axpy(-dT, self.b)
            x.axpy(1.0, self.a)
            T += dT
            if reference is None:
                reference = max(self.b_T.norm() * abs(dT), 1e-300)
            solver._to_function(x)
            # At the residual's round-off floor: converged when the update is negligible (as SNES's stol).
            if iteration > 1 and self.a.norm() <= settings.stol * x.norm() and abs(dT) <= settings.stol * theta:
                problem.set_temperature(T)
                return True, iteration, T, scale_u
        return False, settings.max_iterations, T, scale_u


class AutoContinuation:
    """Temperature steps while they work, arc-length continuation from where they stall.

    Measured on the tapered three-ply roll (fast, 19 → 100 °C, the same 3.7473 turns): steps took 5
    steps / 20 s, arc-length 24 steps / 136 s; on a snap-through only arc-length passes the limit
    point. So steps go first, and when a step falls below ``switch_step`` the arc-length continuation
    takes over from the last converged state along the last step's secant, which it can follow round
    a turning point (a pure temperature step cannot).
    """

    def __init__(self, problem: FilmProblem, solver: NewtonSolver, settings: SolverSettings, stability=None):
        self.stepper = TemperatureStepper(problem, solver, settings,
                                          min_step=max(settings.min_step, settings.switch_step), stability=stability)
        self.arc_length = ArcLengthContinuation(problem, solver, settings, stability=stability)
        self.problem = problem

    def run(self, end: float, on_step: Callable[[StepOutcome], None] | None = None) -> ContinuationResult:
        first = self.stepper.run(end, on_step)
        if first.completed:
            return first
        logger.info("temperature steps stalled at T = %.6g °C; continuing by arc length",
                    self.problem.temperature)
        second = self.arc_length.run(end, on_step, secant=first.secant)
        second.steps = first.steps + second.steps
        if second.completed:
            second.message = (f"reached T = {self.problem.temperature:.6g} °C in {len(second.steps)} steps "
                              f"({len(first.steps)} temperature steps, then arc length from "
                              f"T = {first.steps[-1].temperature if first.steps else float('nan'):.6g} °C)")
        return second
