"""Newton (SNES, the mixed Jacobian), one step-size control, continuation in temperature (steps, arc length),
stability and branch switching, and time stepping; ``make_stepper`` picks what a scene needs."""

from __future__ import annotations

from collections.abc import Callable

from .arclength import ArcLengthContinuation
from .continuation import AutoContinuation, LoadRamp, TemperatureStepper
from .step_control import ContinuationResult, StepOutcome
from .timestepper import TimeStepper


class StaticPath:
    """A quasi-static run: the static loads and a temperature field ramped on, then the continuation in
    temperature to the scene's end (a field's run ends with its ramp)."""

    def __init__(self, problem, solver, continuation):
        self.problem, self.solver, self.continuation = problem, solver, continuation

    def run(self, on_step: Callable[[StepOutcome], None]) -> ContinuationResult:
        scene = self.problem.scene
        outcome = LoadRamp(self.problem, self.solver, scene.solver).run(on_step)
        if outcome.completed and not scene.temperature.is_field:
            outcome = self.continuation.run(scene.temperature.end, on_step)
        return outcome


def make_stepper(problem, solver, stability=None):
    """The stepper a scene asks for: time steps with [dynamics]; otherwise the static path with
    ``solver.method``'s continuation (``stability``: a StabilityMonitor, or None). ``run(on_step)`` runs it."""
    scene = problem.scene
    if scene.dynamics is not None:
        return TimeStepper(problem, solver)
    kinds = {"arc-length": ArcLengthContinuation, "steps": TemperatureStepper, "auto": AutoContinuation}
    # A model may scale the temperature steps to its film (fem.shell_problem: kelvin per bending angle).
    settings = getattr(problem, "continuation_settings", scene.solver)
    return StaticPath(problem, solver, kinds[settings.method](problem, solver, settings, stability=stability))


__all__ = ["StaticPath", "make_stepper"]
