"""Cost per simulated second of the hot-plate triangle, and what each saving costs in accuracy.

    .venv/bin/python benchmarks/hot_plate_cost.py                 # 10 s of film time → results/hot_plate_cost.md
    .venv/bin/python benchmarks/hot_plate_cost.py --end-time 1 --variants default,half-steps
    .venv/bin/python benchmarks/hot_plate_cost.py --variants 3d-half --end-time 0.02
    .venv/bin/python benchmarks/hot_plate_cost.py --variants 3d,shell --end-time 0.1 --reference 3d

One fixed scene: demos/hot_plate/triangle.toml with the heat exchange (72 °C plate, 25 °C air, from 62 °C),
as the width-weighted x–z section (740 DOFs at fast). Each variant is its own process on one rank:

- default: lcfilm's defaults (PETSc's own LU below 1000 DOFs in serial, step records appended);
- mumps: the LU of the landed code (MUMPS), the same steps;
- half-steps: dynamics.time_step, max_step and step_error halved: the accuracy reference;
- max-step-5ms: steps allowed up to 5 ms (the default is 2 ms): fewer, longer steps;
- frames-every-50: the deformed film written every 50 steps, not 10;
- previous-predictor, velocity-predictor: each step's Newton started from the last converged state, or from its
  constant-velocity extrapolation (as lcfilm did before); the default (``dynamics.predictor = "auto"``) starts
  from whichever of the two has the smaller residual;
- 3d-half: the mirror half of the 3D film (for its cost per simulated second; compare with 3d);
- 3d: the whole 3D film, as the benchmark of benchmarks/dynamics.py ran it;
- shell: the Kirchhoff–Love shell of the film's bottom face (``kind = "shell"``), the film's whole outline.

Where the time goes: residual and Jacobian assembly and the linear solves (SNES's own split), and the rest
(the observers: step records, centerline and markers, frames, the temperature and contact updates). The
accuracy columns compare each variant's marker heights with the ``--reference`` run (half-steps) over the first
``--compare-until`` seconds (0.25 s: later the rocking, which is irregular, parts runs that differ by
round-off), normalised by the largest lift, plus the motion class and tip speed over the whole run.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np
from _runner import emit, launch, peak_memory_mb

ROOT = Path(__file__).resolve().parent.parent
VARIANTS = ("default", "previous-predictor", "velocity-predictor", "mumps", "half-steps", "max-step-5ms",
            "frames-every-50")


def _scene(variant: str, end_time: float):
    from dataclasses import replace

    from lcfilm.scene import Scene, Temperature

    scene = Scene.from_toml(ROOT / "demos" / "hot_plate" / "triangle.toml")
    dynamics = replace(scene.dynamics, end_time=end_time)
    model, output = scene.model, scene.output
    if variant == "half-steps":
        dynamics = replace(dynamics, time_step=dynamics.time_step / 2, max_step=dynamics.max_step / 2,
                           step_error=dynamics.step_error / 2)
    if variant == "max-step-5ms":
        dynamics = replace(dynamics, max_step=5e-3)
    if variant == "frames-every-50":
        output = replace(output, every=50)
    if variant.endswith("-predictor"):
        dynamics = replace(dynamics, predictor=variant.split("-")[0])
    if variant.startswith("3d"):
        model = replace(model, kind="half" if variant == "3d-half" else "3d")
    contact = scene.contact
    if variant == "shell":  # the scene was read for the section: the shell's contact points are Gauss's
        model, contact = replace(model, kind="shell"), replace(contact, points="gauss")
    temperature = Temperature(kind="heat-exchange", plate=72.0, air=25.0, initial=62.0)
    return replace(scene, name=f"hot-plate triangle, {variant}", temperature=temperature, dynamics=dynamics,
                   model=model, output=output, contact=contact)


def run_one(variant: str, end_time: str) -> dict:
    import time

    from lcfilm import configure_logging
    from lcfilm.run.solve import solve

    configure_logging(verbose=False, quiet=True)
    scene = _scene(variant, float(end_time))
    options = {"pc_factor_mat_solver_type": "mumps"} if variant == "mumps" else None
    with tempfile.TemporaryDirectory() as out:
        tick = time.perf_counter()
        result = solve(scene, out=Path(out) / "run", petsc_options=options)
        wall = time.perf_counter() - tick
    steps = result.steps[1:]
    split = result.time_split
    assembly = split.get("residual_assembly_s", 0.0) + split.get("jacobian_assembly_s", 0.0)
    linear = split.get("linear_solves_s", 0.0)
    motion = result.motion or {}
    return {"variant": variant, "model": result.discretisation.get("kind"), "dofs": result.dofs,
            "status": result.status, "steps": len(steps),
            "newton_per_step": float(np.mean([s["newton_iterations"] for s in steps])),
            "simulated_s": result.steps[-1]["time"], "wall_s": wall, "s_per_step": wall / max(len(steps), 1),
            "assembly_s": assembly, "linear_s": linear, "other_s": wall - assembly - linear,
            "peak_mb": peak_memory_mb(), "motion": motion.get("classification"), "cycles": motion.get("cycles"),
            "tip_speed": motion.get("forward_tip_speed_mm_s"), "lift": motion.get("lift_max_mm"),
            "times": [s["time"] for s in result.steps],
            "heights": [[m[2] for m in s["markers"]] for s in result.steps]}


def deviation(row: dict, reference: dict, until: float) -> float | None:
    """Largest difference of the markers' heights from the reference's up to ``until`` (s), over the largest lift."""
    if reference is None or "times" not in row:
        return None
    t = np.linspace(0.0, min(until, row["simulated_s"], reference["simulated_s"]), 400)
    own, ref = np.array(row["heights"]), np.array(reference["heights"])
    worst = max(np.abs(np.interp(t, row["times"], own[:, k]) - np.interp(t, reference["times"], ref[:, k])).max()
                for k in range(own.shape[1]))
    return float(worst / max(ref.max() - ref[0].min(), 1e-300))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--one", nargs=2, metavar=("VARIANT", "END_TIME"))
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--end-time", type=float, default=10.0, help="simulated seconds (default 10)")
    parser.add_argument("--compare-until", type=float, default=0.25)
    parser.add_argument("--reference", default="half-steps", help="the variant the heights are compared with")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "hot_plate_cost.md"))
    args = parser.parse_args()
    if args.one:
        emit(run_one(*args.one))
        return
    rows = []
    for variant in args.variants.split(","):
        row, error = launch(__file__, [variant, str(args.end_time)], 1)
        rows.append(row or {"variant": variant, "status": f"error: {error}"})
        print(json.dumps({k: v for k, v in rows[-1].items() if k not in ("times", "heights")}), flush=True)
    write_table(rows, Path(args.out), args)


def write_table(rows: list[dict], out: Path, args) -> None:
    reference = next((r for r in rows if r.get("variant") == args.reference and "steps" in r), None)
    lines = [f"# The hot-plate triangle: cost per simulated second ({args.end_time:g} s of film time, 1 rank)", "",
             "Written by `benchmarks/hot_plate_cost.py`; the scene and the variants are in its docstring.", "",
             "| variant | model | DOFs | steps | Newton / step | s / step | wall s | wall s / simulated s | "
             "assembly s | linear s | other s | peak MB | motion | cycles | tip speed mm/s | lift mm | "
             f"heights vs {args.reference} to {args.compare_until:g} s (of the lift) | status |", "|---" * 18 + "|"]
    for r in rows:
        if "steps" not in r:
            lines.append(f"| {r['variant']} |" + " |" * 16 + f" {r['status']} |")
            continue
        dev = deviation(r, reference, args.compare_until) if r is not reference else 0.0
        speed = "—" if r["tip_speed"] is None else f"{r['tip_speed']:.3g}"
        lines.append(f"| {r['variant']} | {r['model']} | {r['dofs']} | {r['steps']} | {r['newton_per_step']:.2f} | "
                     f"{r['s_per_step'] * 1e3:.1f} ms | {r['wall_s']:.1f} | {r['wall_s'] / r['simulated_s']:.3g} | "
                     f"{r['assembly_s']:.1f} | {r['linear_s']:.1f} | {r['other_s']:.1f} | {r['peak_mb']:.0f} | "
                     f"{r['motion']} | {r['cycles']} | {speed} | {r['lift']:.3g} | "
                     + ("—" if dev is None else f"{100 * dev:.1f} %") + f" | {r['status']} |")
    out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
