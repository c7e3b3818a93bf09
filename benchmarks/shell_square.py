"""The free three-ply square (``lcfilm.validation.shell_cases.three_ply_square``: 10 mm, 20 µm, heated by 5 K) on
the shell and on the 3D model at each fidelity: DOFs, wall time, steps, Jacobians, the corner heights above the
centre's tangent plane, and their difference from the 3D model's accurate answer and from the laminate's
natural cylinder.

    .venv/bin/python benchmarks/shell_square.py           # both models at fast, balanced and accurate
    .venv/bin/python benchmarks/shell_square.py --quick   # fast only
    .venv/bin/python benchmarks/shell_square.py --slender # fast, 20, 10 and 5 µm thick (L/h 500 to 2 000)

Each run is a separate process on a warm form cache; the shell's first row is run once more on an empty cache
(its forms' compile time, cold), which its wall time then includes.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time

from _runner import default_ranks, emit, launch, peak_memory_mb


def run_one(settings: dict) -> dict:
    import lcfilm
    from lcfilm.run.solve import solve
    from lcfilm.validation.shell_cases import corner_heights, three_ply_square

    lcfilm.configure_logging(quiet=True)
    scene = three_ply_square(thickness=settings["thickness"], kind=settings["model"], fidelity=settings["fidelity"])
    tick = time.perf_counter()
    result = solve(scene)
    return {**settings, "dofs": result.dofs, "wall_s": time.perf_counter() - tick, "steps": len(result.steps) - 1,
            "jacobians": result.time_split.get("jacobians", 0), "status": result.status,
            "heights": corner_heights(result.final["markers"]).tolist(), "memory_mb": peak_memory_mb()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--one", help=argparse.SUPPRESS)
    parser.add_argument("--quick", action="store_true", help="fast only")
    parser.add_argument("--slender", action="store_true", help="fast only, at L/h = 500, 1 000 and 2 000 (the "
                        "heating scaled with the thickness, so every film bends alike)")
    args = parser.parse_args()
    if args.one:
        emit(run_one(json.loads(args.one)))
        return
    import numpy as np

    from lcfilm.validation.shell_cases import cylinder_corner_heights, three_ply_square

    fidelities = ("fast",) if args.quick or args.slender else ("fast", "balanced", "accurate")
    thicknesses = (0.02, 0.01, 0.005) if args.slender else (0.02,)
    runs = []
    for h in thicknesses:
        runs += [("3d", f, "warm", h) for f in fidelities]
        runs += ([("shell", fidelities[0], "cold", h)] if h == thicknesses[0] else [])
        runs += [("shell", f, "warm", h) for f in fidelities]
    rows = []
    with tempfile.TemporaryDirectory() as empty_cache:
        for model, fidelity, cache, h in runs:
            saved = os.environ.get("XDG_CACHE_HOME")
            if cache == "cold":  # dolfinx's JIT cache lives under $XDG_CACHE_HOME/fenics
                os.environ["XDG_CACHE_HOME"] = empty_cache
            row, error = launch(__file__, [json.dumps({"model": model, "fidelity": fidelity, "thickness": h})],
                                default_ranks())
            if cache == "cold":
                os.environ.pop("XDG_CACHE_HOME") if saved is None else os.environ.update(XDG_CACHE_HOME=saved)
            rows.append((model, fidelity, cache, h, row, error))
    header = (f"{'L/h':>5} {'model':<6} {'fidelity':<9} {'cache':<5} {'DOFs':>6} {'wall s':>7} {'steps':>5} "
              f"{'Jacobians':>9} {'MB':>5} {'corner heights mm':>17} {'vs 3D ' + fidelities[-1]:>16} "
              f"{'vs cylinder':>12}")
    print(header)
    print("-" * len(header))
    for model, fidelity, cache, h, row, error in rows:
        slenderness = f"{10.0 / h:>5.0f}"
        if model == "3d" and fidelity == fidelities[0]:
            cylinder = cylinder_corner_heights(three_ply_square(thickness=h))
            print(f"{slenderness} {'':<6} {'':<9} {'':<5} {'':>6} {'':>7} {'':>5} {'':>9} {'':>5} "
                  f"{cylinder[0]:>8.4f} {cylinder[1]:>8.4f}  (the laminate's cylinder)")
        converged = next((np.array(r["heights"]) for m, f, _, t, r, _ in rows
                          if m == "3d" and r and f == fidelities[-1] and t == h), None)
        if row is None:
            print(f"{slenderness} {model:<6} {fidelity:<9} {cache:<5} crashed: {error}", flush=True)
            continue
        heights = np.array(row["heights"])
        pairs = np.array([heights[[0, 2]].mean(), heights[[1, 3]].mean()])  # the two pairs across the centre

        def worst(reference, heights=heights):
            return f"{100 * np.max(np.abs(heights / reference - 1)):>7.3f} %" if reference is not None else "—"

        print(f"{slenderness} {model:<6} {fidelity:<9} {cache:<5} {row['dofs']:>6d} {row['wall_s']:>7.1f} "
              f"{row['steps']:>5d} {row['jacobians']:>9d} {row['memory_mb']:>5.0f} {pairs[0]:>8.4f} {pairs[1]:>8.4f} "
              f"{worst(converged):>16} {worst(cylinder):>12}"
              + ("" if row["status"] == "completed" else f"  [{row['status']}]"), flush=True)
    print("\nvs: the largest relative difference over the four corners.")


if __name__ == "__main__":
    main()
