"""The results directory as a place: whether ``--out`` can hold a run (checked before any file in it is
touched), whose run it holds (``run.json``'s scene fingerprint), and clearing a previous run's files for a
new one. Only lcfilm's own entries are ever removed."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

from ..scene import SceneError

RUN_FILE = "run.json"  # how a results directory was made: what --resume needs to make it again
# What a run writes into its directory (and a new run of the same scene, or --overwrite, clears): files, and
# folders with the patterns of what lcfilm writes into them (a folder is removed once nothing else is left).
ENTRIES = ("summary.json", "steps.jsonl", "history.csv", "centerline.csv", "film.pvd", RUN_FILE)
ENTRY_PATTERNS = ("film_p2*.pvd", ".summary-*.json", ".steps-*.jsonl", "lcfilm-error*.log")
FOLDERS = {"frames": ("film_*.vtu",), "pictures": ("*.png", "*.gif", "*.mp4"), "plots": ("*.png",),
           "checkpoint": ("state-*.npz", "checkpoint.json", ".summary-*.json")}
FOLDER_PATTERNS = ("film_p2*",)  # dolfinx's VTK series folders: all of them lcfilm's


def read_json(path: Path, key: str) -> dict:
    """A JSON file of a results directory; a missing or unreadable one is bad input naming ``key``."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SceneError(key, f"{path.parent} holds no {path.name}: not a results directory of lcfilm") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise SceneError(key, f"{path} cannot be read ({_reason(error)}): expected the JSON file lcfilm wrote") \
            from None
    if not isinstance(data, dict):
        raise SceneError(key, f"{path} holds no JSON object: expected the file lcfilm wrote")
    return data


def held_run(out: Path) -> dict | None:
    """What the directory says of the run it holds: ``{"fingerprint", "name", "scene"}`` from run.json (or a
    summary.json that ``lcfilm.solve`` wrote); None when it holds no run."""
    for name in (RUN_FILE, "summary.json"):
        path = out / name
        if path.exists():
            try:
                data = json.loads(path.read_text(encoding="utf-8"))
                return {"fingerprint": data.get("fingerprint"), "name": data.get("name"), "scene": data.get("scene")}
            except (OSError, UnicodeDecodeError, json.JSONDecodeError, AttributeError):
                return {"fingerprint": None, "name": None, "unreadable": name}
    return None


def check_out(out: Path, fingerprint: str, name: str, overwrite: bool, scene_file: str | None = None) -> None:
    """Refuse an ``--out`` that cannot hold this run's results, or that holds another scene's (unless
    ``overwrite``): another fingerprint, or where an older lcfilm wrote none, another scene file (run.json)
    or name (summary.json). Reads only: nothing is created or removed here."""
    if out.exists() and not out.is_dir():
        raise SceneError("--out", f"{out} is a file: expected a directory for the results (or a new path)")
    ancestor = out
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise SceneError("--out", f"{out} lies under {ancestor}, which is a file: expected a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise SceneError("--out", f"cannot write into {ancestor}: permission denied")
    if overwrite or not out.is_dir():
        return
    held = held_run(out)
    if held is None:
        return
    if held.get("unreadable"):
        raise SceneError("--out", f"{out} holds an unreadable {held['unreadable']}: pass --overwrite to replace "
                         "what it holds, or choose another --out")
    if held["fingerprint"]:
        same = held["fingerprint"] == fingerprint
    elif held["scene"] and scene_file:
        same = Path(held["scene"]) == Path(scene_file).resolve()
    else:
        same = held["name"] == name
    if not same:
        raise SceneError("--out", f"{out} holds the results of another run (scene {held['name'] or held['scene']!r}, "
                         "or other settings): pass --overwrite to replace them, or choose another --out")


def clear(out: Path) -> None:
    """Remove a previous run's entries (what lcfilm writes, nothing else) before a new run writes there."""
    for path in [out / name for name in ENTRIES] + [p for pattern in ENTRY_PATTERNS for p in out.glob(pattern)]:
        if path.is_file() or path.is_symlink():
            path.unlink()
    for name, patterns in FOLDERS.items():
        folder = out / name
        if folder.is_dir() and not folder.is_symlink():
            for path in [p for pattern in patterns for p in folder.glob(pattern)]:
                if path.is_file():
                    path.unlink()
            if not any(folder.iterdir()):
                folder.rmdir()
    for folder in [p for pattern in FOLDER_PATTERNS for p in out.glob(pattern)]:
        if folder.is_dir() and not folder.is_symlink():
            shutil.rmtree(folder, ignore_errors=True)


def prepare(out: Path, record: dict | None) -> None:
    """Make ``out`` ready for a new run (rank 0): the previous run's entries cleared, ``run.json`` written (the
    command line's record; None from the Python API)."""
    from .output import write_json_atomic

    try:
        if out.is_dir() and held_run(out) is not None:  # only a directory lcfilm wrote is cleared
            clear(out)
        out.mkdir(parents=True, exist_ok=True)
        if record is not None:
            write_json_atomic(out / RUN_FILE, record)
    except OSError as error:
        raise SceneError("--out", f"cannot write the results into {out}: {_reason(error)}") from None


def _reason(error: Exception) -> str:
    if isinstance(error, json.JSONDecodeError):
        return f"{error.msg} at line {error.lineno}, column {error.colno}"
    if isinstance(error, UnicodeDecodeError):
        return f"byte 0x{error.object[error.start]:02x} at offset {error.start} is not UTF-8"
    if isinstance(error, OSError):
        return error.strerror or str(error)
    return str(error)
