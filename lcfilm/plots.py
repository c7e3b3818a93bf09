"""Plots of a run from its ``summary.json`` (matplotlib, no display needed)."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np

logger = logging.getLogger(__name__)


def load_steps(results: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """The summary and its per-step series (temperature, turns, mean curvature, tip, arc length)."""
    path = Path(results) / "summary.json"
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist: not a results directory")
    summary = json.loads(path.read_text())
    steps = summary.get("steps") or []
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
    logger.info("wrote %s", ", ".join(str(p) for p in written))
    return written
