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

import numpy as np
from mpi4py import MPI

from .forms import FilmProblem
from .scene import Solver as SolverSettings
from .solver import NewtonSolver

logger = logging.getLogger(__name__)

GROWTH = 1.5
SHRINK = 0.7
CUT_BACK = 0.5


@dataclass
class StepOutcome:
    temperature: float
    newton_iterations: int
    step: float
    wall_time_s: float


@dataclass
class ContinuationResult:
    completed: bool
    message: str
    steps: list[StepOutcome] = field(default_factory=list)
    failed_attempts: int = 0


def _finite(problem: FilmProblem) -> bool:
    """True on every rank when no rank holds a NaN or Inf displacement."""
    bad = 0 if np.all(np.isfinite(problem.u.x.array)) else 1
    return problem.comm.allreduce(bad, op=MPI.SUM) == 0


class TemperatureStepper:
    """Drive ``problem`` from its current temperature to ``end`` in adaptive steps."""

    def __init__(self, problem: FilmProblem, solver: NewtonSolver, settings: SolverSettings):
        self.problem = problem
        self.solver = solver
        self.settings = settings

    def run(self, end: float, on_step: Callable[[StepOutcome], None] | None = None) -> ContinuationResult:
        problem, settings = self.problem, self.settings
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
            if ok:
                converged_T = target
                converged_u[:] = problem.u.x.array
                outcome = StepOutcome(temperature=target, newton_iterations=report.iterations, step=this_step,
                                      wall_time_s=elapsed)
                result.steps.append(outcome)
                logger.info("T = %.4g °C  step %.3g K  %d Newton iterations  %.1f s", target, this_step,
                            report.iterations, elapsed)
                if on_step is not None:
                    on_step(outcome)
                if report.iterations < settings.target_iterations:
                    step = min(settings.max_step, this_step * GROWTH)
                elif report.iterations > settings.target_iterations:
                    step = max(settings.min_step, this_step * SHRINK)
                else:
                    step = this_step
                continue
            result.failed_attempts += 1
            problem.u.x.array[:] = converged_u
            problem.u.x.scatter_forward()
            problem.set_temperature(converged_T)
            step = this_step * CUT_BACK
            logger.warning("step to T = %.6g °C failed (SNES reason %d after %d iterations); cutting back to %.3g K",
                           target, report.reason, report.iterations, step)
            if step < settings.min_step:
                result.completed = False
                result.message = (f"Newton did not converge beyond T = {converged_T:.6g} °C: the temperature step "
                                  f"fell below solver.min_step = {settings.min_step:g} K (last attempt: T = "
                                  f"{target:.6g} °C, SNES reason {report.reason})")
                return result
        result.message = f"reached T = {converged_T:.6g} °C in {len(result.steps)} steps"
        return result
