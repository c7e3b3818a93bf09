"""Plots of a run from its ``summary.json`` (matplotlib, no display needed)."""

from __future__ import annotations

import json
import logging
import math
import re
from pathlib import Path

import numpy as np

from ..scene.overrides import to_text
from .records import read_steps

logger = logging.getLogger(__name__)


def load_steps(results: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """The summary and its per-step series (temperature, turns, mean curvature, tip, arc length)."""
    path = Path(results) / "summary.json"
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist: not a results directory")
    summary = json.loads(path.read_text())
    steps = read_steps(path.parent, summary)
    if not steps:
        raise ValueError(f"{path} holds no converged steps")
    series = {key: np.array([s.get(key, np.nan) for s in steps], dtype=float)
              for key in ("temperature", "turns", "mean_curvature", "arc_length")}
    series["tip"] = np.array([s["tip"] for s in steps], dtype=float)
    return summary, series


def plot(results: str | Path, directory: str | Path | None = None) -> list[Path]:
    """Turns, mean curvature and tip position against temperature (and against arc length when the
    run used arc-length continuation); returns the PNGs written (``RESULTS/plots`` by default)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    results = Path(results)
    summary, series = load_steps(results)
    out = Path(directory) if directory is not None else results / "plots"
    out.mkdir(parents=True, exist_ok=True)
    abscissae = [("temperature", "temperature (°C)")]
    if np.nanmax(series["arc_length"]) > 0:
        abscissae.append(("arc_length", "arc length (K-equivalent)"))
    written = []
    for key, label in abscissae:
        x = series[key]
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
        axes[0].plot(x, series["turns"], "o-")
        axes[0].set(xlabel=label, ylabel="turns")
        axes[1].plot(x, series["mean_curvature"], "o-")
        axes[1].set(xlabel=label, ylabel="mean curvature (1/mm)")
        for k, name in enumerate("xyz"):
            axes[2].plot(x, series["tip"][:, k], "o-", label=f"tip {name}")
        axes[2].set(xlabel=label, ylabel="tip position (mm)")
        axes[2].legend()
        status = summary.get("status", "?")
        fig.suptitle(f"{summary.get('name', results.name)} ({status}, {len(x) - 1} steps)")
        fig.tight_layout()
        path = out / f"summary_{key}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    history = results / "history.csv"
    if history.exists():
        path = plot_history(history, out, summary.get("name", results.name))
        if path is not None:
            written.append(path)
    logger.info("wrote %s", ", ".join(str(p) for p in written))
    return written


def load_history(path: Path) -> dict[str, np.ndarray]:
    """history.csv's columns as arrays."""
    with open(path) as handle:
        names = handle.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, k] for k, name in enumerate(names)} if data.size else {name: np.zeros(0) for name in names}


def plot_history(path: Path, out: Path, title: str) -> Path | None:
    """Tip and marker heights, energies and contact force against time (a dynamic run) or step; None when
    the history has fewer than two rows."""
    import matplotlib.pyplot as plt

    h = load_history(path)
    if len(h["step"]) < 2:
        return None
    dynamic = np.ptp(h["time"]) > 0
    x, label = (h["time"], "time (s)") if dynamic else (h["step"], "step")
    markers = sorted({name[:-2] for name in h if re.fullmatch(r"m\d+_[xyz]", name)}, key=lambda m: int(m[1:]))
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    axes[0].plot(x, h["tip_z"], label="tip")
    for m in markers:
        axes[0].plot(x, h[f"{m}_z"], label=f"marker {m[1:]}")
    axes[0].set(xlabel=label, ylabel="height z (mm)")
    axes[0].legend()
    total = h["kinetic_energy"] + h["elastic_energy"] + h["gravity_energy"]
    for name in ("kinetic_energy", "elastic_energy", "gravity_energy"):
        if np.any(h[name]):
            axes[1].plot(x, h[name], label=name.replace("_", " "))
    axes[1].plot(x, total, "k--", label="kinetic + elastic + gravity")
    axes[1].set(xlabel=label, ylabel="energy (mJ)")
    axes[1].legend()
    axes[2].plot(x, h["contact_force"])
    axes[2].set(xlabel=label, ylabel="contact force (N)")
    fig.suptitle(f"{title}: history")
    fig.tight_layout()
    target = out / "history.png"
    fig.savefig(target, dpi=110)
    plt.close(fig)
    return target


# The motion classes' colours in a phase picture (post.motion.CLASSES), from still to moving.
PHASE_COLOURS = {"never lifted": "#bdbdbd", "toppled flat": "#6baed6", "at rest curled": "#9ecae1",
                 "settling": "#fdd0a2", "breathing": "#fd8d3c", "rocking": "#d94801", "unresolved": "#ffffff"}


def phase_picture(rows: dict[str, list[dict]], key: str, path: str | Path, title: str = "") -> Path:
    """A phase table as a picture: one line per shape (``rows``' keys), one column per value of ``key``
    (e.g. ``temperature.plate``), each cell coloured by the motion class of that run and labelled with its
    class and its forward tip speed (mm/s, a rock) or cycle count; a run that did not complete is hatched
    and labelled with its status. ``rows`` are what ``lcfilm.sweep`` returns (or sweep.csv's rows)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch, Rectangle

    values = sorted({float(r[key]) for records in rows.values() for r in records})
    shapes = list(rows)
    fig, ax = plt.subplots(figsize=(1.25 * len(values) + 2.2, 0.9 * len(shapes) + 1.6))
    for j, shape in enumerate(shapes):
        for record in rows[shape]:
            i = values.index(float(record[key]))
            completed = record.get("status") == "completed"
            motion = record.get("motion") or "unresolved"
            ax.add_patch(Rectangle((i, j), 1, 1, facecolor=PHASE_COLOURS.get(motion, "white") if completed
                                   else "white", edgecolor="black", hatch=None if completed else "//"))
            speed, cycles = record.get("forward_tip_speed_mm_s"), record.get("cycles")
            detail = (f"{float(speed):.0f} mm/s" if motion == "rocking" and speed not in (None, "")
                      else f"{int(float(cycles))} cycles" if cycles not in (None, "") and float(cycles) > 0 else "")
            label = f"{motion}\n{detail}" if completed else str(record.get("status"))
            ax.text(i + 0.5, j + 0.5, label, ha="center", va="center", fontsize=7)
    ax.set_xlim(0, len(values))
    ax.set_ylim(0, len(shapes))
    ax.set_xticks([i + 0.5 for i in range(len(values))])
    ax.set_xticklabels([f"{v:g}" for v in values])
    ax.set_yticks([j + 0.5 for j in range(len(shapes))])
    ax.set_yticklabels(shapes)
    ax.set_xlabel(key)
    ax.invert_yaxis()
    used = [c for c in PHASE_COLOURS if any((r.get("motion") or "unresolved") == c for rs in rows.values()
                                             for r in rs)]
    ax.legend(handles=[Patch(facecolor=PHASE_COLOURS[c], edgecolor="black", label=c) for c in used],
              loc="upper center", bbox_to_anchor=(0.5, -0.25), ncol=min(len(used), 4), fontsize=7, frameon=False)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def sweep_picture(keys: list[str], values, rows: list[dict], name: str, path: str | Path) -> Path:
    """A sweep's picture (``lcfilm sweep``'s sweep.png): against the first of ``keys`` (its ``values``), the
    motion class and the forward tip speed of films on a plate (a ring's travel), or the final turns of static
    runs, from the completed ``rows``; one line per combination of the other keys."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first, others = keys[0], keys[1:]
    values = list(values)
    done = [r for r in rows if r["status"] == "completed"]
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)

    def x_of(record):
        return float(record[first]) if numeric else values.index(record[first])

    groups: dict[str, list[dict]] = {}
    for record in done:
        label = " ".join(f"{k}={to_text(record[k])}" for k in others)
        groups.setdefault(label, []).append(record)
    moving = any(r["motion"] for r in done)
    rolling = any(r.get("travel_mm") not in (None, "") for r in done)  # rings: how far the centre went
    second = ("travel_mm", "centre's travel (mm)") if rolling else \
        ("forward_tip_speed_mm_s", "forward tip speed (mm/s)")
    panels = [("motion", "motion class"), second] if moving else [("turns", "final turns")]
    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 3.8), squeeze=False, sharex=True)
    classes = sorted({r["motion"] for r in done if r["motion"]})
    for ax, (column, label) in zip(axes[0], panels):  # (``name`` is the sweep's, for the title)
        drawn = False
        for group, records in groups.items():
            records = sorted(records, key=x_of)
            if column == "motion":
                ys = [classes.index(r["motion"]) if r["motion"] else math.nan for r in records]
            else:
                ys = [math.nan if r[column] is None else float(r[column]) for r in records]
            drawn = drawn or any(not math.isnan(y) for y in ys)
            ax.plot([x_of(r) for r in records], ys, "o-" if column != "motion" else "o", label=group or None)
        if not drawn:  # e.g. no forward tip speed: no run rocked through a cycle
            ax.text(0.5, 0.5, "none of the runs has one", transform=ax.transAxes, ha="center", va="center")
        if column == "motion":
            ax.set_yticks(range(len(classes)))
            ax.set_yticklabels(classes)
            ax.set_ylim(-0.5, len(classes) - 0.5)
        ax.set(xlabel=first, ylabel=label)
        if not numeric:
            ax.set_xticks(range(len(values)))
            ax.set_xticklabels([to_text(v) for v in values])
        if len(groups) > 1:
            ax.legend(fontsize="small")
    failed = len(rows) - len(done)
    fig.suptitle(f"{name}: {len(done)} of {len(rows)} runs completed"
                 + (f" ({failed} not)" if failed else ""))
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
