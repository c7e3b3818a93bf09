"""Shapes that are not rolls, at every fidelity: accuracy against the known answer (or the finest run), cost.

    .venv/bin/python benchmarks/shapes.py                # all cases and fidelities → benchmarks/results/shapes.md
    .venv/bin/python benchmarks/shapes.py --quick        # fast and balanced, no ribbon sweep
    .venv/bin/python benchmarks/shapes.py --fidelities accurate --no-ribbons
    LCFILM_BENCH_RANKS=2 .venv/bin/python benchmarks/shapes.py
    .venv/bin/python benchmarks/shapes.py --shell --no-ribbons --out benchmarks/results/shapes_shell.md

Cases:
- modes-warner: 5 mm disk, 20 µm, azimuthal planar director, ΔT = 80 K; the rise angle of a cone fitted
  to the mid-surface between 0.3 and 0.8 of the radius, against the metric's 90° − asin(λ∥/λ⊥).
- square-cone and quarter-cone (demos/cones): the fitted cone's half-angle against the finest run.
- ribbon-W: twisted nematic ribbons 10 mm long, ΔT = 10 K, across widths: twist rate / κ and
  cylinder curvature / ((1 − ν) κ), the transition from helicoid to spiral ribbon.
``--shell``: the shape cases on the shell (``model.kind = "shell"``, rows ``CASE-shell``) instead.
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
RIBBON_WIDTHS = (0.1, 0.3, 0.6, 1.0, 2.0, 4.0)
DELTA_T_RIBBON = 10.0


def _scene(case: str, fidelity: str):
    from dataclasses import replace

    from lcfilm.scene import Director, Geometry, InPlane, Material, Model, Scene, Supports, Temperature, Thickness

    if case.endswith("-shell"):
        scene = _scene(case.removesuffix("-shell"), fidelity)
        return replace(scene, model=replace(scene.model, kind="shell"))
    if case in ("square-cone", "quarter-cone"):
        scene = Scene.from_toml(ROOT / "demos" / "cones" / f"{case.replace('-', '_')}.toml")
        return replace(scene, model=replace(scene.model, fidelity=fidelity))
    material = Material(E_parallel=1000.0, E_perpendicular=1000.0)
    if case == "modes-warner":
        return Scene(name=case, geometry=Geometry(shape="disk", radius=5.0, thickness=Thickness(value=0.02)),
                     director=Director(profile="uniform", in_plane=InPlane(pattern="azimuthal")), material=material,
                     temperature=Temperature(start=20.0, end=100.0), supports=Supports(clamp="none"),
                     model=Model(fidelity=fidelity))
    width = float(case.split("-")[1])
    return Scene(name=case, geometry=Geometry(shape="rectangle", length=10.0, width=width,
                                              thickness=Thickness(value=0.02)),
                 director=Director(profile="twist", angle_bottom=-45.0, angle_top=45.0), material=material,
                 temperature=Temperature(start=20.0, end=20.0 + DELTA_T_RIBBON), supports=Supports(clamp="none"),
                 model=Model(fidelity=fidelity))


def run_one(case: str, fidelity: str) -> dict:
    import time

    import numpy as np

    from lcfilm import configure_logging
    from lcfilm.post.metrics import MidSurface
    from lcfilm.post.shape_fit import fit_cone
    from lcfilm.run.solve import solve

    configure_logging(verbose=False, quiet=True)
    scene = _scene(case, fidelity)
    tick = time.perf_counter()
    result = solve(scene)
    wall = time.perf_counter() - tick
    fit = result.final.get("shape_fit", {}) if result.final else {}
    events = result.stability.get("events", [])
    row = {"case": case, "fidelity": fidelity, "dofs": result.dofs, "wall_s": wall, "peak_mb": peak_memory_mb(),
           "status": result.status, "kind": fit.get("kind"), "residual": fit.get("residual"),
           "stability": "; ".join(f"{e['kind']} at {e['temperature']:.3f} °C" for e in events) or "stable"}
    if case.startswith("modes-warner"):
        problem = result.problem
        surface = MidSurface(problem.mesh, scene.geometry, problem.kin, mirror=result.discretisation["kind"] == "half")
        reference, deformed = surface.reference_points(), surface.points(problem.u)
        r = np.hypot(reference[:, 0], reference[:, 1])
        keep = (r >= 1.5) & (r <= 4.0)
        row["value"] = fit_cone(deformed[keep]).parameters["rise_angle_deg"]
        par, perp = scene.material.strains(100.0)
        row["reference"] = 90.0 - math.degrees(math.asin(math.sqrt(1 + 2 * par) / math.sqrt(1 + 2 * perp)))
        row["quantity"] = "rise angle (°), 0.3–0.8 R"
    elif "cone" in case:
        row["value"] = fit.get("half_angle_deg")
        row["quantity"] = "cone half-angle (°)"
    else:
        par, perp = scene.material.strains(20.0 + DELTA_T_RIBBON)
        kappa = 12.0 * abs(par - perp) / (math.pi**2 * 0.02)
        row["twist_ratio"] = abs(fit.get("cross_section_rotation", {}).get("twist_rate", float("nan"))) / kappa
        row["curvature_ratio"] = (1.0 / fit["radius"]) / (0.7 * kappa) if fit.get("kind") == "cylinder" else None
        row["quantity"] = "width / √(h/κ)"
        row["value"] = scene.geometry.width / math.sqrt(0.02 / kappa)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--one", nargs=2, metavar=("CASE", "FIDELITY"))
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--fidelities", help="comma-separated fidelities for the shape cases (default: all)")
    parser.add_argument("--no-ribbons", action="store_true", help="leave out the ribbon width sweep")
    parser.add_argument("--shell", action="store_true", help="the shape cases on the shell")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "shapes.md"))
    args = parser.parse_args()
    if args.one:
        emit(run_one(*args.one))
        return
    ranks = default_ranks()
    fidelities = FIDELITIES[:2] if args.quick else FIDELITIES
    if args.fidelities:
        fidelities = tuple(args.fidelities.split(","))
    suffix = "-shell" if args.shell else ""
    runs = [(case + suffix, f) for case in ("modes-warner", "square-cone", "quarter-cone") for f in fidelities]
    if not (args.quick or args.no_ribbons):
        runs += [(f"ribbon-{w:g}", "fast") for w in RIBBON_WIDTHS]
    rows = []
    for case, fidelity in runs:
        row, error = launch(__file__, [case, fidelity], ranks)
        if row is None:
            row = {"case": case, "fidelity": fidelity, "status": f"error: {error}"}
        rows.append(row)
        print(json.dumps(row), flush=True)
    write_table(rows, Path(args.out), ranks)


def write_table(rows: list[dict], out: Path, ranks: int) -> None:
    finest = {}
    for row in rows:
        if row.get("value") is not None and not row["case"].startswith("ribbon"):
            finest[row["case"]] = row  # the last fidelity run is the finest
    lines = [f"# Shapes beyond rolls: fidelity table ({ranks} rank(s))", "",
             "Written by `benchmarks/shapes.py`.", "",
             "| case | fidelity | DOFs | wall s | peak MB | shape | quantity | value | reference | error | "
             "vs finest | stability |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        if row["case"].startswith("ribbon") or row.get("value") is None:
            if not row["case"].startswith("ribbon"):
                lines.append(f"| {row['case']} | {row['fidelity']} | {row.get('dofs', '—')} | — | — | "
                             f"{row.get('kind')} | — | — | — | — | — | {row.get('status')} |")
            continue
        reference = row.get("reference")
        error = f"{100 * (row['value'] / reference - 1):+.2f} %" if reference else "—"
        best = finest[row["case"]]["value"]
        versus = f"{100 * (row['value'] / best - 1):+.2f} %"
        lines.append(f"| {row['case']} | {row['fidelity']} | {row['dofs']} | {row['wall_s']:.1f} | "
                     f"{row['peak_mb']:.0f} | {row['kind']} | {row['quantity']} | {row['value']:.4f} | "
                     f"{'—' if reference is None else f'{reference:.4f}'} | {error} | {versus} | "
                     f"{row['stability']} |")
    ribbons = [r for r in rows if r["case"].startswith("ribbon") and "value" in r]
    if ribbons:
        lines += ["", f"Twisted nematic ribbons, 10 mm long, ΔT = {DELTA_T_RIBBON:g} K, fast: from helicoid to "
                  "spiral ribbon as the width grows.", "",
                  "| width mm | width / √(h/κ) | DOFs | wall s | shape | twist / κ | curvature / ((1 − ν) κ) | "
                  "stability |", "|---|---|---|---|---|---|---|---|"]
        for row in ribbons:
            ratio = row["curvature_ratio"]
            lines.append(f"| {row['case'].split('-')[1]} | {row['value']:.2f} | {row['dofs']} | {row['wall_s']:.1f} | "
                         f"{row['kind']} | {row['twist_ratio']:.3f} | {'—' if ratio is None else f'{ratio:.3f}'} | "
                         f"{row['stability']} |")
    out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
