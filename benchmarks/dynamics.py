"""Cost of time integration at every fidelity: steps, Newton iterations per step, seconds per step and
wall seconds per simulated second.

    .venv/bin/python benchmarks/dynamics.py       # both cases, all fidelities → benchmarks/results/dynamics.md
    .venv/bin/python benchmarks/dynamics.py --quick           # fast only, shortened
    LCFILM_BENCH_RANKS=2 .venv/bin/python benchmarks/dynamics.py --cases triangle --fidelities fast
    ... --newton direct                                       # a new LU at every Newton iteration

Cases:
- cantilever: 10 × 1 mm bilayer strip, 50 µm, clamped, 0.1 K step; ten first-mode periods at 40 steps
  per period (ρ∞ = 1). Its period against Euler–Bernoulli and its energy drift are printed too.
- triangle: demos/motion/triangle_on_plate.toml, a 30 mm three-ply film (20 µm) on the plate under
  gravity, heated by 10 K in 20 ms, for its end_time (0.1 s; --end-time to change). It curls past a full
  turn after about 20 ms (its ends meet), which the model, without self-contact, flags: the check says so.
- hot_plate: the seed's triangle on the 72 °C plate with the heat exchange (demos/hot_plate/triangle.toml
  as demos/hot_plate.py runs it), 0.25 s (--end-time to change): the scene the benchmark triangle stands
  for, with its motion's class in the check.
- hot_plate_lag: the same triangle on the seed's rule followed over 7 ms (demos/hot_plate.py's
  `lag 7 ms` control, the case that rocks), 0.25 s.
Each run is its own process (its own peak memory).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from _runner import default_ranks, emit, launch, peak_memory_mb

ROOT = Path(__file__).resolve().parent.parent
FIDELITIES = ("fast", "balanced", "accurate")
L, H, E, RHO = 10.0, 0.05, 1000.0, 1.2e-9
PERIOD = 2.0 * math.pi / (1.87510407**2 * math.sqrt((E * H**3 / 12.0) / (RHO * H * L**4)))


def _scene(case: str, fidelity: str, end_time: float | None, newton: str = "auto"):
    from dataclasses import replace

    from lcfilm.scene import Director, Geometry, Model, Ply, Scene, Temperature, Thickness
    from lcfilm.scene import Solver as SolverSettings
    from lcfilm.scene.loads import Dynamics

    if case in ("hot_plate", "hot_plate_lag"):  # demos/hot_plate.py's triangle (the demo runs on import)
        scene = Scene.from_toml(ROOT / "demos" / "hot_plate" / "triangle.toml")
        if case == "hot_plate":  # with the heat exchange
            temperature = Temperature(kind="heat-exchange", plate=72.0, air=25.0, initial=62.0)
        else:  # the rule with a lag of 7 ms
            temperature = replace(scene.temperature, lag=7e-3)
        # The 3D film, as this benchmark has always measured it (the demo's scene file now names the section).
        scene = replace(scene, temperature=temperature, model=replace(scene.model, kind="3d"))
        end_time = end_time or 0.25
    if case == "triangle":
        scene = Scene.from_toml(ROOT / "demos" / "motion" / "triangle_on_plate.toml")
    if case != "cantilever":
        dynamics = scene.dynamics if end_time is None else replace(scene.dynamics, end_time=end_time)
        return replace(scene, model=replace(scene.model, fidelity=fidelity), dynamics=dynamics,
                       solver=replace(scene.solver, newton=newton))
    return Scene(name="cantilever", geometry=Geometry(length=L, width=1.0, thickness=Thickness(value=H)),
                 layers=(Ply(fraction=0.5, tilt=90.0), Ply(fraction=0.5, tilt=0.0, index=1)),
                 director=Director(profile="layers"),
                 temperature=Temperature(kind="table", time=(0.0, 1e-4, 1.0), value=(20.0, 20.1, 20.1)),
                 dynamics=Dynamics(end_time=end_time or 10.25 * PERIOD, time_step=1e-5, max_step=PERIOD / 40,
                                   rho_infinity=1.0),
                 model=Model(fidelity=fidelity), solver=SolverSettings(newton=newton))


def run_one(case: str, fidelity: str, end_time: str, newton: str) -> dict:
    import time

    import numpy as np

    from lcfilm import configure_logging
    from lcfilm.run.solve import solve

    configure_logging(verbose=False, quiet=True)
    scene = _scene(case, fidelity, float(end_time) if end_time != "-" else None, newton)
    tick = time.perf_counter()
    result = solve(scene)
    wall = time.perf_counter() - tick
    steps = result.steps[1:]
    simulated = result.steps[-1]["time"]
    split = result.time_split
    row = {"case": case, "fidelity": fidelity, "newton": split.get("newton", newton),
           "model": result.discretisation.get("kind"),
           "dofs": result.dofs, "lus": split.get("jacobians", 0),
           "status": result.status, "message": result.message, "steps": len(steps),
           "newton_per_step": float(np.mean([s["newton_iterations"] for s in steps])) if steps else float("nan"),
           "s_per_step": wall / max(len(steps), 1), "simulated_s": simulated,
           "wall_per_simulated_s": wall / simulated if simulated > 0 else float("nan"), "wall_s": wall,
           "peak_mb": peak_memory_mb(), "assembly_s": split.get("residual_assembly_s", 0.0)
           + split.get("jacobian_assembly_s", 0.0), "linear_s": split.get("linear_solves_s", 0.0),
           "energy_growth": (result.dynamics or {}).get("energy_growth"),
           "largest_step_error_mm": (result.dynamics or {}).get("largest_step_error_mm")}
    if case == "cantilever":
        t = np.array([s["time"] for s in result.steps])
        z = np.array([s["tip"][2] for s in result.steps])
        keep = t > 0.5 * PERIOD
        z = z[keep] - 0.5 * (z[keep].max() + z[keep].min())
        t = t[keep]
        up = [t[i] - z[i] * (t[i + 1] - t[i]) / (z[i + 1] - z[i]) for i in range(len(z) - 1) if z[i] < 0 <= z[i + 1]]
        row["period_error"] = float(np.diff(up).mean() / PERIOD - 1.0) if len(up) > 1 else None
        total = np.array([s["total_energy"] for s in result.steps if s["time"] > 2e-4])
        kinetic = max(s["kinetic_energy"] for s in result.steps)
        row["energy_drift"] = float(np.abs(total - total[0]).max() / kinetic)
    else:
        final = result.final
        row["contact_force_over_weight"] = final.get("contact_force", 0.0) / final["weight"]
        row["lifted_tips_mm"] = [round(m[2] - 0.01, 4) for m in final.get("markers", [])]
        row["self_intersection"] = result.self_intersection
        row["motion"] = (result.motion or {}).get("classification")
        row["cycles"] = (result.motion or {}).get("cycles")
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--one", nargs=4, metavar=("CASE", "FIDELITY", "END_TIME", "NEWTON"))
    parser.add_argument("--quick", action="store_true", help="fast only; the triangle for 20 ms")
    parser.add_argument("--cases", default="cantilever,triangle")
    parser.add_argument("--fidelities", help="comma-separated (default: all)")
    parser.add_argument("--end-time", type=float, help="the triangle's simulated time (s)")
    parser.add_argument("--newton", default="auto", choices=("auto", "direct", "krylov"),
                        help="the scene's solver.newton (auto: Newton–Krylov for time steps)")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "dynamics.md"))
    args = parser.parse_args()
    if args.one:
        emit(run_one(*args.one))
        return
    ranks = default_ranks()
    fidelities = ("fast",) if args.quick else FIDELITIES
    if args.fidelities:
        fidelities = tuple(args.fidelities.split(","))
    end_time = 0.02 if args.quick and args.end_time is None else args.end_time
    rows = []
    for case in args.cases.split(","):
        for fidelity in fidelities:
            length = "-" if case == "cantilever" or end_time is None else str(end_time)
            row, error = launch(__file__, [case, fidelity, length, args.newton], ranks)
            rows.append(row or {"case": case, "fidelity": fidelity, "status": f"error: {error}"})
            print(json.dumps(rows[-1]), flush=True)
    write_table(rows, Path(args.out), ranks)


def write_table(rows: list[dict], out: Path, ranks: int) -> None:
    lines = [f"# Dynamics: cost of time integration ({ranks} rank(s))", "", "Written by `benchmarks/dynamics.py`.",
             "", "| case | fidelity | Newton | model | DOFs | steps | Newton / step | LUs | s / step | simulated s | "
             "wall s / simulated s | assembly s | linear s | peak MB | check | status |", "|---" * 16 + "|"]
    for r in rows:
        if "steps" not in r:
            lines.append(f"| {r['case']} | {r['fidelity']} |" + " |" * 13 + f" {r['status']} |")
            continue
        if r["case"] == "cantilever":
            check = (f"period {100 * r['period_error']:+.2f} % vs Euler–Bernoulli, energy drift "
                     f"{r['energy_drift']:.1e} of the kinetic energy")
        else:
            check = (f"contact force / weight {r['contact_force_over_weight']:.4f}, tips lifted "
                     f"{r['lifted_tips_mm']} mm, largest step error estimate {r['largest_step_error_mm']:.3g} mm")
            if r["case"].startswith("hot_plate"):
                check += f", {r['motion']} ({r['cycles']} cycles)"
            if r.get("self_intersection") is not None:
                check += f", passes through itself from T = {r['self_intersection']:.4g} °C"
        lines.append(f"| {r['case']} | {r['fidelity']} | {r['newton']} | {r['model']} | {r['dofs']} | {r['steps']} | "
                     f"{r['newton_per_step']:.2f} | {r['lus']} | {r['s_per_step']:.3f} | {r['simulated_s']:.4g} | "
                     f"{r['wall_per_simulated_s']:.4g} | {r['assembly_s']:.1f} | {r['linear_s']:.1f} | "
                     f"{r['peak_mb']:.0f} | {check} | {r['status']} |")
    out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
