"""The temperature stepper's step after a branch switch (``solvers.continuation.TemperatureStepper``), driven by
a stand-in problem, Newton and stability monitor: the switch's step is half the switched state's distance from
the critical point, a step that falls back onto the unbuckled path is retried at half the size, and a
critical point with no switch (a limit point) leaves the steps alone."""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import pytest
from mpi4py import MPI

from lcfilm.scene import Solver
from lcfilm.solvers.continuation import RETRIES_AFTER_SWITCH, TemperatureStepper
from lcfilm.solvers.stability import StabilityEvent

CRITICAL, SWITCHED = 20.1, 20.13  # the bracket's middle, and the temperature the switched state is at


class Problem:
    def __init__(self):
        self.u = SimpleNamespace(x=SimpleNamespace(array=np.zeros(3), scatter_forward=lambda: None))
        self.comm = MPI.COMM_WORLD
        self.temperature = 20.0

    def set_temperature(self, T):
        self.temperature = T


@dataclass
class Newton:
    problem: Problem
    targets: list = field(default_factory=list)

    def solve(self, T_previous, base=None):
        self.targets.append(self.problem.temperature)
        return SimpleNamespace(converged=True, iterations=4, reason=2)


@dataclass
class Monitor:
    """Crosses the critical point on the first step past it; ``side`` 0 is a limit point (no switch). A step
    after the switch longer than ``holds`` K falls back onto the unbuckled path."""

    side: float = 1.0
    holds: float = 0.01
    switched_at: float | None = None
    events: list = field(default_factory=list)
    fell_back: int = 0
    last: float = SWITCHED

    def after_step(self, T_stable, u_stable, T):
        if self.events or T < CRITICAL:
            return None
        self.events.append(StabilityEvent(kind="bifurcation" if self.side else "limit point", temperature=CRITICAL,
                                          bracket=(CRITICAL - 0.03, SWITCHED), negative_eigenvalues=1,
                                          eigenvalue=-1.0, side=self.side))
        return SWITCHED

    def unstable_again(self):
        fell = self.problem.temperature - SWITCHED > self.holds
        self.fell_back += fell
        return fell


def run(side: float, holds: float = 1.0):
    problem = Problem()
    newton = Newton(problem)
    monitor = Monitor(side=side, holds=holds)
    monitor.problem = problem
    settings = Solver(initial_step=0.5, min_step=1e-4, max_step=5.0)
    result = TemperatureStepper(problem, newton, settings, stability=monitor).run(21.0)
    assert result.completed and problem.temperature == 21.0
    return newton.targets, monitor


def test_the_step_after_a_switch_is_half_its_distance_from_the_critical_point():
    targets, monitor = run(side=1.0)
    after = targets[targets.index(20.5) + 1]
    assert after == pytest.approx(SWITCHED + 0.5 * (SWITCHED - CRITICAL))
    assert monitor.fell_back == 0


def test_a_step_that_falls_back_after_a_switch_is_retried_at_half_the_size():
    targets, monitor = run(side=1.0, holds=0.01)  # the half-distance step (0.015 K) falls back
    first = targets.index(20.5) + 1
    assert targets[first:first + 2] == pytest.approx([SWITCHED + 0.015, SWITCHED + 0.0075])
    assert monitor.fell_back == 1 and len(monitor.events) == 1
    assert RETRIES_AFTER_SWITCH >= 1


def test_a_critical_point_without_a_switch_leaves_the_steps_alone():
    targets, monitor = run(side=0.0)
    after = targets[targets.index(20.5) + 1]
    assert after - SWITCHED > 0.5  # grown from the planned 0.5 K step, not limited
    assert monitor.fell_back == 0
