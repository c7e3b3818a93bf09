"""``lcfilm.solve``: scene → discretisation → mesh → problem → stepper, with observers that record, write
and checkpoint each converged step, then the run's diagnostics."""

from __future__ import annotations

import logging
import time
from pathlib import Path

from mpi4py import MPI

from ..fem.mesh import build_mesh, mesh_spec
from ..fem.problem import FilmProblem
from ..fem.shell_problem import ShellProblem
from ..plan import fidelity
from ..plan.checks import scene_warnings
from ..post.metrics import Centerline, Markers, MidSurface
from ..scene import Scene
from ..solvers import make_stepper
from ..solvers.newton import NewtonSolver
from ..solvers.stability import StabilityMonitor, stability_checked
from . import checkpoint, diagnostics
from .checkpoint import CheckpointError
from .observers import (
    CheckpointObserver,
    History,
    Progress,
    ResultsWriterObserver,
    RunState,
    SelfContact,
    StabilityRecorder,
    where,
)
from .output import ResultsWriter
from .result import Result
from .settle import SettleFailed, settle
from .stop import ResultsUnwritable, RunInterrupted, StopObserver

logger = logging.getLogger(__name__)

WEIGHT_TOLERANCE = 1e-7  # Newton's absolute tolerance under gravity, per weight of the film


def solve(scene: Scene, out: str | Path | None = None, comm: MPI.Comm = MPI.COMM_WORLD,
          petsc_options: dict | None = None, keep_shapes: bool = False, resume: bool = False,
          observers: tuple = (), run_record: dict | None = None) -> Result:
    """Solve a scene; write the results directory ``out`` as the run goes (when given: a previous run's files
    there are replaced). ``resume``: continue the dynamic run whose results (and last checkpoint) ``out``
    holds. ``observers``: objects of the user's with ``on_step(run)`` and ``close(run)`` (``run.observers``),
    called after the built-in ones. ``run_record``: the command line's ``run.json``, written once the scene
    has been meshed and its model built (so a scene that fails before leaves ``out`` as it was)."""
    tick = time.perf_counter()
    if resume and (scene.dynamics is None or out is None):
        raise CheckpointError("only a dynamic run with a results directory has checkpoints to resume from")
    run = start(scene, out, comm, petsc_options, keep_shapes, resume, run_record, tick)
    run.observers += list(observers)
    run.observers.append(StopObserver(next((o for o in run.observers if isinstance(o, CheckpointObserver)), None)))
    problem, solver, result, monitor = run.problem, run.solver, run.result, run.monitor
    logger.info("%s: %d DOFs on %d rank(s), %s", scene.name, result.dofs, comm.size, result.discretisation)
    for warning in result.warnings:
        logger.warning("warning: %s", warning)
    try:
        if run.restart is None:
            if scene.dynamics is not None:
                if problem.kin.settles:  # a ring: closed and resting on the plate before the first instant
                    result.settled = settle(problem, petsc_options)
                run.stepper.initial_acceleration()  # loads on from the first instant; the film starts at rest
            run.step(None)  # the flat reference state, step 0
        else:
            resumed_from(run)
        if monitor is not None:
            monitor.start()
        outcome = run.stepper.run(run.step)
        result.status, result.message = ("completed" if outcome.completed else "failed"), outcome.message
    except RunInterrupted as stop:
        result.status, result.message = "interrupted", f"interrupted by {stop.signal_name} at step {run.index}, " \
            + where(problem)
    except SettleFailed as error:  # nothing ran: the film could not be put at rest (a failed run, not a crash)
        result.status, result.message = "failed", str(error)
    except ResultsUnwritable as error:
        result.status, result.message = "failed", f"stopped at step {run.index}: {error}"
        out = None  # no pictures into a directory that cannot be written
    except KeyboardInterrupt:
        result.status, result.message = "failed", "interrupted"
        raise
    except Exception as error:
        result.status, result.message = "failed", f"stopped by an error: {error}"
        raise
    finally:
        result.wall_time_s = run.elapsed()
        result.time_split = solver.time_split()
        diagnostics.finish(result, run.stepper, run.surface)
        try:
            run.close()
        finally:
            if monitor is not None:
                monitor.destroy()
            solver.destroy()
    if out is not None and scene.output.pictures and scene.output.vtk and result.status != "interrupted":
        pictures(Path(out), scene, comm)
    return result


def start(scene: Scene, out, comm: MPI.Comm, petsc_options, keep_shapes: bool, resume: bool, run_record,
          tick: float) -> RunState:
    """The run's problem, solver, stepper and built-in observers. A resumed run's state is restored before the
    results writer opens the directory, so a checkpoint that does not fit changes no file; what was made is
    destroyed when a step of this fails (a marker outside the film, say)."""
    disc = fidelity.resolve(scene)
    film = build_mesh(mesh_spec(scene, disc), comm)
    problem = ShellProblem(scene, film, disc) if disc.model == "shell" else FilmProblem(scene, film, disc)
    solver = NewtonSolver(problem, scene.solver, force_scaled(problem, petsc_options))
    monitor = None
    try:
        restart = checkpoint.read(Path(out), comm, scene) if resume else None
        monitor = StabilityMonitor(problem, solver) if stability_checked(scene, disc) else None
        result = Result(scene=scene, status="running", message="", dofs=problem.num_dofs(), wall_time_s=0.0,
                        steps=[], discretisation=disc.describe(), problem=problem, warnings=scene_warnings(scene))
        run = RunState(problem, solver, make_stepper(problem, solver, monitor), result, tick,
                       earlier=(restart[0]["wall_time_s"] or 0.0) if restart else 0.0)
        run.monitor, run.restart = monitor, restart
        if restart is not None:
            run.stepper.restore(restart[0])
        run.observers = standard_observers(run, out, monitor, keep_shapes, restart, run_record)
        return run
    except BaseException:
        if monitor is not None:
            monitor.destroy()
        solver.destroy()
        raise


def standard_observers(run: RunState, out, monitor, keep_shapes: bool, restart, run_record: dict | None = None) -> list:
    """Progress, the step records, the self-contact check, the stability record, the results directory and
    the checkpoints, as the scene asks for them; ``run.centerline`` and ``run.surface`` (the mid-surface for the
    final fit) are set on the way."""
    problem, scene = run.problem, run.problem.scene
    kin, mesh, thickness = problem.kin, problem.mesh, problem.thickness
    start, end = scene.output.centerline or scene.geometry.default_centerline()
    centerline = run.centerline = Centerline(mesh, thickness, start, end, scene.output.centerline_points, kin)
    # The section is a strip: its centerline says it all. Other models also get their mid-surface fitted.
    run.surface = None if kin.gdim == 2 else MidSurface(mesh, scene.geometry, kin, mirror=kin.mirror)
    markers = Markers(mesh, thickness, scene.output.markers, kin, mirror=kin.mirror) if scene.output.markers else None
    dynamic = scene.dynamics is not None
    progress = Progress(0.0, scene.dynamics.end_time, run.tick, clock=True) if dynamic else \
        Progress(scene.temperature.start, scene.temperature.end, run.tick)
    ring = getattr(kin, "ring", None)  # a ring's state is read off its whole mid-line, whatever the output's
    loop = None if ring is None else centerline if centerline.loop is not None else Centerline(
        mesh, thickness, (0.0, 0.0), (ring.length, 0.0), scene.output.centerline_points, kin)
    observers = [History(problem, centerline, markers, keep_shapes, loop=loop), progress, SelfContact(centerline)]
    if monitor is not None:
        observers.append(StabilityRecorder(monitor))
    if out is not None:
        writer = ResultsWriter(out, problem.comm, problem, scene.output.vtk, markers=len(scene.output.markers),
                               resume_after=(restart[1][-1]["step"], restart[0]["time"]) if restart else None,
                               run_record=run_record)
        summary_every = scene.output.checkpoint_every if dynamic else scene.output.every
        observers.append(ResultsWriterObserver(writer, centerline, scene.output.every, summary_every))
    if dynamic:
        observers.append(CheckpointObserver(None if out is None else Path(out), scene.output.checkpoint_every))
    return observers


def resumed_from(run: RunState) -> None:
    """A resumed run's step records so far, and where it goes on from (its state is restored in ``start``)."""
    state, steps = run.restart
    run.result.steps = steps
    run.stepper.ledger.restore(steps[-1])  # the energy totals at the checkpoint
    run.result.resumed = {"step": len(steps) - 1, "time": run.stepper.time, "wall_time_s": state["wall_time_s"]}
    run.result.shape = run.centerline.shape(run.problem.u)
    logger.info("resuming from step %d, t = %.6g s", len(steps) - 1, run.stepper.time)


def force_scaled(problem: FilmProblem, petsc_options: dict | None) -> dict:
    """A film's weight is micronewtons: under gravity Newton's absolute tolerance (solver.atol, in N) is
    lowered to 1e-7 of the weight, unless the scene or a PETSc option sets it. Measured: with atol = 1e-10 N a
    disk lying on the plate stopped with its contact force 4e-5 off its weight; at 1e-9 of it the
    residual's round-off floor (2e-8 of the weight there) was never reached."""
    options = dict(petsc_options or {})
    settings = problem.scene.solver
    given = {key.lstrip("-") for key, _ in settings.petsc_options} | {k.lstrip("-") for k in options}
    explicit = settings.atol != type(settings)().atol  # a solver.atol of the scene's own is kept
    weight = problem.quantities.weight()
    if weight > 0 and "snes_atol" not in given and not explicit:
        options["snes_atol"] = min(problem.scene.solver.atol, WEIGHT_TOLERANCE * weight)
    return options


def pictures(out: Path, scene: Scene, comm: MPI.Comm) -> None:
    """The scene's pictures, drawn by rank 0 from the written frames; a failure costs no results."""
    if comm.rank == 0:
        from ..post.pictures import render

        try:
            render(out, wanted=list(scene.output.pictures), field=scene.output.picture_field)
        except Exception as error:  # the solve's results are safe on disk; say why there is no picture
            logger.warning("no pictures: %s: %s", type(error).__name__, error)
    comm.barrier()
