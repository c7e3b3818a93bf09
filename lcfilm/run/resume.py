"""What ``lcfilm run --resume DIR`` goes on with: the run record DIR holds (``run.json``: the scene file, its
overrides and the command line's options), whether a new ``--set`` may change it, and whether anything is
left to do. Errors are bad input naming ``--resume`` or ``--set``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ..scene import Scene, SceneError
from .checkpoint import scene_fingerprint
from .directory import RUN_FILE, read_json

# What lcfilm run writes into run.json, and reads back to resume.
RECORD_KEYS = ("scene", "fidelity", "petsc_options", "pictures")


def read_record(out: Path, scene_given: str | None) -> dict:
    """The run record of ``out``, checked: written by lcfilm run, from ``scene_given`` if one is given, its
    overrides a list of KEY=VALUE strings."""
    made = read_json(out / RUN_FILE, "--resume")
    missing = [key for key in RECORD_KEYS if key not in made]
    if missing:
        raise SceneError("--resume", f"{out / RUN_FILE} lacks {', '.join(missing)}: not written by lcfilm run")
    if scene_given is not None and Path(scene_given).resolve() != Path(made["scene"]):
        raise SceneError("--resume", f"{out} was made from {made['scene']}, not {scene_given}")
    recorded = made.get("overrides") or []
    if not isinstance(recorded, list) or not all(isinstance(text, str) for text in recorded):
        raise SceneError("--resume", f"{out / RUN_FILE}: overrides is not a list of KEY=VALUE strings")
    return {**made, "overrides": recorded}


def new_record(scene_file: str, scene: Scene, fidelity: str | None, petsc_options: list[str], pictures: bool,
               overrides: list[str]) -> dict:
    """The run record of a fresh run (``run.json``)."""
    return {"scene": str(Path(scene_file).resolve()), "fidelity": fidelity, "name": scene.name,
            "fingerprint": scene_fingerprint(scene), "petsc_options": petsc_options or [], "pictures": pictures,
            "overrides": overrides}


def refuse_scene_changes(out: Path, held: str | None, build: Callable[[list], Scene], recorded: list,
                         given: list, texts: list[str]) -> None:
    """``--resume DIR --set ...`` goes on with the scene DIR holds (fingerprint ``held``): a ``--set`` may
    extend the run (``dynamics.end_time``) but change nothing else. ``build`` makes the scene from override
    pairs, ``recorded`` being the run's own and ``given`` the new ones (written as ``texts``). A run whose
    scene file changed since is left to the checkpoint's own check."""
    if not held or scene_fingerprint(build(recorded)) != held:
        return
    if scene_fingerprint(build(recorded + given)) == held:
        return

    def changes(pair) -> bool:
        try:
            return scene_fingerprint(build(recorded + [pair])) != held
        except SceneError:
            return True

    culprits = [text for text, pair in zip(texts, given) if changes(pair)] or texts
    raise SceneError("--set", f"{', '.join(culprits)} changes the scene of the run in {out}: --resume goes on with "
                     "the same scene, and only dynamics.end_time may change (a later one extends the run); run other "
                     "settings into another --out")


def finished_at(out: Path, scene: Scene) -> float | None:
    """The end time of a dynamic run that ``out`` holds completed to the scene's ``dynamics.end_time`` (None:
    not completed, or a later end time asks for more)."""
    if not (out / "summary.json").exists():
        return None
    summary = read_json(out / "summary.json", "--resume")
    reached = (summary.get("final") or {}).get("time")
    if summary.get("status") == "completed" and reached is not None \
            and reached >= scene.dynamics.end_time * (1.0 - 1e-12):
        return float(reached)
    return None
