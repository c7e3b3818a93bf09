"""Temperature continuation: adaptive temperature steps with roll-back and cut-back on failure
(``step_control.StepSize``), the static loads' ramp, and the hand-over to arc length where the steps stall.

The last step lands exactly on the end temperature.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

from ..fem.problem import FilmProblem
from ..scene import Solver as SolverSettings
from .arclength import ArcLengthContinuation
from .newton import NewtonSolver
from .step_control import ContinuationResult, StepOutcome, StepSize, finite

logger = logging.getLogger(__name__)

RETRIES_AFTER_SWITCH = 3  # halvings of the step after a branch switch that falls back or fails


class TemperatureStepper:
    """Drive ``problem`` from its current temperature to ``end`` in adaptive steps."""

    def __init__(self, problem: FilmProblem, solver: NewtonSolver, settings: SolverSettings,
                 min_step: float | None = None, stability=None):
        self.problem = problem
        self.solver = solver
        self.settings = settings
        self.min_step = settings.min_step if min_step is None else min_step
        self.stability = stability  # a stability.StabilityMonitor, or None
        self._base = None  # the converged state a secant prediction starts from

    def _predict(self, secant, change: float):
        """With the problem's ``secant_predictor`` (the shell's), start Newton from the last step's secant
        scaled to this one, u + Δu ΔT / ΔT_last, and return the converged state it starts from (``base``);
        otherwise leave u at the converged state (None)."""
        if not getattr(self.problem, "secant_predictor", False) or secant is None or secant[1] == 0.0:
            return None
        u = self.problem.u
        if self._base is None:
            self._base = u.copy()
        self._base.x.array[:] = u.x.array
        u.x.array[:] += (change / secant[1]) * secant[0]
        u.x.scatter_forward()
        return self._base

    def run(self, end: float, on_step: Callable[[StepOutcome], None] | None = None) -> ContinuationResult:
        problem, settings = self.problem, self.settings
        min_step = self.min_step
        start = problem.temperature
        direction = 1.0 if end >= start else -1.0
        step = StepSize(settings.initial_step, min_step, settings.max_step, settings.target_iterations,
                        name="temperature step", unit=" K")
        converged_T = start
        converged_u = problem.u.x.array.copy()
        retries_after_switch = 0  # left for the steps after a branch switch (see below)
        result = ContinuationResult(completed=True, message="")
        if math.isclose(start, end, rel_tol=0.0, abs_tol=1e-12):
            result.message = "start and end temperatures coincide"
            return result
        while True:
            remaining = abs(end - converged_T)
            if remaining <= 1e-12 * max(1.0, abs(end)):
                break
            # Land exactly on the end; avoid a sliver of a last step.
            this_step = remaining if remaining <= 1.05 * step.size else step.size
            target = end if this_step == remaining else converged_T + direction * this_step
            problem.set_temperature(target)
            tick = time.perf_counter()
            report = self.solver.solve(converged_T, base=self._predict(result.secant, target - converged_T))
            elapsed = time.perf_counter() - tick
            ok = report.converged and finite(problem.u, problem.comm)
            switched = None
            fell_back = False
            if ok and retries_after_switch and self.stability.unstable_again():
                # Newton fell back from the buckled branch onto the unbuckled path, now unstable: a failed
                # step, not a new bifurcation.
                ok, fell_back = False, True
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
                step.grow(report.iterations, size=planned if self.stability is not None else this_step)
                retries_after_switch = 0
                events = self.stability.events if switched is not None else []
                if events and events[-1].side != 0.0 and sum(event.side != 0.0 for event in events) == 1:
                    # Just past a pitchfork the buckled branch's amplitude goes as √(T − T_c), and the switched
                    # state lies about half the bracket past T_c. Newton from it (no secant yet) stays on the
                    # branch only for a step of a fraction of T − T_c (the tangent turns indefinite beyond
                    # 2 (T − T_c) in the reduced quartic; measured on the Modes–Warner shell: ~0.5–0.7 of it);
                    # a longer step falls back onto the unstable unbuckled path. So the next step is half that
                    # distance, below the stepper's smallest if need be, and a step that falls back (or
                    # fails) is retried at half the size a few times; then the secant and the growth take over.
                    # The first switch only: on a buckled branch a near-zero eigenvalue's sign can flicker with
                    # round-off from step to step (the narrow twisted ribbon on dolfinx 0.9), each flicker a
                    # "switch" a hair past its bracket, and limiting each collapsed the steps to 1e-6 K.
                    distance = abs(switched - events[-1].temperature)
                    step.size = min(step.size, max(0.5 * distance, settings.min_step))
                    retries_after_switch = RETRIES_AFTER_SWITCH
                continue
            problem.u.x.array[:] = converged_u
            problem.u.x.scatter_forward()
            problem.set_temperature(converged_T)
            step.cut_back(this_step)
            if retries_after_switch:
                retries_after_switch -= 1
                logger.info("the step after the branch switch, to T = %.6g °C, %s; retrying at %.3g K", target,
                            "fell back onto the unbuckled path" if fell_back else "failed", step.size)
                continue
            logger.warning("step to T = %.6g °C failed (SNES reason %d after %d iterations); cutting back to %.3g K",
                           target, report.reason, report.iterations, step.size)
            if step.exhausted:
                result.completed = False
                result.message = step.message(f"Newton did not converge beyond T = {converged_T:.6g} °C",
                                              f" (last attempt: T = {target:.6g} °C, SNES reason {report.reason})")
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
        step = StepSize(1.0, self.min_step, 1.0, settings.target_iterations, name="ramp step")
        while converged < 1.0:
            target = min(1.0, converged + step.size)
            start = problem.thermal.state
            problem.apply_ramp(target)
            tick = time.perf_counter()
            report = self.solver.solve(start)
            elapsed = time.perf_counter() - tick
            if report.converged and finite(problem.u, problem.comm):
                converged = target
                converged_u[:] = problem.u.x.array
                outcome = StepOutcome(temperature=problem.temperature, newton_iterations=report.iterations,
                                      step=0.0, wall_time_s=elapsed, load_factor=target)
                result.steps.append(outcome)
                if on_step is not None:
                    on_step(outcome)
                step.grow(report.iterations)
                continue
            problem.u.x.array[:] = converged_u
            problem.u.x.scatter_forward()
            problem.apply_ramp(converged)
            step.cut_back()
            logger.warning("ramp step to %.4g of the loads and temperature field failed (SNES reason %d); cutting "
                           "back to %.3g", target, report.reason, step.size)
            if step.exhausted:
                result.completed = False
                result.message = step.message(f"Newton did not converge beyond {converged:.4g} of the loads and "
                                              "temperature field")
                return result
        result.message = f"loads and temperature field applied in {len(result.steps)} steps"
        return result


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
        self.problem, self.solver, self.settings, self.stability = problem, solver, settings, stability

    def run(self, end: float, on_step: Callable[[StepOutcome], None] | None = None) -> ContinuationResult:
        start = self.problem.temperature
        first = self.stepper.run(end, on_step)
        if first.completed:
            return first
        logger.info("temperature steps stalled at T = %.6g °C; continuing by arc length",
                    self.problem.temperature)
        # Built only now: its ∂R/∂T form (and the shell's stack rates) cost a compile that most runs never need.
        arc_length = ArcLengthContinuation(self.problem, self.solver, self.settings, stability=self.stability)
        second = arc_length.run(end, on_step, secant=first.secant)
        second.steps = first.steps + second.steps
        if second.completed:
            second.message = (f"reached T = {self.problem.temperature:.6g} °C in {len(second.steps)} steps "
                              f"({len(first.steps)} temperature steps, then arc length from "
                              f"T = {first.steps[-1].temperature if first.steps else start:.6g} °C)")
        return second
