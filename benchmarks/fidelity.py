"""Accuracy against cost for every validation case at every fidelity (and a degree study).

    .venv/bin/python benchmarks/fidelity.py                   # all cases × fast, balanced, accurate
    .venv/bin/python benchmarks/fidelity.py --cases bilayer-M1 --fidelities fast accurate
    .venv/bin/python benchmarks/fidelity.py --degree-study     # degree 1/2/3 on the M1 roll
    .venv/bin/python benchmarks/fidelity.py --newton-study     # mixed vs plain Newton on the M1 roll
    mpirun -n 2 .venv/bin/python benchmarks/fidelity.py ...    # the same on two ranks

Each run is a separate process, so peak memory (summed over ranks) is its own.
Prints a table: DOFs, steps, Newton iterations, wall time, peak memory, turns
and the largest local-radius error against the classical formula and against
the reference (the finite-strain laminate for ply cases).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace

from _runner import default_ranks, emit, launch, peak_memory_mb


def run_one(case_name: str, fidelity: str, overrides: dict) -> dict:
    import time

    from mpi4py import MPI

    import lcfilm
    from lcfilm.validation import cases, compare, prepare

    lcfilm.configure_logging(quiet=True)
    case = next(c for c in cases() if c.name == case_name)
    scene = prepare(case, fidelity)
    scene = replace(scene, model=replace(scene.model, **overrides.get("model", {})),
                    solver=replace(scene.solver, **overrides.get("solver", {})))
    tick = time.perf_counter()
    result = lcfilm.solve(scene)
    wall = time.perf_counter() - tick
    rows = compare(case, result.shape, scene.geometry.length) if result.completed else []
    errors = [abs(c - e) / e for _, e, _, c in rows]  # against the classical formula
    errors_reference = [abs(c - r) / r for _, _, r, c in rows]
    memory = peak_memory_mb()
    its = [s["newton_iterations"] for s in result.steps[1:]]
    return {"case": case_name, "fidelity": fidelity, "overrides": overrides, "status": result.status,
            "dofs": result.dofs, "steps": len(its), "newton": sum(its), "wall_s": wall, "memory_mb": memory,
            "turns": result.final["turns"], "max_error": max(errors) if errors else float("nan"),
            "max_error_reference": max(errors_reference) if errors else float("nan"),
            "ranks": MPI.COMM_WORLD.size}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", nargs="*", default=None)
    parser.add_argument("--fidelities", nargs="*", default=["fast", "balanced", "accurate"])
    parser.add_argument("--degree-study", action="store_true")
    parser.add_argument("--newton-study", action="store_true")
    parser.add_argument("--one", nargs=3, metavar=("CASE", "FIDELITY", "OVERRIDES_JSON"), help=argparse.SUPPRESS)
    parser.add_argument("--json", help="also write the rows to this file")
    args = parser.parse_args()
    if args.one:
        emit(run_one(args.one[0], args.one[1], json.loads(args.one[2])))
        return

    from lcfilm.validation import cases

    names = args.cases or [c.name for c in cases()]
    runs = []
    if args.degree_study:
        # Similar DOF counts: degree 1 and 2 need the finer cells along the strip.
        for degree, size in ((1, 0.05), (2, 0.1), (2, 0.2), (3, 0.4), (3, 0.8)):
            runs.append(("bilayer-M1", "accurate", {"model": {"degree": degree, "size": size, "size_across": 1.25,
                                                              "cells_through_thickness": 2 if degree == 1 else 1}}))
    elif args.newton_study:
        for predictor in ("mixed", "displacement"):
            runs.append(("bilayer-M1", "fast", {"solver": {"stress_predictor": predictor, "min_step": 0.01}}))
    else:
        runs = [(name, fidelity, {}) for name in names for fidelity in args.fidelities]

    ranks = default_ranks()
    header = (f"{'case':<16} {'fidelity':<9} {'model':<22} {'DOFs':>7} {'steps':>5} {'Newton':>6} {'it/step':>7} "
              f"{'wall s':>7} {'MB':>6} {'turns':>7} {'err class %':>11} {'err ref %':>9}")
    print(header)
    print("-" * len(header))
    rows = []
    for name, fidelity, overrides in runs:
        row, error = launch(__file__, [name, fidelity, json.dumps(overrides)], ranks)
        if row is None:
            print(f"{name:<16} {fidelity:<9} crashed: {error}")
            continue
        settings = {**overrides.get("model", {}), **overrides.get("solver", {})}
        model = ",".join(f"{k[:6]}={v}" for k, v in settings.items() if k not in ("size_across", "min_step")) or "level"
        if row["status"] != "completed":
            print(f"{name:<16} {fidelity:<9} {model:<22} {row['dofs']:>7d} {row['steps']:>5d} {row['newton']:>6d} "
                  f"{'':>7} {row['wall_s']:>7.1f}  FAILED (reached turns {row['turns']:.3f})", flush=True)
            continue
        rows.append(row)
        per_step = row["newton"] / max(row["steps"], 1)
        print(f"{name:<16} {fidelity:<9} {model:<22} {row['dofs']:>7d} {row['steps']:>5d} {row['newton']:>6d} "
              f"{per_step:>7.1f} {row['wall_s']:>7.1f} {row['memory_mb']:>6.0f} {row['turns']:>7.3f} "
              f"{100 * row['max_error']:>11.2f} {100 * row['max_error_reference']:>9.2f}", flush=True)
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(rows, handle, indent=2)


if __name__ == "__main__":
    main()
