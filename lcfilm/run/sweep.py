"""Sweeps: one scene run over the Cartesian product of values of some of its keys (``lcfilm sweep``).

Every combination is validated before the first run starts (its scene built with its overrides and
resolved to a discretisation, its results directory checked), so a bad value costs no run. Each run is a
serial ``lcfilm run`` in a process of its own (``--jobs`` of them at once): a run that fails or crashes
takes only its own row with it, and MPI, which ``lcfilm.cli`` initialises at import, is initialised afresh
in every run. The sweep's directory holds:

- ``sweep.json``: the sweep (scene, varied keys and values, fixed overrides, fidelity, rows → directories),
  what ``--resume``, ``--collect`` and ``--jobs-file`` work from;
- ``NNN_key=value_.../``: each run's results directory; ``logs/NNN_....log``: its terminal output;
- ``sweep.csv`` (rewritten atomically after every finished run) and ``sweep.png``.
"""

from __future__ import annotations

import contextlib
import csv
import io
import itertools
import json
import logging
import os
import re
import shlex
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..post.plots import sweep_picture
from ..scene import FIDELITIES, Scene, SceneError
from ..scene.errors import require
from ..scene.overrides import normalise_key, override_pairs, parse_value, to_literal, to_text
from .directory import check_out

logger = logging.getLogger(__name__)

SWEEP_FILE = "sweep.json"
CSV_FILE = "sweep.csv"
PLOT_FILE = "sweep.png"
LOGS = "logs"
# sweep.csv after the varied keys: the run's outcome, its motion on a plate (empty without one), its cost,
# its final turns, other headlines of a ring's motion, and its directory (relative to the sweep's).
COLUMNS = ("status", "message", "motion", "cycles", "forward_tip_speed_mm_s", "lift_max_mm", "wall_s", "turns",
           "travel_mm", "reversals", "directory")
MOTION_COLUMNS = ("cycles", "forward_tip_speed_mm_s", "lift_max_mm", "travel_mm", "reversals")
# What a run's process must not inherit: a launcher's (or an MPI singleton's) job description, which would
# make the run join the sweep's job instead of starting its own.
LAUNCHER_PREFIXES = ("PMIX_", "PMI_", "OMPI_COMM_WORLD_", "OMPI_MCA_orte_", "OMPI_MCA_ess", "OMPI_MCA_pmix",
                     "OMPI_APP_CTX", "OMPI_UNIVERSE", "OMPI_FIRST_RANKS", "OMPI_NUM_APP_CTX", "ORTE_", "HYDRA_",
                     "I_MPI_HYDRA", "MPI_LOCALRANKID", "MPI_LOCALNRANKS")
FRESH_S = 2.0  # a summary.json older than its run's start by more than this is a previous run's

Printer = Callable[[str], None]


# --------------------------------------------------------------------------- what a sweep is


@dataclass(frozen=True)
class Row:
    """One combination: its number (from 1), the varied keys' values and its results directory's name."""

    index: int
    values: tuple[tuple[str, Any], ...]
    directory: str

    def __post_init__(self):
        require(isinstance(self.index, int) and self.index >= 1, "rows", f"expected an index >= 1, got {self.index!r}")
        require(bool(self.directory) and "/" not in self.directory and self.directory not in (".", ".."),
                "rows", f"expected a directory name, got {self.directory!r}")

    @property
    def label(self) -> str:
        return " ".join(f"{key}={to_text(value)}" for key, value in self.values)


@dataclass(frozen=True)
class SweepPlan:
    """A sweep: the scene file, the varied keys with their values (the first key varies slowest), the
    overrides every run shares, the fidelity and the sweep's directory."""

    scene: Path
    vary: tuple[tuple[str, tuple], ...]
    overrides: tuple[tuple[str, Any], ...] = ()
    fidelity: str | None = None
    out: Path = Path("sweep")

    def __post_init__(self):
        object.__setattr__(self, "scene", Path(self.scene).resolve())
        object.__setattr__(self, "out", Path(self.out))
        require(len(self.vary) > 0, "--vary", "expected at least one --vary KEY=V1,V2,...")
        keys = [key for key, _ in self.vary]
        for key, values in self.vary:
            require(len(values) > 0, "--vary", f"{key}: expected at least one value")
            require(keys.count(key) == 1, "--vary", f"{key} is varied twice: expected each key once")
        for key, _ in self.overrides:
            require(key not in keys, "--set", f"{key} is also varied (--vary): expected it in one of them")
        require(self.fidelity is None or self.fidelity in FIDELITIES, "--fidelity",
                f"expected one of {', '.join(FIDELITIES)}, got {self.fidelity!r}")

    @property
    def keys(self) -> list[str]:
        return [key for key, _ in self.vary]

    @property
    def rows(self) -> tuple[Row, ...]:
        combinations = list(itertools.product(*(values for _, values in self.vary)))
        width = max(3, len(str(len(combinations))))
        rows = []
        for number, combination in enumerate(combinations, start=1):
            values = tuple(zip(self.keys, combination))
            rows.append(Row(number, values, run_directory_name(number, values, width)))
        return tuple(rows)

    def run_overrides(self, row: Row) -> list[tuple[str, Any]]:
        """What a row's run is given: the shared overrides, then its own values."""
        return list(self.overrides) + list(row.values)

    def record(self) -> dict:
        """``sweep.json``."""
        return {"sweep": 1, "scene": str(self.scene), "fidelity": self.fidelity,
                "vary": {key: list(values) for key, values in self.vary},
                "overrides": [[key, value] for key, value in self.overrides],  # in order, repeats kept
                "rows": [{"index": row.index, "values": dict(row.values), "directory": row.directory}
                         for row in self.rows]}

    @classmethod
    def from_record(cls, data: dict, out: Path, option: str = "--resume") -> SweepPlan:
        try:
            plan = cls(scene=Path(data["scene"]), vary=tuple((k, tuple(v)) for k, v in data["vary"].items()),
                       overrides=tuple((key, value) for key, value in data.get("overrides", [])),
                       fidelity=data.get("fidelity"), out=out)
        except (KeyError, AttributeError, TypeError, ValueError) as error:
            raise SceneError(option, f"{out / SWEEP_FILE} is not a sweep record lcfilm wrote ({error})") from None
        if [r.get("directory") for r in data.get("rows", [])] != [r.directory for r in plan.rows]:
            raise SceneError(option, f"{out / SWEEP_FILE}: its rows do not match its varied values (edited, or "
                             "written by another lcfilm)")
        return plan


NAME_LENGTH = 200  # a directory name's longest (file systems allow 255 bytes)


def run_directory_name(index: int, values: Iterable[tuple[str, Any]], width: int = 3) -> str:
    """``NNN_key=value_key=value``, readable and safe on any file system (each value cut to 40 characters,
    the whole to ``NAME_LENGTH``; the number keeps names apart)."""
    parts = [f"{index:0{width}d}"]
    for key, value in values:
        text = re.sub(r"[^A-Za-z0-9.+-]+", "_", to_text(value)).strip("_")[:40]
        parts.append(f"{re.sub(r'[^A-Za-z0-9._-]+', '_', key)}={text}")
    return "_".join(parts)[:NAME_LENGTH]


def split_values(text: str, option: str = "--vary") -> list[str]:
    """``V1,V2,...`` split at the commas outside brackets, braces and quotes (``[0, 1],[2, 3]`` is two)."""
    items, depth, quote, current = [], 0, None, []
    for char in text:
        if quote:
            if char == quote and not (quote == '"' and current and current[-1] == "\\"):
                quote = None
        elif char in "\"'":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            items.append("".join(current))
            current = []
            continue
        current.append(char)
    require(quote is None and depth == 0, option, f"unbalanced brackets or quotes in {text!r}")
    items.append("".join(current))
    return items


def parse_vary(text: str, option: str = "--vary") -> tuple[str, list]:
    """``KEY=V1,V2,...`` as (key, values): each value a TOML literal or a plain string."""
    key, sep, values = text.partition("=")
    require(bool(sep) and bool(key.strip()), option, f"expected KEY=V1,V2,... (e.g. temperature.plate=65,70), "
            f"got {text!r}")
    key = normalise_key(key, option)
    items = split_values(values, option)
    require(any(item.strip() for item in items), option, f"{key}: expected at least one value, got {text!r}")
    require(all(item.strip() for item in items), option, f"{key}: an empty value in {values!r}")
    return key, [parse_value(item) for item in items]


def make_plan(scene: str | Path, vary: Mapping[str, Iterable] | Iterable[tuple[str, Iterable]],
              overrides=None, fidelity: str | None = None, out: str | Path = "sweep") -> SweepPlan:
    """A sweep from Python values (``vary={"temperature.plate": [65, 70]}``), not yet checked."""
    items = vary.items() if isinstance(vary, Mapping) else vary
    varied = []
    for key, values in items:
        require(not isinstance(values, (str, bytes)) and isinstance(values, Iterable), "--vary",
                f"{key}: expected a list of values, got {values!r}")
        varied.append((normalise_key(key, "--vary"), tuple(values)))
    return SweepPlan(scene=Path(scene), vary=tuple(varied), overrides=tuple(override_pairs(overrides, "--set")),
                     fidelity=fidelity, out=Path(out))


def load_plan(out: str | Path, option: str = "--resume") -> SweepPlan:
    """The sweep a directory holds (its ``sweep.json``); errors name ``option``."""
    out = Path(out)
    path = out / SWEEP_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SceneError(option, f"{out} holds no {SWEEP_FILE}: not a sweep directory of lcfilm sweep") from None
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise SceneError(option, f"{path} cannot be read ({error})") from None
    if not isinstance(data, dict):
        raise SceneError(option, f"{path} holds no JSON object: expected the file lcfilm sweep wrote")
    return SweepPlan.from_record(data, out, option)


# --------------------------------------------------------------------------- checks before any run


def row_scene(plan: SweepPlan, row: Row) -> Scene:
    """The scene a row's run solves, as ``lcfilm run`` builds it (``--fidelity`` over ``[model] fidelity``)."""
    return Scene.from_toml(plan.scene, overrides=plan.run_overrides(row), fidelity=plan.fidelity)


def check(plan: SweepPlan, resume: bool = False) -> None:
    """Every combination's scene, discretisation and results directory, and the sweep's directory: a
    SceneError naming the key and the combination, before any run starts or any file is written."""
    from ..plan import fidelity
    from .checkpoint import scene_fingerprint

    out = plan.out
    if out.exists() and not out.is_dir():
        raise SceneError("--out", f"{out} is a file: expected a directory for the sweep (or a new path)")
    held = out / SWEEP_FILE
    if held.exists():
        try:
            same = json.loads(held.read_text(encoding="utf-8")) == _json_round_trip(plan.record())
        except (OSError, UnicodeDecodeError, ValueError):
            same = False
        if not same:
            how = "" if resume else f"continue it with `lcfilm sweep --resume {out}`, or "
            raise SceneError("--out", f"{out} holds another sweep (another scene, keys, values, --set or "
                             f"--fidelity): {how}choose another --out")
    rows = plan.rows
    for row in rows:
        try:
            scene = row_scene(plan, row)
            fidelity.resolve(scene)
            check_out(out / row.directory, scene_fingerprint(scene), scene.name, False, str(plan.scene))
        except SceneError as error:
            raise SceneError(error.path, f"{error.message}; in combination {row.index} of {len(rows)} "
                             f"({row.label}): no run started") from None


def _json_round_trip(data: dict) -> dict:
    return json.loads(json.dumps(data, default=str))


# --------------------------------------------------------------------------- one run


def run_arguments(plan: SweepPlan, row: Row, resume: bool = False) -> list[str]:
    """A row's ``lcfilm run`` arguments (after ``run``): a fresh run, or the resumption of its stopped one."""
    folder = (plan.out / row.directory).resolve()
    if resume:
        return ["--resume", str(folder)]
    sets = [item for key, value in plan.run_overrides(row) for item in ("--set", f"{key}={to_literal(value)}")]
    fidelity = ["--fidelity", plan.fidelity] if plan.fidelity else []
    return [str(plan.scene), *sets, *fidelity, "--out", str(folder)]


def child_environment() -> dict:
    """The environment a run's process starts with: Python's copy of this process's (taken before MPI was
    initialised here, which adds its singleton's job to the C environment), without a launcher's job, with
    one thread per BLAS/OpenMP (the sweep's parallelism is its processes) unless set, and unbuffered output."""
    env = {key: value for key, value in os.environ.items() if not key.startswith(LAUNCHER_PREFIXES)}
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(name, "1")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def _stopped_dynamic(folder: Path) -> bool:
    """A run that a stop or a kill left with a checkpoint to go on from."""
    summary = read_summary(folder)
    return (folder / "run.json").exists() and (folder / "checkpoint" / "checkpoint.json").exists() \
        and summary is not None and summary.get("status") in ("interrupted", "running")


def read_summary(folder: Path) -> dict | None:
    try:
        data = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    return data if isinstance(data, dict) else None


SAID = "lcfilm sweep:"  # what the sweep adds to a run's log when the run said nothing of its end


def _last_error_line(log: str | Path) -> str:
    """The last line ``lcfilm`` (or the sweep) said of a run's end, in its log."""
    try:
        lines = Path(log).read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return ""
    for line in reversed(lines):
        for prefix in (SAID, "lcfilm:"):
            if line.startswith(prefix):
                return line[len(prefix):].strip()
    return ""


def _exit_text(code: int) -> str:
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def row_record(plan: SweepPlan, row: Row, code: int | None = None, since: float | None = None) -> dict:
    """A row of sweep.csv (Python values; None for an empty cell), from the run's results directory and its
    log. ``code``: the exit code of the run just made (None: collected); ``since``: when it started (a
    summary.json from before is a previous run's)."""
    folder, log = plan.out / row.directory, plan.out / LOGS / f"{row.directory}.log"
    record = _pending(row)
    summary = read_summary(folder)
    if summary is not None and since is not None and code != 0:
        try:
            if (folder / "summary.json").stat().st_mtime < since - FRESH_S:
                summary = None
        except OSError:
            summary = None
    if summary is None:
        if code is not None or log.exists():
            line = _last_error_line(log)
            record["status"] = "failed"
            record["message"] = line or (_exit_text(code) if code is not None else "no summary.json")
        return record
    record["status"] = str(summary.get("status", "failed"))
    if code not in (None, 0) and record["status"] in ("completed", "running"):  # it ended, and not well
        record["status"] = "failed"
    record["message"] = str(summary.get("message", ""))
    if code not in (None, 0, 1):  # bad input or an internal error after the summary was written
        record["message"] = _last_error_line(log) or record["message"]
    motion = summary.get("motion") or {}
    record["motion"] = motion.get("classification")
    for name in MOTION_COLUMNS:
        record[name] = motion.get(name)
    record["wall_s"] = summary.get("wall_time_s")
    record["turns"] = (summary.get("final") or {}).get("turns")
    return record


# --------------------------------------------------------------------------- the sweep's files


def csv_text(plan: SweepPlan, rows: list[dict]) -> str:
    """sweep.csv: the varied keys (as written after KEY=), then ``COLUMNS``."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([*plan.keys, *COLUMNS])
    for record in rows:
        writer.writerow([_cell(record[key], literal=True) for key in plan.keys]
                        + [_cell(record[name]) for name in COLUMNS])
    return buffer.getvalue()


def _cell(value: Any, literal: bool = False) -> str:
    if value is None:
        return ""
    if literal:
        return to_text(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}-", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_csv(plan: SweepPlan, rows: list[dict]) -> Path:
    path = plan.out / CSV_FILE
    _write_atomic(path, csv_text(plan, rows))
    return path


def write_record(plan: SweepPlan) -> None:
    plan.out.mkdir(parents=True, exist_ok=True)
    _write_atomic(plan.out / SWEEP_FILE, json.dumps(plan.record(), indent=1, default=str, ensure_ascii=False) + "\n")


def plot(plan: SweepPlan, rows: list[dict]) -> Path | None:
    """sweep.png: against the first varied key, the motion class and the forward tip speed of films on a
    plate, or the final turns of static runs; one line per combination of the other keys. None when no run
    completed (nothing to draw) or matplotlib fails (the CSV holds it all)."""
    done = [r for r in rows if r["status"] == "completed"]
    if not done:
        return None
    try:
        return sweep_picture(plan.keys, dict(plan.vary)[plan.keys[0]], rows, plan.scene.name, plan.out / PLOT_FILE)
    except Exception as error:  # noqa: BLE001 - a picture is worth no sweep: say why there is none
        logger.warning("no %s: %s: %s", PLOT_FILE, type(error).__name__, error)
        return None


def write_jobs(plan: SweepPlan, path: str | Path, command: str = "lcfilm") -> Path:
    """One ``lcfilm run`` command line per row, for a scheduler's job array (line N is row N); the sweep's
    record goes into its directory, for ``lcfilm sweep --collect``."""
    check(plan)
    write_record(plan)
    path = Path(path)
    lines = [shlex.join([command, "run", *run_arguments(plan, row)]) for row in plan.rows]
    try:
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    except OSError as error:
        raise SceneError("--jobs-file", f"cannot write {path}: {error.strerror or error}") from None
    return path


# --------------------------------------------------------------------------- running


class _Runs:
    """The running processes: a stop (SIGTERM, SIGINT) starts no more of them and asks those running to stop
    at their next converged step, as ``lcfilm run`` does on a signal (a second one stops them at once)."""

    def __init__(self, plan: SweepPlan):
        self.plan = plan
        self.lock = threading.Lock()
        self.processes: dict[int, subprocess.Popen] = {}
        self.stop: str | None = None
        self.env = child_environment()

    def signal(self, number, frame) -> None:
        self.stop = signal.Signals(number).name
        with self.lock:
            running = list(self.processes.values())
        for process in running:
            with contextlib.suppress(OSError):
                process.send_signal(signal.SIGTERM)

    @contextlib.contextmanager
    def handling_signals(self):
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        previous = {number: signal.signal(number, self.signal) for number in (signal.SIGTERM, signal.SIGINT)}
        try:
            yield
        finally:
            for number, handler in previous.items():
                signal.signal(number, handler)

    def one(self, row: Row) -> tuple[Row, int | None, float, float]:
        """(row, exit code or None when not started, start time, seconds)."""
        if self.stop:
            return row, None, 0.0, 0.0
        folder = self.plan.out / row.directory
        arguments = run_arguments(self.plan, row, resume=_stopped_dynamic(folder))
        command = [sys.executable, "-m", "lcfilm.cli", "run", *arguments]
        since, tick = time.time(), time.monotonic()
        with open(self.plan.out / LOGS / f"{row.directory}.log", "a" if arguments[0] == "--resume" else "w",
                  encoding="utf-8") as log:
            log.write("$ " + shlex.join(["lcfilm", "run", *arguments]) + "\n")
            log.flush()
            # A session of its own: a Ctrl-C on the terminal reaches the sweep, which passes one stop on.
            process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                       env=self.env, start_new_session=True)
            with self.lock:
                self.processes[row.index] = process
            if self.stop:
                with contextlib.suppress(OSError):
                    process.send_signal(signal.SIGTERM)
            code = process.wait()
            with self.lock:
                del self.processes[row.index]
            if code != 0 and not _last_error_line(log.name):  # killed, or died without a word: say so
                log.write(f"{SAID} {_exit_text(code)}\n")
        return row, code, since, time.monotonic() - tick


def run_plan(plan: SweepPlan, jobs: int = 1, resume: bool = False, printer: Printer | None = None) -> list[dict]:
    """Run a sweep (after ``check``): ``jobs`` runs at once; with ``resume``, the rows whose run completed are
    kept as they are. Returns the rows (``row_record``), as sweep.csv holds them."""
    say = printer or logger.info
    require(isinstance(jobs, int) and not isinstance(jobs, bool) and jobs >= 1, "--jobs",
            f"expected a whole number >= 1, got {jobs!r}")
    check(plan, resume=resume)
    write_record(plan)
    (plan.out / LOGS).mkdir(exist_ok=True)
    rows = plan.rows
    records = {}
    for row in rows:
        before = row_record(plan, row) if resume else None
        records[row.index] = before if before is not None and before["status"] == "completed" else _pending(row)
    todo = [row for row in rows if records[row.index]["status"] != "completed"]

    def ordered() -> list[dict]:
        return [records[row.index] for row in rows]

    write_csv(plan, ordered())
    kept = len(rows) - len(todo)
    say(f"sweep of {plan.scene.name}: {len(rows)} run(s)" + (f", {kept} completed before" if kept else "")
        + f"; {len(todo)} to run, {min(jobs, max(len(todo), 1))} at a time; in {plan.out}")
    finished = kept
    runs = _Runs(plan)
    with runs.handling_signals(), ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(runs.one, row) for row in todo]
        for future in as_completed(futures):
            row, code, since, seconds = future.result()
            if code is None:
                continue  # not started: the sweep was stopped
            records[row.index] = row_record(plan, row, code, since)
            write_csv(plan, ordered())
            finished += 1
            record = records[row.index]
            tail = f": {record['message']}" if record["status"] != "completed" and record["message"] else ""
            say(f"[{finished}/{len(rows)}] {row.label}: {record['status']} in {seconds:.1f} s{tail}")
    result = ordered()
    plot(plan, result)
    if runs.stop:
        completed = sum(r["status"] == "completed" for r in result)
        say(f"sweep stopped by {runs.stop}: {completed} of {len(rows)} run(s) completed; go on with "
            f"`lcfilm sweep --resume {plan.out}`")
    return result


def _pending(row: Row) -> dict:
    record: dict[str, Any] = dict(row.values)
    record.update({name: None for name in COLUMNS})
    record.update(index=row.index, status="pending", message="", directory=row.directory)
    return record


def collect(plan: SweepPlan, printer: Printer | None = None) -> list[dict]:
    """sweep.csv and sweep.png from the run directories as they are (runs made by ``--jobs-file``'s commands,
    or a sweep's so far)."""
    say = printer or logger.info
    rows = [row_record(plan, row) for row in plan.rows]
    write_csv(plan, rows)
    plot(plan, rows)
    counts: dict[str, int] = {}
    for record in rows:
        counts[record["status"]] = counts.get(record["status"], 0) + 1
    say(f"sweep of {plan.scene.name}: {len(rows)} run(s): "
        + ", ".join(f"{n} {status}" for status, n in sorted(counts.items())) + f"; {plan.out / CSV_FILE}")
    return rows


def sweep(scene_path: str | Path, vary: Mapping[str, Iterable], *, out: str | Path, overrides=None, jobs: int = 1,
          fidelity: str | None = None, resume: bool = False, printer: Printer | None = None) -> list[dict]:
    """Run ``scene_path`` over the Cartesian product of ``vary`` (``{"temperature.plate": [65, 70, 75]}``),
    each run with ``overrides`` (``lcfilm.scene.overrides``) too, ``jobs`` at once, into ``out``; with
    ``resume``, the rows that completed in an earlier run of the same sweep are kept. Returns one dict per
    row: the varied keys, ``index``, then sweep.csv's columns (None for an empty cell)."""
    plan = make_plan(scene_path, vary, overrides, fidelity, out)
    return run_plan(plan, jobs=jobs, resume=resume, printer=printer)


__all__ = ["COLUMNS", "Row", "SweepPlan", "check", "collect", "load_plan", "make_plan", "parse_vary", "run_plan",
           "split_values", "sweep", "write_jobs"]
