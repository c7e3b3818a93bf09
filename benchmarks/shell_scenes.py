"""``[model] kind = "shell"`` on scenes, at each fidelity: DOFs, wall time, steps and Newton iterations, and the
error against the analytical answer (``lcfilm.validation.shell_cases``) or, for the proboscis roll, against the
converged 3D answer of the trade ledger (benchmarks/results/trade.md, ``3d accurate``) and the section's.

    .venv/bin/python benchmarks/shell_scenes.py            # every case at fast, balanced and accurate
    .venv/bin/python benchmarks/shell_scenes.py --quick    # balanced only, without the proboscis roll

Each run is a separate process with a warm form cache (run the suite or the benchmark once before: the first
shell run on a machine compiles its forms, about a minute on dolfinx 0.5.2).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

from _runner import default_ranks, emit, launch, peak_memory_mb

ROOT = Path(__file__).resolve().parent.parent
PROBOSCIS_3D_ACCURATE = ROOT / "benchmarks" / "results" / "trade.md"
CASES = ("bilayer", "splay", "taper", "taper-30K", "proboscis")


def ledger_turns(case: str, model: str, fidelity: str) -> float | None:
    """The trade ledger's turns for a case on a model at a fidelity (None when it has no such row)."""
    if not PROBOSCIS_3D_ACCURATE.exists():
        return None
    for line in PROBOSCIS_3D_ACCURATE.read_text().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if cells[:3] == [case, model, fidelity]:
            return float(cells[6])
    return None


def scene_of(case: str, fidelity: str):
    """(scene, reference turns or None, what the reference is)."""
    from lcfilm.scene import Scene
    from lcfilm.validation.shell_cases import rolled_bilayer, slender_splay, tapered_splay

    if case == "proboscis":
        scene = Scene.from_toml(ROOT / "demos" / "proboscis_roll.toml")
        return replace(scene, model=replace(scene.model, kind="shell", fidelity=fidelity)), None, "3D accurate"
    made = {"bilayer": rolled_bilayer, "splay": slender_splay, "taper": tapered_splay,
            "taper-30K": lambda **m: tapered_splay(delta_T=30.0, **m)}[case](fidelity=fidelity)
    scene = replace(made.scene, model=replace(made.scene.model, kind="shell"))
    return scene, made.turns, made.reference


def run_one(settings: dict) -> dict:
    import lcfilm
    from lcfilm.run.solve import solve

    lcfilm.configure_logging(quiet=True)
    scene, reference, against = scene_of(settings["case"], settings["fidelity"])
    tick = time.perf_counter()
    result = solve(scene)
    row = {**settings, "dofs": result.dofs, "wall_s": time.perf_counter() - tick, "steps": len(result.steps) - 1,
           "newton": sum(step.get("newton_iterations", 0) for step in result.steps), "status": result.status,
           "turns": result.final["turns"], "reference": reference, "against": against,
           "size": result.discretisation["size"], "memory_mb": peak_memory_mb()}
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--one", help=argparse.SUPPRESS)
    parser.add_argument("--quick", action="store_true", help="balanced only, without the proboscis roll")
    args = parser.parse_args()
    if args.one:
        emit(run_one(json.loads(args.one)))
        return
    cases = CASES[:-1] if args.quick else CASES
    fidelities = ("balanced",) if args.quick else ("fast", "balanced", "accurate")
    three_d = ledger_turns("proboscis-roll", "3d", "accurate")
    section = ledger_turns("proboscis-roll", "section", "accurate")
    header = (f"{'case':<10} {'fidelity':<9} {'size mm':>8} {'DOFs':>6} {'wall s':>7} {'steps':>5} {'Newton':>6} "
              f"{'MB':>5} {'turns':>8} {'reference':>9} {'error':>8}  against")
    print(header)
    print("-" * len(header))
    for case in cases:
        for fidelity in fidelities:
            row, error = launch(__file__, [json.dumps({"case": case, "fidelity": fidelity})], default_ranks())
            if row is None:
                print(f"{case:<10} {fidelity:<9} crashed: {error}", flush=True)
                continue
            reference = row["reference"] if row["reference"] is not None else three_d
            against = row["against"] + ("" if case != "proboscis" or section is None else
                                        f" ({100 * (row['turns'] / section - 1):+.2f} % vs the section's)")
            error_text = f"{100 * (row['turns'] / reference - 1):+7.2f}%" if reference else "—"
            print(f"{case:<10} {fidelity:<9} {row['size']:>8.3g} {row['dofs']:>6d} {row['wall_s']:>7.1f} "
                  f"{row['steps']:>5d} {row['newton']:>6d} {row['memory_mb']:>5.0f} {row['turns']:>8.4f} "
                  f"{reference or float('nan'):>9.4f} {error_text:>8}  {against}"
                  + ("" if row["status"] == "completed" else f"  [{row['status']}]"), flush=True)


if __name__ == "__main__":
    main()
