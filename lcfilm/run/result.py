"""What a run produced: its status, step records and diagnostics, and the summary written from them."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

from mpi4py import MPI

from ..fem.problem import FilmProblem
from ..post.metrics import CenterlineShape
from ..post.motion import motion_inputs
from ..scene import Scene
from .checkpoint import scene_fingerprint
from .output import versions


@dataclass
class Result:
    """What a run produced. ``problem`` holds the final fields (displacement, director, …)."""

    scene: Scene
    status: str  # running (the summary of the start or a checkpoint) | completed | failed | interrupted
    message: str
    dofs: int
    wall_time_s: float
    steps: list[dict]
    discretisation: dict
    problem: FilmProblem | None = None
    shape: CenterlineShape | None = None  # final centerline
    shapes: list[CenterlineShape] = field(default_factory=list)  # one per converged step
    self_intersection: float | None = None  # first temperature at which the film passes through itself
    time_split: dict = field(default_factory=dict)  # residual / Jacobian assembly and linear solves, s
    warnings: list[str] = field(default_factory=list)  # what the model may not answer well (checks.py)
    stability: dict = field(default_factory=lambda: {"checked": False})  # stability.StabilityMonitor.describe()
    dynamics: dict | None = None  # a dynamic run's energy balance
    motion: dict | None = None  # a dynamic run on a plate: lifted, rocking, toppled, at rest (motion.py)
    # A resumed run: the checkpoint it went on from ({step, time, wall_time_s}). Its wall_time_s then counts
    # the checkpoint's too: what the steps cost, over every process that ran them (not the steps that a
    # killed process took after its last checkpoint, which the resumed one repeats). None in a checkpoint
    # written before lcfilm kept it; time_split is this process's alone.
    resumed: dict | None = None
    # A dynamic run whose model starts from a static solve (a ring at rest on the plate: run.settle): what it took.
    settled: dict | None = None

    @property
    def completed(self) -> bool:
        return self.status == "completed"

    @property
    def final(self) -> dict | None:
        return self.steps[-1] if self.steps else None

    @functools.cached_property
    def fingerprint(self) -> str:
        """The scene's fingerprint (``run.checkpoint.scene_fingerprint``): which scene a directory holds."""
        return scene_fingerprint(self.scene)

    def summary(self) -> dict:
        return {"name": self.scene.name, "fingerprint": self.fingerprint, "status": self.status,
                "message": self.message, "versions": versions(),
                "ranks": MPI.COMM_WORLD.size if self.problem is None else self.problem.comm.size,
                "dofs": self.dofs, "wall_time_s": self.wall_time_s, "model": self.discretisation,
                "self_intersection": self.self_intersection, "warnings": self.warnings,
                "stability": self.stability, "dynamics": self.dynamics, "motion": self.motion,
                "motion_inputs": motion_inputs(self.scene),
                "time_split": self.time_split, "resumed": self.resumed, "settled": self.settled, "steps": self.steps,
                "final": self.final}
