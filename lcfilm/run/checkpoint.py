"""Restart checkpoints of a dynamic run: the state (u, v, a on every rank, t, Δt) and how many step records
it has come with (the records themselves are those the results directory's ``steps.jsonl`` holds up to it).

Written every ``output.checkpoint_every`` steps (and at the start) into ``DIR/checkpoint/``: each rank
saves its arrays under a new index, then rank 0 replaces ``checkpoint.json`` atomically and removes the
previous index's files, so a run killed at any instant leaves one complete checkpoint. A resumed run
needs the same number of ranks (the arrays are each rank's own part of the vectors) and the same scene,
but for ``dynamics.end_time``: resumed with a later end time, a run (finished or not) goes on from its
last checkpoint to the new end, so a run found too short is extended rather than run again.
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import json
import os
from pathlib import Path

import numpy as np
from mpi4py import MPI

from ..post.records import STEPS_FILE, read_appended
from ..solvers.timestepper import CheckpointError
from .output import write_json_atomic
from .stop import ResultsUnwritable

__all__ = ["CheckpointError", "read", "recorded_fingerprint", "scene_fingerprint", "write"]

ARRAYS = ("u", "v", "a")
OPTIONAL = ("heat", "contact_region")  # per local cell, where the scene has them: the lagging temperatures (heat
# exchange, hot-plate lag), the hot-plate rule's last contact region


EXTENSIBLE = {("Dynamics", "end_time")}  # (dataclass, field) a resumed run may change
# Fields added since checkpoints were first written, left out at these values: the scenes that do not use them
# keep the fingerprints their checkpoints hold (a ring's bottom is resolved, so it counts).
LATER_FIELDS = {("Geometry", "bottom"): None, ("Geometry", "joint"): "bonded"}


def scene_fingerprint(scene) -> str:
    """A digest of the scene's dataclasses but the ``EXTENSIBLE`` fields: a resumed run must solve the scene it
    was started with. A callable counts by its qualified name and source (its repr holds an address that
    changes)."""
    return hashlib.sha256(_describe(scene).encode()).hexdigest()[:16]


def _describe(value) -> str:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        kind = type(value).__name__
        def counted(f) -> bool:
            key = (kind, f.name)
            return key not in EXTENSIBLE and not (key in LATER_FIELDS and getattr(value, f.name) == LATER_FIELDS[key])

        inner = ", ".join(f"{f.name}={_describe(getattr(value, f.name))}" for f in dataclasses.fields(value)
                          if counted(f))
        return f"{kind}({inner})"
    if isinstance(value, (tuple, list)):
        return "(" + ", ".join(_describe(v) for v in value) + ")"
    if callable(value):
        try:
            source = inspect.getsource(value)
        except (OSError, TypeError):
            source = ""
        return f"<{getattr(value, '__module__', '')}.{getattr(value, '__qualname__', '')} {source}>"
    return repr(value)


def write(directory: Path, comm: MPI.Comm, state: dict, index: int, scene, wall_time_s: float = 0.0) -> None:
    """Checkpoint ``state`` (``TimeStepper.state``) after step ``index``, whose record is in ``steps.jsonl``
    already; ``wall_time_s``: what the run has cost so far (carried on by a resumed run, whose own time adds
    to it). Writing every record here would cost the square of the number of steps."""
    folder = Path(directory) / "checkpoint"

    def agreed(step) -> None:
        """Run ``step`` (this rank's share of the writing); every rank raises when one could not write."""
        try:
            step()
            error = ""
        except OSError as failure:
            error = f"the checkpoint could not be written to {folder}: {failure}"
        failed = next((e for e in comm.allgather(error) if e), "")
        if failed:
            raise ResultsUnwritable(failed)

    agreed(lambda: folder.mkdir(parents=True, exist_ok=True) if comm.rank == 0 else None)
    arrays = {k: state[k] for k in ARRAYS + OPTIONAL if k in state}
    # Every rank's arrays are on disk before the index points at them; the previous index's go after.
    agreed(lambda: np.savez(folder / f"state-{index:06d}-rank{comm.rank}.npz", **arrays))

    def index_file() -> None:
        if comm.rank != 0:
            return
        meta = {"index": index, "ranks": comm.size, "time": state["time"], "time_step": state["step"],
                "largest_step_error": state["largest_step_error"], "wall_time_s": wall_time_s,
                "scene": scene_fingerprint(scene)}
        write_json_atomic(folder / "checkpoint.json", meta)
        for old in folder.glob("state-*.npz"):
            if not old.name.startswith(f"state-{index:06d}-"):
                os.remove(old)

    agreed(index_file)


def recorded_fingerprint(directory: Path) -> str | None:
    """The fingerprint of the scene a results directory's last checkpoint was written for (None without one)."""
    try:
        return json.loads((Path(directory) / "checkpoint" / "checkpoint.json").read_text())["scene"]
    except FileNotFoundError:
        return None


def read(directory: Path, comm: MPI.Comm, scene) -> tuple[dict, list[dict]]:
    """(state, step records) of the last checkpoint in a results directory."""
    folder = Path(directory) / "checkpoint"
    try:
        meta = json.loads((folder / "checkpoint.json").read_text())
        missing = [key for key in ("index", "ranks", "time", "time_step", "scene") if key not in meta]
    except FileNotFoundError:
        raise CheckpointError(f"{directory}: no checkpoint to resume (checkpoint/checkpoint.json is missing)") from None
    except (OSError, UnicodeDecodeError, ValueError, TypeError) as error:
        raise CheckpointError(f"{directory}: checkpoint/checkpoint.json cannot be read ({error})") from None
    if missing:
        raise CheckpointError(f"{directory}: checkpoint/checkpoint.json lacks {', '.join(missing)}")
    if meta["ranks"] != comm.size:
        raise CheckpointError(f"{directory}: the checkpoint was written on {meta['ranks']} rank(s); resume it on "
                              f"as many (mpirun -n {meta['ranks']}), not {comm.size}")
    if meta["scene"] != scene_fingerprint(scene):
        raise CheckpointError(f"{directory}: the checkpoint is of another scene (the scene file changed, or lcfilm's "
                              "scene settings did: a checkpoint of an older version cannot be resumed)")
    if meta["time"] >= scene.dynamics.end_time * (1.0 - 1e-12):  # the time stepper's own end test
        raise CheckpointError(f"{directory}: its last checkpoint is at t = {meta['time']:.6g} s, not before "
                              f"dynamics.end_time = {scene.dynamics.end_time:.6g} s: set a later end_time to "
                              "extend the run")
    arrays = folder / f"state-{meta['index']:06d}-rank{comm.rank}.npz"
    lost = comm.allgather(not arrays.exists())  # every rank refuses when one lacks its part
    if any(lost):
        raise CheckpointError(f"{directory}: the checkpoint's arrays of rank {lost.index(True)} are missing")
    with np.load(arrays) as data:
        state = {k: data[k].copy() for k in ARRAYS + OPTIONAL if k in data}
    state["time"], state["step"] = meta["time"], meta["time_step"]
    state["largest_step_error"] = meta["largest_step_error"]
    state["wall_time_s"] = meta.get("wall_time_s")  # None in one written before lcfilm kept it
    steps = [record for record in read_appended(Path(directory) / STEPS_FILE) if record["step"] <= meta["index"]]
    if len(steps) != meta["index"] + 1 or [r["step"] for r in steps] != list(range(len(steps))):
        raise CheckpointError(f"{directory}: {STEPS_FILE} holds {len(steps)} whole records up to the checkpoint's "
                              f"step {meta['index']}, not {meta['index'] + 1}: it was cut or edited")
    return state, steps
