"""The tapered proboscis roll at every fidelity: cost against accuracy.

    .venv/bin/python benchmarks/roll.py                       # fast, balanced, accurate on 2 ranks
    .venv/bin/python benchmarks/roll.py --methods auto arc-length --fidelities fast
    LCFILM_BENCH_RANKS=1 .venv/bin/python benchmarks/roll.py  # serial
    .venv/bin/python benchmarks/roll.py --scene other.toml --json rows.json

Each run is a separate process (peak memory is its own, summed over ranks).
Prints DOFs, steps, Newton iterations, wall time, peak memory, final turns,
their difference from the finest run, and where the time went (residual and
Jacobian assembly, linear solves) on the slowest rank.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

from _runner import default_ranks, emit, launch, peak_memory_mb

SCENE = Path(__file__).resolve().parent.parent / "demos" / "proboscis_roll.toml"


def run_one(scene_file: str, fidelity: str, method: str) -> dict:
    from mpi4py import MPI

    import lcfilm

    lcfilm.configure_logging(quiet=True)
    scene = lcfilm.Scene.from_toml(scene_file)
    scene = replace(scene, model=replace(scene.model, fidelity=fidelity),
                    solver=replace(scene.solver, method=method))
    tick = time.perf_counter()
    result = lcfilm.solve(scene)
    wall = time.perf_counter() - tick
    its = [s["newton_iterations"] for s in result.steps[1:]]
    return {"scene": scene.name, "fidelity": fidelity, "method": method, "status": result.status,
            "message": result.message, "dofs": result.dofs, "steps": len(its), "newton": sum(its), "wall_s": wall,
            "memory_mb": peak_memory_mb(), "turns": result.final["turns"],
            "temperature": result.final["temperature"], "time_split": result.time_split,
            "self_intersection": result.self_intersection, "ranks": MPI.COMM_WORLD.size}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scene", default=str(SCENE))
    parser.add_argument("--fidelities", nargs="*", default=["fast", "balanced", "accurate"])
    parser.add_argument("--methods", nargs="*", default=["auto"])
    parser.add_argument("--one", nargs=3, metavar=("SCENE", "FIDELITY", "METHOD"), help=argparse.SUPPRESS)
    parser.add_argument("--json", help="also write the rows to this file")
    args = parser.parse_args()
    if args.one:
        emit(run_one(*args.one))
        return

    ranks = default_ranks(2)
    rows = []
    for method in args.methods:
        for fidelity in args.fidelities:
            row, error = launch(__file__, [args.scene, fidelity, method], ranks)
            if row is None:
                print(f"{fidelity} / {method}: crashed: {error}", flush=True)
                continue
            print(f"{fidelity} / {method}: {row['status']} in {row['wall_s']:.1f} s", flush=True)
            rows.append(row)
    completed = [r for r in rows if r["status"] == "completed"]
    finest = max(completed, key=lambda r: r["dofs"]) if completed else None
    header = (f"{'fidelity':<9} {'method':<10} {'DOFs':>7} {'steps':>5} {'Newton':>6} {'wall s':>7} {'MB':>6} "
              f"{'turns':>7} {'vs finest %':>11} {'residual s':>10} {'Jacobian s':>10} {'solves s':>8}")
    print(f"\n{Path(args.scene).name} on {ranks} rank(s); finest run: "
          + (f"{finest['fidelity']} / {finest['method']}" if finest else "none completed"))
    print(header)
    print("-" * len(header))
    for row in rows:
        split = row["time_split"]
        diff = (f"{100 * (row['turns'] - finest['turns']) / finest['turns']:+11.2f}"
                if finest and row["status"] == "completed" else f"{'FAILED':>11}")
        print(f"{row['fidelity']:<9} {row['method']:<10} {row['dofs']:>7d} {row['steps']:>5d} {row['newton']:>6d} "
              f"{row['wall_s']:>7.1f} {row['memory_mb']:>6.0f} {row['turns']:>7.3f} {diff} "
              f"{split['residual_assembly_s']:>10.1f} {split['jacobian_assembly_s']:>10.1f} "
              f"{split['linear_solves_s']:>8.1f}")
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(rows, handle, indent=2)


if __name__ == "__main__":
    main()
