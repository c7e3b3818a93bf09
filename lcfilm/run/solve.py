"""``lcfilm.solve``: scene → mesh → problem → continuation → metrics → results."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mpi4py import MPI

from . import checkpoint
from ..plan import fidelity
from .checkpoint import CheckpointError
from ..plan.checks import scene_warnings
from ..solvers.continuation import ArcLengthContinuation, AutoContinuation, LoadRamp, StepOutcome, TemperatureStepper
from ..solvers.timestepper import TimeStepper
from ..fem.problem import FilmProblem
from ..fem.mesh import MeshSpec, build_mesh
from ..post.metrics import Centerline, CenterlineShape, Markers, MidSurface, centerline_self_contact, describe_shape
from ..post.motion import describe_motion, motion_inputs
from .output import ResultsWriter, versions
from ..scene import Scene
from ..solvers.newton import NewtonSolver
from ..solvers.stability import StabilityMonitor

logger = logging.getLogger(__name__)


@dataclass
class Result:
    """What a run produced. ``problem`` holds the final fields (displacement, director, …)."""

    scene: Scene
    status: str  # running (the summary written at every step) | completed | failed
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

    @property
    def completed(self) -> bool:
        return self.status == "completed"

    @property
    def final(self) -> dict | None:
        return self.steps[-1] if self.steps else None

    def summary(self) -> dict:
        return {"name": self.scene.name, "status": self.status, "message": self.message, "versions": versions(),
                "ranks": MPI.COMM_WORLD.size if self.problem is None else self.problem.comm.size,
                "dofs": self.dofs, "wall_time_s": self.wall_time_s, "model": self.discretisation,
                "self_intersection": self.self_intersection, "warnings": self.warnings,
                "stability": self.stability, "dynamics": self.dynamics, "motion": self.motion,
                "motion_inputs": motion_inputs(self.scene),
                "time_split": self.time_split, "resumed": self.resumed, "steps": self.steps,
                "final": self.final}


def stability_checked(scene: Scene, disc: fidelity.Discretisation) -> bool:
    """``solver.stability``; under auto, wherever the film can buckle: not on the section, nor on a strip
    that bends about y alone (it rolls from the first kelvin) or a film with nothing to bend it."""
    setting = scene.solver.stability
    if scene.dynamics is not None:
        return False  # inertia carries a film over a loss of stability by itself
    if setting != "auto":
        return setting == "on"
    return disc.model != "section" and disc.resolution.get("case") not in ("cylindrical", "flat")


def mesh_spec(scene: Scene, disc: fidelity.Discretisation) -> MeshSpec:
    nominal = tuple(float(f) for f in scene.ply_fractions_at(scene.geometry.thickness.minimum()))
    return MeshSpec(geometry=scene.geometry, ply_fractions=nominal, size=disc.size,
                    cells_per_ply=disc.cells_per_ply, cell=disc.cell, size_across=disc.size_across,
                    local_fractions=scene.ply_fractions_at if scene.varying_ply_fractions else None,
                    model=disc.model)


def _record(step: int, outcome: StepOutcome | None, problem: FilmProblem, shape: CenterlineShape,
            markers: Markers | None) -> dict:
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
    return record


ENERGY_GROWTH_BOUND = 1e-3  # of the run's largest energy, while the temperature holds still


def energy_growth(steps: list[dict]) -> float:
    """How much the total energy of a dynamic run grew over the steps in which nothing heated the film
    (the sum of its rises), relative to the run's largest kinetic, elastic or gravity energy."""
    def temperatures(record: dict) -> tuple:
        return tuple(record.get(k) for k in ("temperature", "temperature_min", "temperature_max"))

    rises = [b["total_energy"] - a["total_energy"] for a, b in zip(steps, steps[1:])
             if temperatures(a) == temperatures(b)]
    scale = max((abs(r.get(k, 0.0)) for r in steps for k in ("kinetic_energy", "energy", "gravity_energy")),
                default=0.0)
    return sum(max(rise, 0.0) for rise in rises) / scale if scale > 0 else 0.0


def solve(scene: Scene, out: str | Path | None = None, comm: MPI.Comm = MPI.COMM_WORLD,
          petsc_options: dict | None = None, keep_shapes: bool = False, resume: bool = False) -> Result:
    """Solve a scene; write the results directory ``out`` as the run goes (when given). ``resume``: continue
    the dynamic run whose results (and last checkpoint) ``out`` holds."""
    tick = time.perf_counter()
    if resume and (scene.dynamics is None or out is None):
        raise CheckpointError("only a dynamic run with a results directory has checkpoints to resume from")
    disc = fidelity.resolve(scene)
    film = build_mesh(mesh_spec(scene, disc), comm)
    problem = FilmProblem(scene, film, disc)
    solver = NewtonSolver(problem, scene.solver, _force_scaled(problem, petsc_options))
    settings = scene.solver
    start, end = scene.output.centerline or scene.geometry.default_centerline()
    centerline = Centerline(film.mesh, scene.geometry.thickness, start, end, scene.output.centerline_points,
                            problem.kin)
    # The section is a strip: its centerline says it all. Other models also get their mid-surface fitted.
    surface = None if disc.model == "section" else MidSurface(film.mesh, scene.geometry, problem.kin,
                                                               mirror=disc.model == "half")
    markers = Markers(film.mesh, scene.geometry.thickness, scene.output.markers, problem.kin,
                      mirror=disc.model == "half") if scene.output.markers else None
    restart = checkpoint.read(Path(out), comm, scene) if resume else None
    earlier = (restart[0]["wall_time_s"] or 0.0) if restart else 0.0  # s the run had cost at its checkpoint
    writer = ResultsWriter(out, comm, problem, scene.output.vtk, markers=len(scene.output.markers),
                           resume_after=(restart[1][-1]["step"], restart[0]["time"]) if restart else None) \
        if out is not None else None
    # Made last before the try below, whose finally destroys it.
    monitor = StabilityMonitor(problem, solver) if stability_checked(scene, disc) else None
    if scene.dynamics is not None:
        stepper = TimeStepper(problem, solver)
    elif settings.method == "arc-length":
        stepper = ArcLengthContinuation(problem, solver, settings, stability=monitor)
    elif settings.method == "steps":
        stepper = TemperatureStepper(problem, solver, settings, stability=monitor)
    else:
        stepper = AutoContinuation(problem, solver, settings, stability=monitor)
    result = Result(scene=scene, status="running", message="", dofs=problem.num_dofs(), wall_time_s=0.0, steps=[],
                    discretisation=disc.describe(), problem=problem)
    logger.info("%s: %d DOFs on %d rank(s), %s", scene.name, result.dofs, comm.size, disc.describe())
    result.warnings = scene_warnings(scene)
    for warning in result.warnings:
        logger.warning("warning: %s", warning)

    if scene.dynamics is not None:
        progress = Progress(0.0, scene.dynamics.end_time, tick, clock=True)
    else:
        progress = Progress(scene.temperature.start, scene.temperature.end, tick)

    def on_step(outcome: StepOutcome | None) -> None:
        index = len(result.steps)
        if outcome is not None:
            progress.report(index, outcome)
        shape = centerline.shape(problem.u)
        result.shape = shape
        if keep_shapes:
            result.shapes.append(shape)
        result.steps.append(_record(index, outcome, problem, shape, markers))
        if monitor is not None and outcome is not None:
            result.steps[-1]["negative_eigenvalues"] = monitor.negative
            result.stability = monitor.describe()
        if result.self_intersection is None and centerline_self_contact(shape, centerline.thickness):
            result.self_intersection = problem.temperature
            logger.warning("the film passes through itself at T = %.4g °C: the model has no self-contact, so "
                           "the shape beyond this point is not physical", problem.temperature)
        result.wall_time_s = earlier + time.perf_counter() - tick
        checkpointed = scene.dynamics is not None and outcome is not None and index % scene.output.checkpoint_every == 0
        if writer is not None:
            writer.write_history(result.steps[-1])
            if index % scene.output.every == 0 or outcome is None:
                writer.write_centerline(index, problem.temperature, centerline.s, shape.position)
                writer.write_fields(problem.temperature, _frame_label(problem))
            result.message = f"running: reached {_where(problem)}"
            writer.write_summary(result.summary())
            if checkpointed:
                checkpoint.write(Path(out), comm, stepper.state(), result.steps, index, scene, result.wall_time_s)
        if checkpointed:
            # A run resumed from here starts on a new preconditioner: so does this one, and the two take the
            # same Newton path (with or without a results directory).
            solver.refresh_preconditioner()

    if restart is None:
        on_step(None)  # the flat reference state, step 0
    else:
        stepper.restore(restart[0])
        result.steps = restart[1]
        result.resumed = {"step": len(result.steps) - 1, "time": stepper.time,
                          "wall_time_s": restart[0]["wall_time_s"]}
        result.shape = centerline.shape(problem.u)
        logger.info("resuming from step %d, t = %.6g s", len(result.steps) - 1, stepper.time)
    try:
        if monitor is not None:
            monitor.start()
        if scene.dynamics is not None:
            if restart is None:
                stepper.initial_acceleration()  # loads on from the first instant; the film starts at rest
                if writer is not None:
                    checkpoint.write(Path(out), comm, stepper.state(), result.steps, 0, scene,
                                     time.perf_counter() - tick)
            outcome = stepper.run(on_step)
        else:
            outcome = LoadRamp(problem, solver, settings).run(on_step)  # gravity, a temperature field
            if outcome.completed and not scene.temperature.is_field:
                outcome = stepper.run(scene.temperature.end, on_step)
        result.status = "completed" if outcome.completed else "failed"
        result.message = outcome.message
    except KeyboardInterrupt:
        result.status, result.message = "failed", "interrupted"
        raise
    except Exception as error:
        result.status, result.message = "failed", f"stopped by an error: {error}"
        raise
    finally:
        result.wall_time_s = earlier + time.perf_counter() - tick
        result.time_split = solver.time_split()
        _penetration_warning(result)
        if problem.inertia is not None and len(result.steps) > 1:
            _energy_warning(result)
            _step_error_warning(result, stepper)
        try:  # never in the way of the run's own outcome (or of Ctrl-C)
            result.motion = describe_motion(scene, result.steps, finished=result.status == "completed")
        except Exception as error:  # noqa: BLE001
            logger.warning("could not classify the motion: %s", error)
        if surface is not None and len(result.steps) > 1:
            result.steps[-1]["shape_fit"] = _shape_fit(surface, problem)
        if monitor is not None:
            result.stability = monitor.describe()
            result.time_split["stability_s"] = problem.comm.allreduce(monitor.seconds, op=MPI.MAX)
        if writer is not None:
            last = result.steps[-1]["step"] if result.steps else -1
            if last % scene.output.every != 0 and result.shape is not None:
                writer.write_centerline(last, problem.temperature, centerline.s, result.shape.position)
                writer.write_fields(problem.temperature, _frame_label(problem))
            try:
                writer.write_summary(result.summary())
                writer.close()
            finally:
                if monitor is not None:
                    monitor.destroy()
                    monitor = None
        if monitor is not None:
            monitor.destroy()
        solver.destroy()
    if out is not None and scene.output.pictures and scene.output.vtk:
        _pictures(Path(out), scene, comm)
    return result


WEIGHT_TOLERANCE = 1e-7  # Newton's absolute tolerance under gravity, per weight of the film


def _force_scaled(problem: FilmProblem, petsc_options: dict | None) -> dict:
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


def _frame_label(problem: FilmProblem) -> float:
    """Frames of a dynamic run go by time (s), of a quasi-static one by temperature (°C)."""
    return problem.time if problem.inertia is not None else problem.temperature


def _where(problem: FilmProblem) -> str:
    if problem.inertia is not None:
        return f"t = {problem.time:.6g} s"
    return f"T = {problem.temperature:.6g} °C"


PENETRATION_BOUND = 0.01  # of the local thickness, at rest


def _penetration_warning(result: Result) -> None:
    """Say so when the penalty let the film sink into the plate beyond its bound."""
    worst = max((r.get("penetration_ratio", 0.0) for r in result.steps), default=0.0)
    if worst > PENETRATION_BOUND:
        # Measured on the hot-plate films: on Gauss points the deepest nodes are corners a film stands on (the
        # turned-over triangle's apex tip 1.1 h down); on Lobatto's, a contact line narrower than a cell.
        if result.scene.contact.points == "gauss":
            remedy = ("the contact holds at the facets' interior points, so a corner the film stands on goes "
                      "through: contact.points = 'lobatto' holds the corners too; a higher fidelity or a stiffer "
                      "contact.penalty are the other things to try")
        else:
            remedy = ("a contact patch or line narrower than a cell is under-resolved: a higher fidelity (or "
                      "model.size) or a stiffer contact.penalty are the things to try")
        message = (f"the film penetrates the plate by up to {worst:.3g} of its thickness (bound "
                   f"{PENETRATION_BOUND:g}): {remedy}")
        result.warnings.append(message)
        logger.warning("warning: %s", message)


def _energy_warning(result: Result) -> None:
    growth = energy_growth(result.steps)
    result.dynamics = {"energy_growth": growth}
    if growth > ENERGY_GROWTH_BOUND:
        message = (f"the total energy grew by {growth:.3g} of the run's largest energy while the temperature held "
                   f"still (bound {ENERGY_GROWTH_BOUND:g}): take dynamics.rho_infinity = 1 or smaller steps")
        result.warnings.append(message)
        logger.warning("warning: %s", message)


def _step_error_warning(result: Result, stepper: TimeStepper) -> None:
    record = stepper.error_record()
    result.dynamics.update(record)
    if (not record["adaptive_steps"] and stepper.error_counts
            and record["largest_step_error_mm"] > record["step_error_tolerance_mm"]):
        message = (f"the fixed time steps left a local error estimate of up to {record['largest_step_error_mm']:.3g} "
                   f"mm, above dynamics.step_error × √area = {record['step_error_tolerance_mm']:.3g} mm: the motion is "
                   "not resolved in time; take smaller steps, or let them adapt (dynamics.max_step > time_step)")
        result.warnings.append(message)
        logger.warning("warning: %s", message)


def _shape_fit(surface: MidSurface, problem: FilmProblem) -> dict:
    """``final.shape_fit``; a fit that fails costs the run nothing but says why."""
    try:
        return describe_shape(surface, problem.u)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as error:
        logger.warning("no shape fit: %s", error)
        return {"kind": None, "message": str(error)}


class Progress:
    """One line per converged step: step, temperature (or time), Newton iterations, arc length, elapsed and
    an estimate of the time left (from the share of the temperature range, or of the time, covered so far)."""

    def __init__(self, start: float, end: float, tick: float, clock: bool = False):
        self.start, self.end, self.tick, self.clock = start, end, tick, clock
        self.covered = 0.0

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


def _pictures(out: Path, scene: Scene, comm: MPI.Comm) -> None:
    """The scene's pictures, drawn by rank 0 from the written frames; a failure costs no results."""
    if comm.rank == 0:
        from ..post.pictures import render

        try:
            render(out, wanted=list(scene.output.pictures), field=scene.output.picture_field)
        except Exception as error:  # the solve's results are safe on disk; say why there is no picture
            logger.warning("no pictures: %s: %s", type(error).__name__, error)
    comm.barrier()
