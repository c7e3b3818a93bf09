"""One step-size control for every stepper (temperature steps, the load ramp, arc length, time steps).

The usual target-iteration rule (as FESTIM's): a step that converged in fewer Newton iterations than the
target grows the next one, one that needed more shrinks it; a failed step is rolled back to the last
converged state by its stepper and retried at half the size, until the size falls below the smallest,
which ends the run with a message that says where and why.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from mpi4py import MPI

GROWTH = 1.5
SHRINK = 0.7
CUT_BACK = 0.5


@dataclass
class StepSize:
    """The current step size, within [smallest, largest], steered by Newton's iteration counts.

    ``name`` and ``limit`` word the message of a run that gave up ("the {name} fell below {limit}");
    ``limit`` defaults to the smallest size and ``unit``."""

    size: float
    smallest: float
    largest: float
    target: int  # Newton iterations
    name: str = "step"
    unit: str = ""
    limit: str | None = None

    def next_size(self, iterations: int, size: float | None = None, target: int | None = None) -> float:
        """The size to follow a step of ``size`` (default: the current one) that converged in ``iterations``:
        grown after an easy step, shrunk after a hard one (against ``target``, default the control's)."""
        size = self.size if size is None else size
        target = self.target if target is None else target
        if iterations < target:
            return min(self.largest, size * GROWTH)
        if iterations > target:  # (a step below the smallest, as after a branch switch, is not raised to it)
            return max(min(self.smallest, size), size * SHRINK)
        return size

    def grow(self, iterations: int, size: float | None = None) -> float:
        """Take the next size after a step that converged (``next_size``)."""
        self.size = self.next_size(iterations, size)
        return self.size

    def cut_back(self, failed: float | None = None) -> float:
        """The size to retry with after a failed step of ``failed`` (default: the current size)."""
        self.size = (self.size if failed is None else failed) * CUT_BACK
        return self.size

    @property
    def exhausted(self) -> bool:
        """Cut back below the smallest size: the stepper gives up."""
        return self.size < self.smallest

    def message(self, where: str, detail: str = "") -> str:
        """Why a run stopped: ``where`` it last converged, then what fell below what, then ``detail``."""
        limit = self.limit if self.limit is not None else f"{self.smallest:g}{self.unit}"
        return f"{where}: the {self.name} fell below {limit}{detail}"


def finite(u, comm: MPI.Comm) -> bool:
    """True on every rank when no rank holds a NaN or Inf in ``u`` (a Function)."""
    bad = 0 if np.all(np.isfinite(u.x.array)) else 1
    return comm.allreduce(bad, op=MPI.SUM) == 0


@dataclass
class StepOutcome:
    """One converged step, as a stepper reports it to the run."""

    temperature: float
    newton_iterations: int
    step: float
    wall_time_s: float
    arc_length: float = 0.0  # along the path, in K-equivalent units (arc-length continuation)
    load_factor: float = 1.0  # the share of the static loads (gravity) applied
    time: float = 0.0  # physical time of a dynamic run (s)
    energy: dict | None = None  # a dynamic run's running energy totals (solvers.energy.EnergyLedger)


@dataclass
class ContinuationResult:
    """How a stepper's run ended, and its steps."""

    completed: bool
    message: str
    steps: list[StepOutcome] = field(default_factory=list)
    # The last converged step as (Δu array, ΔT): where a stalled stepping run hands over to arc-length.
    secant: tuple[np.ndarray, float] | None = None
