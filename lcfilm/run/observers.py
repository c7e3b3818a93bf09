"""What a run does with each converged step, as a list of observers (FESTIM's exports are the model): each
has ``on_step(run)``, called after every converged step (and once for the flat reference state, step 0,
with ``run.outcome`` None), and ``close(run)``, called once when the run ends, however it ends.

A user's script may pass observers of its own to ``lcfilm.solve(scene, observers=[...])``: they are
called after the built-in ones, so ``run.record`` (the step's record, as ``summary.json`` holds it) is
complete.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from mpi4py import MPI

from ..post.metrics import Centerline, CenterlineShape, Markers, centerline_self_contact, ring_state
from ..solvers.energy import EnergyLedger
from ..solvers.step_control import StepOutcome
from . import checkpoint, stop
from .output import ResultsWriter
from .result import Result
from .stop import ResultsUnwritable

logger = logging.getLogger(__name__)


@dataclass
class RunState:
    """What observers see: the problem and its solver, the result so far, and the step just taken."""

    problem: Any  # fem.problem.FilmProblem
    solver: Any  # solvers.newton.NewtonSolver
    stepper: Any
    result: Result
    tick: float  # perf_counter() at the run's start
    earlier: float = 0.0  # s a resumed run had cost at its checkpoint
    outcome: StepOutcome | None = None
    observers: list = field(default_factory=list)
    centerline: Centerline | None = None  # the film's centerline probe (post.metrics)
    surface: Any = None  # its mid-surface probe, for the final shape fit (None on the section)
    monitor: Any = None  # a solvers.stability.StabilityMonitor, or None
    restart: tuple | None = None  # a resumed run's checkpoint: (state, step records)
    output_error: str | None = None  # a results file this rank could not write (the ranks stop on it together)

    @property
    def index(self) -> int:
        """The step just recorded (0: the flat reference state)."""
        return len(self.result.steps) - 1

    @property
    def record(self) -> dict:
        return self.result.steps[-1]

    def elapsed(self) -> float:
        return self.earlier + time.perf_counter() - self.tick

    def step(self, outcome: StepOutcome | None) -> None:
        """The steppers' callback: every observer, in order."""
        self.outcome = outcome
        for observer in self.observers:
            observer.on_step(self)

    def close(self) -> None:
        for observer in self.observers:
            observer.close(self)


class Observer(Protocol):
    def on_step(self, run: RunState) -> None: ...

    def close(self, run: RunState) -> None: ...


class History:
    """Appends each step's record to ``result.steps``: temperature, time, Newton iterations, the centerline's
    turns, curvature and tip, the energies and the terms' integrals, the markers; and warns once when the
    centerline passes through itself (the model has no self-contact). ``loop``: a ring's whole mid-line, from
    the joint round to it, whose ``ring`` state each record gets (``post.metrics.ring_state``)."""

    def __init__(self, problem, centerline: Centerline, markers: Markers | None, keep_shapes: bool = False,
                 loop: Centerline | None = None):
        self.problem, self.centerline, self.markers, self.keep_shapes = problem, centerline, markers, keep_shapes
        self.loop = loop

    def on_step(self, run: RunState) -> None:
        result, problem = run.result, self.problem
        shape = self.centerline.shape(problem.u)
        result.shape = shape
        if self.keep_shapes:
            result.shapes.append(shape)
        record = step_record(len(result.steps), run.outcome, problem, shape, self.markers)
        if self.loop is not None:  # a ring: where it is and how far it has turned
            whole = shape if self.loop is self.centerline else self.loop.shape(problem.u)
            record["ring"] = ring_state(whole, self.loop.thickness)
        result.steps.append(record)
        result.wall_time_s = run.elapsed()

    def close(self, run: RunState) -> None:
        run.result.wall_time_s = run.elapsed()


class SelfContact:
    """The first temperature at which the film's centerline passes through itself."""

    def __init__(self, centerline: Centerline):
        self.centerline = centerline

    def on_step(self, run: RunState) -> None:
        result = run.result
        if result.self_intersection is None and centerline_self_contact(result.shape, self.centerline.thickness,
                                                                         self.centerline.loop):
            result.self_intersection = run.problem.temperature
            logger.warning("the film passes through itself at T = %.4g °C: the model has no self-contact, so "
                           "the shape beyond this point is not physical", run.problem.temperature)

    def close(self, run: RunState) -> None:
        pass


class StabilityRecorder:
    """The tangent's negative eigenvalues at each step, and the monitor's account of the run."""

    def __init__(self, monitor):
        self.monitor = monitor

    def on_step(self, run: RunState) -> None:
        if run.outcome is not None:
            run.record["negative_eigenvalues"] = self.monitor.negative
            run.result.stability = self.monitor.describe()

    def close(self, run: RunState) -> None:
        run.result.stability = self.monitor.describe()
        run.result.time_split["stability_s"] = run.problem.comm.allreduce(self.monitor.seconds, op=MPI.MAX)


class ResultsWriterObserver:
    """The results directory as the run goes: the step's record every step (appended), the centerline and the
    deformed film every ``output.every`` steps and at the last, ``summary.json`` at the start, every
    ``summary_every`` steps (a dynamic run's checkpoints) and at the end.

    The summary holds every record, so writing it costs more as the run goes: it is skipped at a due step while
    its writes have cost more than ``SUMMARY_SHARE`` of the run's time (measured: 12 s of a 33 s, 303-step run
    when it was written at every step). A write that fails (a full disk) is kept in ``run.output_error`` for the
    ranks to stop on together (``stop.StopObserver``), not raised on rank 0 alone."""

    SUMMARY_SHARE = 0.02

    def __init__(self, writer: ResultsWriter, centerline: Centerline, every: int, summary_every: int | None = None):
        self.writer, self.centerline, self.every = writer, centerline, every
        self.summary_every = summary_every or every
        self.summary_seconds = 0.0
        self._written = False
        self._run: RunState | None = None
        self._writing = False  # a summary being written: the signal's own write comes after it
        stop.when_asked(self._interrupted)

    def _interrupted(self, signal_name: str) -> None:
        """At SIGTERM or SIGINT (from the handler, rank 0 writes): summary.json says at once that the run is
        stopping and how to go on, in case its launcher ends it before the next converged step. Inside
        another summary write it waits for that write's end (``_write_summary``)."""
        run = self._run
        if run is None or self._writing or run.result.status != "running" or not run.result.steps:
            return
        self.writer.write_summary(self._stopping_summary(run, signal_name))

    def _stopping_summary(self, run: RunState, signal_name: str) -> dict:
        last = run.result.steps[-1]
        at = f", t = {last['time']:.6g} s" if "time" in last else ""
        how = (f"if it ended before that, `lcfilm run --resume {self.writer.directory}` goes on from its last "
               "checkpoint" if run.problem.scene.dynamics is not None else
               "a quasi-static run starts again from the flat film")
        message = f"interrupted by {signal_name} after step {last['step']}{at}: the run stops at its next " \
                  f"converged step; {how}"
        return {**run.result.summary(), "status": "interrupted", "message": message}

    def _write_summary(self, summary: dict) -> None:
        """summary.json, with the signal handler's own write held off meanwhile; once a stop has been asked
        for, a running run's summary says it is stopping instead (a later kill leaves that)."""
        self._writing = True
        try:
            asked = stop.REQUEST.signal_name
            if asked and summary.get("status") == "running" and self._run is not None and self._run.result.steps:
                summary = self._stopping_summary(self._run, asked)
            self.writer.write_summary(summary)
        finally:
            self._writing = False
        asked = stop.REQUEST.signal_name
        if asked and summary.get("status") == "running":  # the signal came during the write
            self._interrupted(asked)

    def _frame(self, run: RunState, index: int, shape: CenterlineShape) -> None:
        problem = run.problem
        self.writer.write_centerline(index, problem.temperature, self.centerline.s, shape.position)
        self.writer.write_fields(problem.temperature, frame_label(problem))

    def _summary(self, run: RunState) -> None:  # rank 0 writes
        tick = time.perf_counter()
        self._write_summary(run.result.summary())
        self.summary_seconds += time.perf_counter() - tick

    def _attempt(self, run: RunState, write, *args) -> None:
        """One write; a failure (a full disk) is kept for the ranks to stop on together, not raised on one."""
        try:
            write(*args)
        except OSError as error:
            run.output_error = run.output_error or f"the results could not be written to {self.writer.directory}: " \
                f"{error}"

    def on_step(self, run: RunState) -> None:
        self._run = run
        self._attempt(run, self.writer.write_history, run.record)  # rank 0's files
        if run.index % self.every == 0 or run.outcome is None:
            problem = run.problem
            self._attempt(run, self.writer.write_centerline, run.index, problem.temperature, self.centerline.s,
                          run.result.shape.position)
            self._attempt(run, self.writer.write_fields, problem.temperature, frame_label(problem))  # collective
        run.result.message = f"running: reached {where(run.problem)}"
        due = run.index % self.summary_every == 0 and self.summary_seconds <= self.SUMMARY_SHARE * run.elapsed()
        if run.outcome is None or due or not self._written:  # a resumed run says at once that it runs again
            self._attempt(run, self._summary, run)
            self._written = True
        # The ranks agree here, before the checkpoint: a step whose files failed is not checkpointed.
        failed = next((error for error in run.problem.comm.allgather(run.output_error or "") if error), "")
        if failed:
            raise ResultsUnwritable(failed)

    def close(self, run: RunState) -> None:
        stop.forget(self._interrupted)
        result = run.result
        last = result.steps[-1]["step"] if result.steps else -1
        try:
            if last % self.every != 0 and result.shape is not None:
                self._frame(run, last, result.shape)
            self._write_summary(result.summary())  # the run's last word: it has ended, no signal writes after it
        except OSError as error:  # the ranks are past their last collective step: the run has failed
            result.status = "failed"
            result.message = f"{result.message}; then the results could not be written to {self.writer.directory}: " \
                f"{error}"
            logger.error("the results could not be written to %s: %s", self.writer.directory, error)
        finally:
            self.writer.close()


class CheckpointObserver:
    """A dynamic run's restart checkpoint every ``output.checkpoint_every`` steps (and at the start), when it
    has a results directory. A run resumed from a checkpoint starts on a new preconditioner: so does this one
    at every checkpoint step, with or without a directory, and the two take the same Newton path."""

    def __init__(self, out: Path | None, every: int):
        self.out, self.every = out, every

    def on_step(self, run: RunState) -> None:
        due = run.outcome is not None and run.index % self.every == 0
        if due or run.outcome is None:
            self.write(run)
        if due:
            run.solver.refresh_preconditioner()

    def write(self, run: RunState) -> None:
        """A checkpoint of the state just recorded (with a results directory)."""
        if self.out is not None:
            checkpoint.write(self.out, run.problem.comm, run.stepper.state(), run.index, run.problem.scene,
                             run.result.wall_time_s)

    def close(self, run: RunState) -> None:
        pass


class Progress:
    """One line per converged step: step, temperature (or time), Newton iterations, arc length, elapsed and
    an estimate of the time left (from the share of the temperature range, or of the time, covered so far)."""

    def __init__(self, start: float, end: float, tick: float, clock: bool = False):
        self.start, self.end, self.tick, self.clock = start, end, tick, clock
        self.covered = 0.0

    def on_step(self, run: RunState) -> None:
        if run.outcome is not None:
            self.report(run.index, run.outcome)

    def close(self, run: RunState) -> None:
        pass

    def report(self, index: int, outcome: StepOutcome) -> None:
        elapsed = time.perf_counter() - self.tick
        span = self.end - self.start
        where = outcome.time if self.clock else outcome.temperature
        share = (where - self.start) / span if span else 1.0
        self.covered = min(1.0, max(self.covered, share))  # paths that turn back cover nothing new
        left = elapsed * (1.0 - self.covered) / self.covered if self.covered > 0 else float("nan")
        arc = f"  arc {outcome.arc_length:8.4g}" if outcome.arc_length else ""
        at = f"t = {outcome.time:.6g} s  T = {outcome.temperature:.4f} °C" if self.clock else \
            f"T = {outcome.temperature:8.4f} °C"
        logger.info("step %3d  %s  Newton %2d%s  elapsed %s  left ~%s", index, at, outcome.newton_iterations, arc,
                    _clock(elapsed), _clock(left))


def _clock(seconds: float) -> str:
    if not seconds == seconds:  # NaN
        return "?"
    seconds = int(round(seconds))
    return f"{seconds // 3600:d}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


def step_record(step: int, outcome: StepOutcome | None, problem, shape: CenterlineShape,
                markers: Markers | None) -> dict:
    """One step's record (``summary.json`` ``steps``, ``history.csv``)."""
    low, high = problem.thermal.range()
    record = {"step": step, "time": problem.time, "temperature": problem.temperature, "temperature_min": low,
              "temperature_max": high,
              "newton_iterations": outcome.newton_iterations if outcome else 0,
              "turns": shape.turns, "mean_curvature": shape.mean_curvature, "tip": shape.tip.tolist(),
              "energy": problem.quantities.energy(), "step_wall_time_s": outcome.wall_time_s if outcome else 0.0,
              "arc_length": outcome.arc_length if outcome else 0.0}
    if markers is not None:
        record["markers"] = markers.positions(problem.u).tolist()
    if problem.terms:
        record["load_factor"] = float(problem.load_factor.value)
        record.update(problem.quantities.term_values())
    if problem.inertia is not None:
        record["total_energy"] = record["energy"] + sum(record.get(k, 0.0) for k in (
            "kinetic_energy", "gravity_energy", "contact_energy"))
        record.update(outcome.energy if outcome is not None and outcome.energy else
                      dict.fromkeys(EnergyLedger.KEYS, 0.0))
    return record


def frame_label(problem) -> float:
    """Frames of a dynamic run go by time (s), of a quasi-static one by temperature (°C)."""
    return problem.time if problem.inertia is not None else problem.temperature


def where(problem) -> str:
    if problem.inertia is not None:
        return f"t = {problem.time:.6g} s"
    return f"T = {problem.temperature:.6g} °C"
