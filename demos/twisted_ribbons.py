# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Twisted-nematic ribbons: a helicoid when narrow, a spiral ribbon when wide
#
# A twisted-nematic film has its director in the plane, turning from −45° at
# the bottom to +45° at the top. Heated, its bottom contracts along one
# diagonal and its top along the other: the natural curvature is a pure twist,
# κ_xy = 12Δε/(π²h), whatever Poisson's ratio is. A film cannot take that twist
# everywhere at once (it is a saddle, with Gaussian curvature −κ²), so the shape
# depends on the width w against the bending length √(h/κ) (Sawa et al., PNAS
# 2011):
#
# - much narrower, the ribbon twists about its length at the free rate κ: a
#   helicoid;
# - much wider, stretching the mid-surface costs more than giving up half of
#   the curvature: the saddle buckles into a cylinder about one of the ±45°
#   directions, of curvature (1 − ν)κ, and the ribbon winds round it as a
#   spiral ribbon.
#
# This demo shows how to
#
# - load the two ribbon scenes in `demos/shapes/` and vary their width,
# - read the helicoid's twist rate and the rotation of the cross-section along
#   the length from `final.shape_fit`, against 12Δε/(π²h),
# - read the wide ribbon's cylinder (radius and axis) against 1/((1 − ν)κ) and
#   the diagonal,
# - follow the twist from one regime to the other as the width grows,
# - draw the wide ribbon's surface and the narrow one's cross-section rotation.
#
# `benchmarks/shapes.py` prints the same sweep as a table (benchmarks/results/shapes.md) and
# `tests/test_shapes.py` asserts both regimes. Set `LCFILM_FAST=1` for a quick
# run with the two end widths only (the test suite does).

# +
import math
import os
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.tri import Triangulation  # noqa: E402
from mpi4py import MPI  # noqa: E402

import lcfilm  # noqa: E402
from lcfilm.post.metrics import MidSurface  # noqa: E402

FAST = os.environ.get("LCFILM_FAST", "") not in ("", "0")
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path("demos").resolve()
output = Path("output")
rank0 = MPI.COMM_WORLD.rank == 0
lcfilm.configure_logging(quiet=True)
# -

# ## The two scenes and their natural twist

narrow = lcfilm.Scene.from_toml(HERE / "shapes" / "twisted_ribbon_narrow.toml")
wide = lcfilm.Scene.from_toml(HERE / "shapes" / "twisted_ribbon_wide.toml")
if FAST:
    narrow = replace(narrow, model=replace(narrow.model, fidelity="fast"))
h = narrow.geometry.thickness.minimum()
nu = narrow.material.nu_parallel
parallel, perpendicular = narrow.material.strains(narrow.temperature.end)
kappa = 12.0 * abs(parallel - perpendicular) / (math.pi**2 * h)
bending_length = math.sqrt(h / kappa)
if rank0:
    print(f"natural twist κ = 12Δε/(π²h) = {kappa:.4f} /mm at ΔT = {narrow.temperature.end - 20.0:g} K; "
          f"√(h/κ) = {bending_length:.3f} mm")

# ## Solve across widths
#
# Each width is the narrow scene with its width replaced (the 4 mm one is the
# wide scene itself). The wide ribbons pass a bifurcation on the way: the
# stability monitor finds it and switches onto the cylinder.

widths = (narrow.geometry.width, wide.geometry.width) if FAST else (0.1, 0.3, 0.6, 1.0, 2.0, 4.0)
results = {}
for width in widths:
    if width == wide.geometry.width:
        scene = wide
    else:
        scene = replace(narrow, name=f"twisted-ribbon-{width:g}", geometry=replace(narrow.geometry, width=width),
                        model=replace(narrow.model, fidelity="fast"))
        if width == narrow.geometry.width:
            scene = narrow
    results[width] = lcfilm.solve(scene, out=output / scene.name)
    assert results[width].completed, results[width].message

rows = []
for width, result in results.items():
    fit = result.final["shape_fit"]
    twist = abs(fit["cross_section_rotation"]["twist_rate"])
    curvature = 1.0 / fit["radius"] if fit["kind"] == "cylinder" else float("nan")
    events = [f"{e['kind']} at {e['temperature']:.2f} °C" for e in result.stability.get("events", [])]
    rows.append((width, fit["kind"], twist / kappa, curvature / ((1.0 - nu) * kappa), events))
    if rank0:
        print(f"w = {width:4.2g} mm = {width / bending_length:5.2f} √(h/κ): {fit['kind']:9s} twist/κ "
              f"{twist / kappa:.3f}, curvature/((1−ν)κ) {curvature / ((1.0 - nu) * kappa):.3f}; "
              f"{', '.join(events) or 'stable'}; {result.dofs} DOFs, {result.wall_time_s:.0f} s")

# ## The two regimes against their formulas

narrow_fit = results[widths[0]].final["shape_fit"]
wide_fit = results[widths[-1]].final["shape_fit"]
axis = np.array(wide_fit["axis"])
diagonal = max(abs(axis @ np.array([1.0, 1.0, 0.0])), abs(axis @ np.array([1.0, -1.0, 0.0]))) / math.sqrt(2.0)
if rank0:
    print(f"narrow: helicoid twist {abs(narrow_fit['twist_rate']):.4f} /mm against κ = {kappa:.4f} "
          f"({100 * (abs(narrow_fit['twist_rate']) / kappa - 1):+.1f} %)")
    print(f"wide: cylinder curvature {1 / wide_fit['radius']:.4f} /mm against (1 − ν)κ = {(1 - nu) * kappa:.4f} "
          f"({100 * (1 / (wide_fit['radius'] * (1 - nu) * kappa) - 1):+.1f} %), axis · diagonal {diagonal:.4f}")

# ## Pictures
#
# Left: the wide ribbon's mid-surface, coloured by height (a strip wound
# round a cylinder about the diagonal). Middle: the narrow ribbon's
# cross-section angle along its length, against κs. Right: the twist rate
# as the width grows past √(h/κ).

wide_result = results[widths[-1]]
problem = wide_result.problem
surface = MidSurface(problem.mesh, wide.geometry, problem.kin, mirror=wide_result.discretisation["kind"] == "half")
reference, deformed = surface.reference_points(), surface.points(problem.u)
if rank0:
    output.mkdir(exist_ok=True)
    figure = plt.figure(figsize=(15, 5.4))
    ax = figure.add_subplot(1, 3, 1, projection="3d")
    triangles = Triangulation(reference[:, 0], reference[:, 1])
    ax.plot_trisurf(deformed[:, 0], deformed[:, 1], deformed[:, 2], triangles=triangles.triangles,
                    cmap="viridis", linewidth=0.1)
    span = np.ptp(deformed, axis=0).max()
    centre = 0.5 * (deformed.max(axis=0) + deformed.min(axis=0))
    for set_limits, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        set_limits(c - 0.5 * span, c + 0.5 * span)
    ax.set_title(f"w = {widths[-1]:g} mm: a cylinder about a diagonal\n1/r = {1 / wide_fit['radius']:.3f} /mm, "
                 f"(1 − ν)κ = {(1 - nu) * kappa:.3f} /mm")
    rotation = narrow_fit["cross_section_rotation"]
    s, angle = np.array(rotation["s"]), np.array(rotation["angle"])
    middle = figure.add_subplot(1, 3, 2)
    middle.plot(s, np.degrees(angle - angle[0]), "o", label=f"w = {widths[0]:g} mm, lcfilm")
    middle.plot(s, np.degrees(np.sign(rotation["twist_rate"]) * kappa * (s - s[0])), "k--", label="κ s")
    middle.set_xlabel("s along the ribbon (mm)")
    middle.set_ylabel("cross-section rotation (°)")
    middle.set_title("narrow: a helicoid at the free twist")
    middle.legend()
    right = figure.add_subplot(1, 3, 3)
    scaled = [w / bending_length for w, *_ in rows]
    right.plot(scaled, [r[2] for r in rows], "o-", label="twist / κ")
    right.plot(scaled, [r[3] for r in rows], "s", label="cylinder curvature / ((1 − ν)κ)")
    right.axvline(1.0, color="grey", lw=0.8)
    right.set_xscale("log")
    right.set_xlabel("width / √(h/κ)")
    right.set_title("from helicoid to spiral ribbon")
    right.legend()
    figure.tight_layout()
    figure.savefig(output / "twisted_ribbons.png", dpi=110)
    print(f"wrote {output / 'twisted_ribbons.png'}")
