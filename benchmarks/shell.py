"""The shell (``lcfilm.fem.shell``) on its validation strip: slenderness, degree, cells and predictor against
accuracy and cost, with the forms' compile time cold (an empty cache) and warm.

    .venv/bin/python benchmarks/shell.py              # the table of docs/notes/shell.md
    .venv/bin/python benchmarks/shell.py --quick      # L/h = 10⁴, P3, secant only (cold and warm)
    .venv/bin/python benchmarks/shell.py --window     # P3 over slenderness × cells: where Newton resolves it
    mpirun -n 2 ...: LCFILM_BENCH_RANKS=2 .venv/bin/python benchmarks/shell.py

Each run is a separate process. The strip (``lcfilm.validation.shell_strip``) is a bilayer (modulus ratio
2) or a 90° → 0° splay, 20 mm long and one cell wide, clamped at x = 0 and heated in equal steps until it
rolls 0.8 turns (or as given); its curvature is compared with Timoshenko's or the splay's 12 Δε / (π² h).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile

from _runner import default_ranks, emit, launch, peak_memory_mb

LENGTH = 20.0


def run_one(settings: dict) -> dict:
    import lcfilm
    from lcfilm.validation.shell_strip import StripCase, roll

    lcfilm.configure_logging(quiet=True)
    row = roll(StripCase(**settings))
    row["memory_mb"] = peak_memory_mb()
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--one", help=argparse.SUPPRESS)
    parser.add_argument("--quick", action="store_true", help="L/h = 1e4, P3 with the secant predictor only")
    parser.add_argument("--window", action="store_true", help="P3 over L/h and cells along the strip")
    args = parser.parse_args()
    if args.one:
        emit(run_one(json.loads(args.one)))
        return

    secant = {"degree": 3, "cells_along": 100, "predictor": "secant"}
    runs = [("cold", {"thickness": LENGTH / 1e4, **secant}), ("warm", {"thickness": LENGTH / 1e4, **secant})]
    if args.window:
        runs = [("warm", {"thickness": LENGTH / slenderness, **secant, "cells_along": cells})
                for slenderness, cells in ((5e4, 50), (5e4, 75), (5e4, 100), (5e4, 150), (5e4, 200), (7e4, 100),
                                           (1e5, 40), (1e5, 50), (1e5, 75), (1e5, 100), (1e5, 125), (1e5, 200),
                                           (2e5, 25), (2e5, 50))]
    elif not args.quick:
        runs += [("warm", {"thickness": LENGTH / 1e4, "degree": 2, "cells_along": 200, "predictor": "previous"}),
                 ("warm", {"thickness": LENGTH / 1e4, "degree": 3, "cells_along": 100, "predictor": "previous"}),
                 ("warm", {"thickness": LENGTH / 1e4, "degree": 2, "cells_along": 200, "predictor": "secant"}),
                 ("warm", {"thickness": LENGTH / 1e4, **secant, "width": 0.028}),  # stretched cells
                 ("warm", {"thickness": LENGTH / 1e3, **secant}),
                 ("warm", {"thickness": LENGTH / 5e4, **secant}),
                 ("warm", {"thickness": LENGTH / 1e5, **secant}),
                 ("warm", {"thickness": LENGTH / 1e5, **secant, "cells_along": 50}),
                 ("warm", {"thickness": LENGTH / 1e5, **secant, "cells_along": 150, "turns": 2.4, "steps": 120}),
                 ("warm", {"thickness": LENGTH / 1e5, **secant, "cells_along": 50, "turns": 2.4, "steps": 120}),
                 ("warm", {"thickness": LENGTH / 1e5, "degree": 4, "cells_along": 50, "predictor": "secant"}),
                 # the first prototype's narrow strip (w² / (R h) = 0.1), from the previous state
                 ("warm", {"thickness": LENGTH / 1e4, "degree": 2, "cells_along": 200, "predictor": "previous",
                           "width": 0.018}),
                 ("warm", {"thickness": LENGTH / 1e4, "degree": 3, "cells_along": 100, "predictor": "previous",
                           "width": 0.018}),
                 # outside the window, in smaller steps: converged by the residual test, and wrong
                 ("warm", {"thickness": LENGTH / 1e5, **secant, "steps": 160}),
                 ("warm", {"film": "splay", "thickness": LENGTH / 1e4, **secant}),
                 ("warm", {"film": "splay", "thickness": LENGTH / 1e5, **secant, "cells_along": 50})]
    ranks = default_ranks()
    header = (f"{'film':<7} {'L/h':>7} {'deg':>3} {'cells':>5} {'width':>6} {'predictor':<9} {'cache':<5} {'DOFs':>6} "
              f"{'compile s':>9} {'solve s':>7} {'Newton':>6} {'MB':>5} {'turns':>6} {'vs analytical %':>15}")
    print(header)
    print("-" * len(header))
    with tempfile.TemporaryDirectory() as empty_cache:
        for cache, settings in runs:
            saved = os.environ.get("XDG_CACHE_HOME")
            if cache == "cold":  # dolfinx's JIT cache lives under $XDG_CACHE_HOME/fenics
                os.environ["XDG_CACHE_HOME"] = empty_cache
            try:
                row, error = launch(__file__, [json.dumps(settings)], ranks)
            finally:
                if saved is None:
                    os.environ.pop("XDG_CACHE_HOME", None)
                else:
                    os.environ["XDG_CACHE_HOME"] = saved
            if row is None:
                print(f"{settings} crashed: {error}")
                continue
            start = (f"{row['film']:<7} {row['slenderness']:>7.0e} {row['degree']:>3d} {row['cells']:>5d} "
                     f"{row['width']:>6.3f} {row['predictor']:<9} "
                     f"{cache:<5} {row['dofs']:>6d} {row['compile_s']:>9.1f} {row['solve_s']:>7.1f} "
                     f"{row['newton_iterations']:>6d} {row['memory_mb']:>5.0f}")
            if "curvature" in row:
                error_percent = 100 * (row["curvature"] / row["analytical"] - 1)
                print(f"{start} {row['turns']:>6.3f} {error_percent:>+15.3f}", flush=True)
            else:
                print(f"{start}  Newton diverged after {row['diverged_at_turns']:.2f} turns", flush=True)


if __name__ == "__main__":
    main()
