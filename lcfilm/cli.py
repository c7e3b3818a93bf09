"""The ``lcfilm`` command: run, check, sweep, validate, render, plot, classify.

Exit codes (``main``): 0 done, 1 a solve or validation that failed or was stopped, 2 bad input, 3 an
internal error (its traceback in a log). Every rank exits with the same code; only rank 0 prints; no
traceback on the terminal unless ``--debug``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import sys
import traceback
from dataclasses import replace
from pathlib import Path

from mpi4py import MPI

from ._version import __version__
from .log import configure_logging
from .scene import FIDELITIES, PICTURE_FIELDS, Scene, SceneError, describe

logger = logging.getLogger("lcfilm")


def say(text: str, stream=None) -> None:
    if MPI.COMM_WORLD.rank == 0:
        print(text, file=stream or sys.stdout, flush=True)


def _petsc_options(pairs: list[str]) -> dict:
    options = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise SceneError("--petsc-option", f"expected KEY=VALUE, got {pair!r}")
        options[key.lstrip("-")] = value
    return options


def _load(path: str, fidelity: str | None, overrides: list | None = None) -> Scene:
    return Scene.from_toml(path, overrides=overrides, fidelity=fidelity)


def _overrides(texts: list[str] | None, option: str = "--set") -> list[tuple[str, object]]:
    """``--set KEY=VALUE`` options as (key, value) pairs; a malformed one is bad input naming ``option``."""
    from .scene.overrides import parse_assignment

    return [parse_assignment(text, option) for text in texts or []]


def _run_scene(args, overrides: list) -> Scene:
    """The scene ``lcfilm run`` solves: the file, its overrides, ``--fidelity``, ``--pictures``."""
    scene = _load(args.scene, args.fidelity, overrides)
    if args.pictures and not scene.output.pictures:
        scene = replace(scene, output=replace(scene.output, pictures=("last",)))
    return scene


def cmd_run(args) -> int:
    from .parallel import on_rank_zero
    from .run import directory
    from .run import resume as resuming
    from .run.checkpoint import scene_fingerprint
    from .run.solve import solve
    from .solvers.newton import check_petsc_options

    resume = args.resume is not None
    given = _overrides(args.set)  # a malformed --set is refused before any file is read
    recorded: list[str] = []
    if resume:
        out = Path(args.resume)
        made = resuming.read_record(out, args.scene)
        args.scene, args.fidelity, args.petsc_option = made["scene"], made["fidelity"], made["petsc_options"]
        args.pictures = made["pictures"]
        recorded = made["overrides"]  # applied again, then the new --set after them
    elif args.scene is None:
        raise SceneError("scene", "expected a scene file (or --resume DIR)")
    earlier = _overrides(recorded, "--resume")
    scene = _run_scene(args, earlier + given)
    options = _petsc_options(args.petsc_option)
    check_petsc_options(options)
    if resume:
        if scene.dynamics is None:
            raise SceneError("--resume", f"{out} holds a quasi-static run, which keeps no checkpoints: run it again "
                             "(it starts from the flat film)")
        if given:
            resuming.refuse_scene_changes(out, made.get("fingerprint"), lambda pairs: _run_scene(args, pairs),
                                          earlier, given, args.set)
        done = resuming.finished_at(out, scene)
        if done is not None:
            say(f"{scene.name}: nothing left to do: {out} completed at t = {done:.6g} s = dynamics.end_time "
                "(raise dynamics.end_time to extend it)")
            return 0
    else:
        out = Path(args.out) if args.out else Path("results") / scene.name
        on_rank_zero(lambda: directory.check_out(out, scene_fingerprint(scene), scene.name, args.overwrite,
                                                  args.scene))
    args.log_directory = out
    overrides = list(recorded) + list(args.set or [])  # in order: a later one wins
    if resume:  # the record of the run it goes on with, its overrides now with the new --set
        record = {**made, "overrides": overrides}
    else:
        record = resuming.new_record(args.scene, scene, args.fidelity, args.petsc_option, args.pictures, overrides)
    result = solve(scene, out=out, petsc_options=options, resume=resume, run_record=record)
    final = result.final or {}
    say(f"{scene.name}: {result.status}: {result.message}")
    at = f"t = {final.get('time', 0.0):.6g} s, " if scene.dynamics is not None else ""
    say(f"  DOFs {result.dofs}, {len(result.steps) - 1} steps, {result.wall_time_s:.1f} s on {MPI.COMM_WORLD.size} "
        f"rank(s); final {at}T = {final.get('temperature', float('nan')):.6g} °C, turns {final.get('turns', 0.0):.6g}")
    if result.resumed is not None and result.resumed["wall_time_s"] is not None:
        say(f"  resumed from step {result.resumed['step']} (t = {result.resumed['time']:.6g} s); "
            f"{result.resumed['wall_time_s']:.1f} s of the time above were spent before it")
    if result.motion is not None:
        from .post.motion import headline

        m = result.motion
        say(f"  motion: {m['classification']} ({m['reason']}); " + headline(m))
    say(f"  results in {out}")
    if result.status == "interrupted":
        how = (f"continue with `lcfilm run --resume {out}`" if scene.dynamics is not None else
               "a quasi-static run starts again from the flat film: run it again to finish")
        say(f"lcfilm: {scene.name}: {result.message}; the converged steps are in {out}: {how}", sys.stderr)
    return 0 if result.completed else 1


def _results(path: str, needs: str = "summary.json") -> Path:
    """A results directory given on the command line: it must hold ``needs``."""
    results = Path(path)
    if not results.is_dir():
        raise SceneError("results", f"{results} is not a directory: expected a results directory of lcfilm run")
    if not (results / needs).exists():
        raise SceneError("results", f"{results} holds no {needs}: not a results directory of lcfilm run")
    return results


def cmd_render(args) -> int:
    from .parallel import on_rank_zero
    from .post.pictures import render

    results = _results(args.results, "film.pvd")
    width, _, height = args.size.partition("x")
    paths = on_rank_zero(lambda: render(results, wanted=args.at or ["last"], field=args.field,
                                        animate=args.animate, size=(int(width), int(height)),
                                        every=args.every))
    for path in paths or []:
        say(f"  wrote {path}")
    return 0


def cmd_plot(args) -> int:
    from .parallel import on_rank_zero
    from .post.plots import plot

    results = _results(args.results)
    for path in on_rank_zero(lambda: plot(results)) or []:
        say(f"  wrote {path}")
    return 0


def cmd_classify(args) -> int:
    """The motion of a dynamic run on a plate, from its recorded steps (``post.records``): a finished run's
    (what its summary says), or one still running, stopped or killed, as far as it got (no final state then). The
    thresholds come from the scene file run.json names, read as it is now (a warning if it changed); a
    directory that ``lcfilm.solve(scene, out=DIR)`` wrote has no run.json, and its summary's
    ``motion_inputs`` (the thresholds the run was classified with) serve instead."""
    from .post.motion import classify_steps, describe_motion, headline
    from .post.records import read_steps
    from .run.directory import RUN_FILE, read_json

    results = _results(args.results)
    summary = read_json(results / "summary.json", "results")
    steps = read_steps(results, summary)
    finished = summary.get("status") == "completed"
    if (results / RUN_FILE).exists():
        made = read_json(results / RUN_FILE, "results")
        scene = _load(made["scene"], made["fidelity"], made.get("overrides"))
        from .run.checkpoint import recorded_fingerprint, scene_fingerprint

        recorded = recorded_fingerprint(results)  # the run's scene, as its checkpoint holds it
        if recorded is not None and recorded != scene_fingerprint(scene):
            say(f"lcfilm: warning: the scene differs from the run's ({made['scene']} changed, or an older lcfilm "
                "ran it): classified with its present settings", sys.stderr)
        motion = describe_motion(scene, steps, finished=finished)
    elif "motion_inputs" in summary:
        motion = classify_steps(summary["motion_inputs"], steps, finished=finished)
    else:
        raise SceneError("results", f"{results} holds no {RUN_FILE}, and its summary.json no motion_inputs (an "
                         "older lcfilm wrote it): nothing to take the thresholds from")
    if motion is None:
        raise SceneError("results", f"{results}: not a dynamic run on a plate with two recorded states, nothing "
                         "to classify")
    if args.json:
        say(json.dumps(motion, indent=1))
        return 0
    speed = motion["forward_tip_speed_mm_s"]
    status = summary.get("status")
    if status == "running":
        status = "still running, or killed"  # the summary of its start or a checkpoint, not the run's last word
    say(f"{summary.get('name', results.name)} ({status}, t = {steps[-1]['time']:.4g} s, "
        f"{len(steps) - 1} steps): {motion['classification']} ({motion['reason']})")
    say(f"  {headline(motion)}; " + ("" if "travel_mm" in motion else "forward tip speed "
        + ("—" if speed is None else f"{speed:.3g} mm/s; ")) + "swings (mm) "
        + " ".join(f"{w:+.2f}" for w in motion["swings_mm"]))
    pressure = motion.get("contact_center_range_mm")
    if pressure is not None:
        say(f"  centre of pressure after the curl-up: x {pressure[0][0]:.3g}–{pressure[0][1]:.3g} mm, "
            f"y {pressure[1][0]:.3g}–{pressure[1][1]:.3g} mm (reference plane)")
    return 0


def _picture_item(text: str):
    if text in ("first", "last", "all"):
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a temperature or first/last/all, got {text!r}") from None


def _positive_int(text: str) -> int:
    if not (text.isdigit() and int(text) >= 1):
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return int(text)


def _size(text: str) -> str:
    width, sep, height = text.partition("x")
    if not (sep and width.isdigit() and height.isdigit() and int(width) >= 64 and int(height) >= 64):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels (at least 64x64), got {text!r}")
    return text


def cmd_check(args) -> int:
    from .fem.terms import term_names
    from .plan import fidelity
    from .plan.checks import scene_warnings
    from .plan.models import choose

    scene = _load(args.scene, args.fidelity, _overrides(args.set))
    disc = fidelity.resolve(scene)
    if args.set:
        say(f"overrides: {', '.join(args.set)}")
    say(describe(scene))
    say(f"model: {disc.model} ({disc.model_reason})")
    for check in choose(scene).checks:
        say(f"  {check.model}: " + ("allowed" if check.allowed else "not allowed: " + "; ".join(check.failed)))
    resolution = disc.resolution
    say(f"resolution: {resolution['case']} ({resolution['reason']})")
    say(f"  natural curvature along x {resolution['along_x']:.4g} /mm, along y {resolution['along_y']:.4g} /mm, "
        f"largest principal {resolution['principal']:.4g} /mm, metric-driven {resolution['metric']:.4g} /mm")
    say(f"  through the thickness: {resolution['through_thickness']}")
    say("resolved model:")
    for key, value in disc.describe().items():
        if key != "resolution":
            say(f"  {key} = {value}")
    say(f"  displacement DOFs ≈ {fidelity.dofs_estimate(scene, disc)}")
    say(f"physics terms: {', '.join(term_names(scene))}")
    for warning in scene_warnings(scene):
        say(f"warning: {warning}")
    return 0


def cmd_validate(args) -> int:
    from .validation import cases
    from .validation.suite import run_validation

    known = [case.name for case in cases()]
    for name in args.case or []:
        if name not in known:
            raise SceneError("--case", f"unknown case {name!r}; expected one of: {', '.join(known)}")
    ok = run_validation(fidelity=args.fidelity or "balanced", wanted=args.case, printer=say)
    return 0 if ok else 1


def cmd_sweep(args) -> int:
    """A scene over the Cartesian product of ``--vary`` values, each run a serial ``lcfilm run`` process; exit
    0 when every run completed, 1 when one did not, 2 on bad input (before any run)."""
    from .run import sweep as sweeps

    if MPI.COMM_WORLD.size > 1:
        raise SceneError("--jobs", "lcfilm sweep starts its runs as processes of its own (--jobs at once): start "
                         "it without mpirun")
    existing = args.resume or args.collect
    if args.resume and args.collect:
        raise SceneError("--collect", "expected --resume DIR or --collect DIR, not both")
    if existing:
        flag = "--resume" if args.resume else "--collect"
        extra = [name for name, value in (("a scene", args.scene), ("--vary", args.vary), ("--set", args.set),
                                          ("--fidelity", args.fidelity), ("--out", args.out),
                                          ("--jobs-file", args.jobs_file)) if value]
        if extra:
            raise SceneError(flag, f"{flag} DIR takes the sweep from DIR/{sweeps.SWEEP_FILE}: expected no "
                             f"{', '.join(extra)}")
        plan = sweeps.load_plan(existing, flag)
        if args.collect:
            rows = sweeps.collect(plan, printer=say)
            return 0 if all(r["status"] == "completed" for r in rows) else 1
        rows = sweeps.run_plan(plan, jobs=args.jobs, resume=True, printer=say)
    else:
        if args.scene is None:
            raise SceneError("scene", "expected a scene file (or --resume DIR, --collect DIR)")
        if not args.vary:
            raise SceneError("--vary", "expected at least one --vary KEY=V1,V2,...")
        if not args.out:
            raise SceneError("--out", "expected the sweep's directory (--out DIR)")
        vary = [sweeps.parse_vary(text) for text in args.vary]
        plan = sweeps.make_plan(args.scene, vary, _overrides(args.set), args.fidelity, args.out)
        if args.jobs_file:
            path = sweeps.write_jobs(plan, args.jobs_file)
            say(f"{len(plan.rows)} command(s) in {path}, one per row; then `lcfilm sweep --collect {plan.out}`")
            return 0
        rows = sweeps.run_plan(plan, jobs=args.jobs, printer=say)
    say(f"  {sum(r['status'] == 'completed' for r in rows)} of {len(rows)} run(s) completed; "
        f"{Path(plan.out) / sweeps.CSV_FILE}")
    return 0 if all(r["status"] == "completed" for r in rows) else 1


def _global_flags(parser: argparse.ArgumentParser, default) -> None:
    parser.add_argument("--debug", action="store_true", default=default, help="show tracebacks")
    parser.add_argument("--quiet", action="store_true", default=default, help="only warnings and the final lines")
    parser.add_argument("--verbose", action="store_true", default=default, help="debug logging")


class _Parser(argparse.ArgumentParser):
    """argparse, printing (help, usage, its errors) on rank 0 only."""

    def _print_message(self, message, file=None):
        if MPI.COMM_WORLD.rank == 0:
            super()._print_message(message, file)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="lcfilm", description="Shape changes of heated liquid-crystal polymer "
                                     "films (FEniCSx).")
    parser.add_argument("--version", action="version", version=f"lcfilm {__version__}")
    _global_flags(parser, False)
    # Also before the subcommand (run, check, validate take it), where it is easily put.
    parser.add_argument("--fidelity", choices=FIDELITIES, default=None, help="override [model] fidelity (run, "
                        "check, validate)")
    # The same flags after the subcommand: a subparser's defaults would overwrite what was given before it,
    # so there they default to "not given" (SUPPRESS) and leave the main parser's value alone.
    flags = argparse.ArgumentParser(add_help=False)
    _global_flags(flags, argparse.SUPPRESS)
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name: str, help: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, parents=[flags], help=help)

    run = command("run", "solve a scene and write its results directory")
    run.add_argument("scene", nargs="?", help="scene file (TOML)")
    run.add_argument("--out", help="results directory (default: results/NAME)")
    run.add_argument("--fidelity", choices=FIDELITIES, default=argparse.SUPPRESS, help="override [model] fidelity")
    run.add_argument("--petsc-option", action="append", metavar="KEY=VALUE",
                     help="PETSc option for the solver, e.g. snes_linesearch_type=bt (repeatable)")
    run.add_argument("--pictures", action="store_true",
                     help="write PNGs of the deformed film ([output] pictures, or the last step)")
    run.add_argument("--overwrite", action="store_true",
                     help="replace the results of another scene that --out holds (and its checkpoints)")
    run.add_argument("--resume", metavar="DIR",
                     help="continue the dynamic run in DIR from its last checkpoint (same ranks, same scene)")
    run.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="override a scene key, e.g. temperature.plate=80 (a TOML value; repeatable; with "
                     "--resume: added to the run's own, e.g. a later dynamics.end_time)")
    run.set_defaults(func=cmd_run)

    render = command("render", "pictures of a finished run's deformed film (pyvista, off-screen)")
    render.add_argument("results", help="results directory")
    render.add_argument("--at", action="append", type=_picture_item, metavar="T|first|last|all",
                        help="temperature of a frame to draw (the nearest written one; repeatable; default last)")
    render.add_argument("--field", choices=list(PICTURE_FIELDS), default="curvature",
                        help="colour by (default curvature)")
    render.add_argument("--animate", action="store_true", help="also an MP4 (ffmpeg) or GIF of the frames")
    render.add_argument("--every", type=_positive_int, default=1, metavar="N",
                        help="--animate: every N-th frame (and the last)")
    render.add_argument("--size", type=_size, default="1200x900", help="WIDTHxHEIGHT in pixels")
    render.set_defaults(func=cmd_render)

    plot = command("plot", "plots of turns, mean curvature and tip position from summary.json; of "
                          "the tip, markers, energies and contact force against time from history.csv")
    plot.add_argument("results", help="results directory")
    plot.set_defaults(func=cmd_plot)

    classify = command("classify", "the motion of a dynamic run on a plate (rocking, toppled, ...) from "
                              "its recorded steps: finished, still running, or stopped")
    classify.add_argument("results", help="results directory")
    classify.add_argument("--json", action="store_true", help="the whole classification as JSON")
    classify.set_defaults(func=cmd_classify)

    check = command("check", "validate a scene; print it resolved and the model size")
    check.add_argument("scene")
    check.add_argument("--fidelity", choices=FIDELITIES, default=argparse.SUPPRESS, help="override [model] fidelity")
    check.add_argument("--set", action="append", metavar="KEY=VALUE",
                       help="override a scene key, e.g. temperature.plate=80 (a TOML value; repeatable)")
    check.set_defaults(func=cmd_check)

    sweep = command("sweep", "run a scene over every combination of --vary values, in parallel processes")
    sweep.add_argument("scene", nargs="?", help="scene file (TOML)")
    sweep.add_argument("--vary", action="append", metavar="KEY=V1,V2,...",
                       help="a key and its values (TOML values, split at top-level commas; repeatable: every "
                       "combination is run)")
    sweep.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scene key in every run")
    sweep.add_argument("--jobs", type=int, default=1, help="runs at once (default 1), each a serial process")
    sweep.add_argument("--out", metavar="DIR", help="the sweep's directory: sweep.csv, sweep.png, a folder per run")
    sweep.add_argument("--fidelity", choices=FIDELITIES, default=argparse.SUPPRESS,
                       help="override [model] fidelity in every run")
    sweep.add_argument("--resume", metavar="DIR", help="go on with the sweep in DIR: runs that completed are kept")
    sweep.add_argument("--jobs-file", metavar="FILE",
                       help="write one lcfilm run command per row to FILE (for a job array) instead of running")
    sweep.add_argument("--collect", metavar="DIR", help="sweep.csv and sweep.png of DIR from its run directories")
    sweep.set_defaults(func=cmd_sweep)

    validate = command("validate", "run the analytical validation cases")
    validate.add_argument("--fidelity", choices=FIDELITIES, default=argparse.SUPPRESS,
                          help="the cases' fidelity (default balanced)")
    validate.add_argument("--case", action="append", help="run only this case (repeatable)")
    validate.set_defaults(func=cmd_validate)
    return parser


EXIT_DONE, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3


def main(argv: list[str] | None = None) -> int:
    """Exit codes: 0 done; 1 the solve failed or was interrupted (the results up to the last converged step
    kept); 2 bad input (one line: what was wrong and what was expected); 3 an internal error (a line and the
    path of a log holding the traceback). Every rank exits with the same code; rank 0 prints the line."""
    from .parallel import ExitAgreement
    from .run.stop import stop_on_signals
    from .solvers.timestepper import CheckpointError

    agreement = ExitAgreement()  # collective: before anything can fail on one rank only
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as stop:  # --help, --version, or argparse's own message on a bad command line
        return int(stop.code or 0)
    configure_logging(args.verbose, args.quiet)
    if args.fidelity is not None and args.command not in ("run", "check", "validate", "sweep"):
        say(f"lcfilm: invalid input: --fidelity: {args.command} takes no fidelity (run, check, validate and sweep "
            "do)", sys.stderr)
        return EXIT_BAD_INPUT
    code, line, trace = EXIT_DONE, None, None
    try:
        # A run stops at its next converged step on SIGTERM or Ctrl-C; the other commands stop at once.
        with stop_on_signals() if args.command == "run" else contextlib.nullcontext():
            code = args.func(args)
    except (SceneError, CheckpointError) as error:
        code, line, trace = EXIT_BAD_INPUT, f"lcfilm: {_kind(error)}: {error}", traceback.format_exc()
    except KeyboardInterrupt:
        code, trace = EXIT_FAILED, traceback.format_exc()
        line = ("lcfilm: interrupted (a run's results directory keeps its converged steps; a dynamic run continues "
                "from its last checkpoint with `lcfilm run --resume DIR`)")
    except Exception as error:  # noqa: BLE001 - the one place that turns any error into an exit code
        code, trace = EXIT_INTERNAL, traceback.format_exc()
        log = _error_log(trace, getattr(args, "log_directory", None))
        line = f"lcfilm: internal error: {type(error).__name__}: {error} (traceback in {log})"
    if trace is not None and args.debug:
        print(trace, file=sys.stderr, flush=True)
    code, line = agreement.agree(code, line)
    if line:
        say(line, sys.stderr)
    agreement.leave(code)
    return code


def _kind(error: Exception) -> str:
    path = getattr(error, "path", "")
    return "invalid input" if not isinstance(error, SceneError) or path.startswith("-") or path == "results" \
        else "invalid scene"


def _error_log(trace: str, directory: Path | None) -> Path:
    """The traceback of an internal error, in the results directory when there is one (else a temporary file)."""
    import os
    import tempfile

    rank = f"-rank{MPI.COMM_WORLD.rank}" if MPI.COMM_WORLD.size > 1 else ""
    try:
        if directory is not None and Path(directory).is_dir():
            path = Path(directory) / f"lcfilm-error{rank}.log"
            path.write_text(trace)
            return path
    except OSError:
        pass
    fd, name = tempfile.mkstemp(prefix=f"lcfilm-error{rank}-", suffix=".log")
    with os.fdopen(fd, "w") as handle:
        handle.write(trace)
    return Path(name)


if __name__ == "__main__":
    sys.exit(main())
