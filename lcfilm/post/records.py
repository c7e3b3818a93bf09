"""A run's step records as the commands that read a results directory see them.

``lcfilm run`` appends each converged step's record to ``steps.jsonl`` (one JSON object per line) as it
goes, and writes ``summary.json`` (which holds them all) only at its start, at checkpoints and at its end:
rewriting every record at every step cost the square of the number of steps. A run that is still going,
or was killed, is read from ``steps.jsonl``; a finished one from its summary, whose last record carries what
the run added at its end (the shape fit).
"""

from __future__ import annotations

import json
from pathlib import Path

STEPS_FILE = "steps.jsonl"


def read_appended(path: Path) -> list[dict]:
    """The whole records of a ``steps.jsonl``: a last line a kill cut short (no newline, or not JSON) is left
    out."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):  # none written yet (or not a results directory)
        return []
    records = []
    lines = text.split("\n")  # not splitlines: a record's text may hold U+2028 and the like unescaped
    for line in lines[:-1]:  # the last piece has no newline: none, or a line a kill cut short
        try:
            record = json.loads(line)
        except ValueError:
            break
        if not isinstance(record, dict) or "step" not in record:
            break
        records.append(record)
    return records


def read_steps(results: Path, summary: dict | None = None) -> list[dict]:
    """Every step record of a results directory, the latest there are: the summary's once the run has ended
    (it holds them all), else the appended ones (a run still going, or killed, is ahead of its summary)."""
    results = Path(results)
    if summary is None:
        try:
            summary = json.loads((results / "summary.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            summary = {}
    kept = summary.get("steps") or []
    appended = read_appended(results / STEPS_FILE)
    ended = summary.get("status") not in (None, "running")
    return kept if (ended and len(kept) >= len(appended)) or len(kept) > len(appended) else appended
