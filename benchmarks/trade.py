"""The speed/accuracy trade, published: model × fidelity for each scene family, one table each.

    .venv/bin/python benchmarks/trade.py                 # writes benchmarks/results/trade.md and trade.png
    .venv/bin/python benchmarks/trade.py --quick         # sections only (seconds)
    LCFILM_BENCH_RANKS=2 .venv/bin/python benchmarks/trade.py

Families: strip rolls (the validation strips and the proboscis roll). Twisted ribbons and cones, and
films on the plate, join as they land (their issues). Rows: model (section, 3d) × fidelity. Columns:
DOFs, wall time, peak memory (summed over ranks), turns, and the error against the analytical
reference (the finite-strain laminate or laminate theory, worst local r_c over the validation
stations) and against the finest run (3D accurate turns). Each run is its own process.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from _runner import default_ranks, emit, launch, peak_memory_mb

ROOT = Path(__file__).resolve().parent.parent
STRIPS = ("bilayer-M1", "bilayer-M4", "splay", "proboscis-roll")
FIDELITIES = ("fast", "balanced", "accurate")


def strip_scene(name: str):
    from lcfilm.scene import Scene
    from lcfilm.validation import cases

    if name == "proboscis-roll":
        return Scene.from_toml(ROOT / "demos" / "proboscis_roll.toml"), None
    case = next(c for c in cases() if c.name == name)
    return case.scene, case


def run_one(name: str, kind: str, fidelity: str) -> dict:
    import time
    from dataclasses import replace

    import lcfilm
    from lcfilm.validation import compare

    lcfilm.configure_logging(quiet=True)
    scene, case = strip_scene(name)
    scene = replace(scene, model=replace(scene.model, fidelity=fidelity, kind=kind))
    tick = time.perf_counter()
    result = lcfilm.solve(scene)
    wall = time.perf_counter() - tick
    error = float("nan")
    if case is not None and result.completed:
        rows = compare(case, result.shape, scene.geometry.length)
        error = max(abs(c - r) / r for _, _, r, c in rows)
    return {"case": name, "kind": result.discretisation["kind"], "fidelity": fidelity, "status": result.status,
            "dofs": result.dofs, "wall_s": wall, "memory_mb": peak_memory_mb(), "turns": result.final["turns"],
            "error_reference": error}


def table(rows: list[dict]) -> list[str]:
    finest = {r["case"]: r["turns"] for r in rows if r["kind"] == "3d" and r["fidelity"] == "accurate"}
    lines = ["| case | model | fidelity | DOFs | wall s | peak MB | turns | error vs reference | vs 3D accurate |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ref = "—" if r["error_reference"] != r["error_reference"] else f"{100 * r['error_reference']:.2f} %"
        best = finest.get(r["case"])
        vs = "—" if best is None else f"{100 * (r['turns'] - best) / best:+.2f} %"
        lines.append(f"| {r['case']} | {r['kind']} | {r['fidelity']} | {r['dofs']} | {r['wall_s']:.2f} | "
                     f"{r['memory_mb']:.0f} | {r['turns']:.4f} | {ref} | {vs} |")
    return lines


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    finest = {r["case"]: r["turns"] for r in rows if r["kind"] == "3d" and r["fidelity"] == "accurate"}
    fig, ax = plt.subplots(figsize=(7, 4.5))
    markers = {"section": "o", "3d": "s"}
    for case in dict.fromkeys(r["case"] for r in rows):
        for kind in ("section", "3d"):
            picked = [r for r in rows if r["case"] == case and r["kind"] == kind and case in finest
                      and not (kind == "3d" and r["fidelity"] == "accurate")]
            if picked:
                ax.loglog([r["wall_s"] for r in picked],
                          [max(abs(r["turns"] - finest[case]) / finest[case], 1e-5) * 100 for r in picked],
                          marker=markers[kind], label=f"{case} ({kind})")
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("|turns − 3D accurate| (%)")
    ax.set_title("strip rolls: error against cost (fast → balanced → accurate)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="sections only")
    parser.add_argument("--cases", nargs="*", default=list(STRIPS))
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    parser.add_argument("--one", nargs=3, metavar=("CASE", "KIND", "FIDELITY"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        emit(run_one(*args.one))
        return
    ranks = default_ranks()
    kinds = ("section",) if args.quick else ("section", "3d")
    rows = []
    for name in args.cases:
        for kind in kinds:
            for fidelity in FIDELITIES:
                row, error = launch(__file__, [name, kind, fidelity], ranks)
                if row is None:
                    print(f"{name} {kind} {fidelity}: crashed: {error}", flush=True)
                    continue
                rows.append(row)
                print(f"{name:<16} {row['kind']:<8} {fidelity:<9} {row['dofs']:>7d} {row['wall_s']:>8.2f} s "
                      f"{row['memory_mb']:>6.0f} MB  turns {row['turns']:.4f}  {row['status']}", flush=True)
    lines = table(rows)
    print("\n".join(lines))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "trade.json").write_text(json.dumps(rows, indent=2))
    (out / "trade.md").write_text(
        "# The speed/accuracy trade (written by `benchmarks/trade.py`)\n\n"
        f"Strip rolls, {ranks} rank(s), this machine. Error vs reference: worst local r_c over the validation "
        "stations against the finite-strain laminate (ply strips) or laminate theory (splay); vs 3D accurate: "
        "the final turns. Twisted ribbons and cones, and films on the plate, join when they land.\n\n"
        + "\n".join(lines) + "\n\n![error against time](trade.png)\n")
    plot(rows, out / "trade.png")
    print(f"wrote {out / 'trade.md'} and {out / 'trade.png'}")


if __name__ == "__main__":
    main()
