# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Cones from tapered splay films: the seed's quarter circle and square
#
# The seed (its chapter 5, Figs. 5.1–5.3) closes with two designs: a quarter
# circle and a square, each a splay film (homeotropic bottom, planar top)
# whose planar director runs at 45° to the edges, and each tapered. A splay
# film bends along its planar director, so these films roll about the
# perpendicular diagonal. Where the thickness varies along that roll axis the
# local radius follows it (r ∝ h for a splay, 12Δε/(π²h) = 1/r), and the
# roll becomes a cone with its apex towards the thin end.
#
# **Which reading of Fig. 5.1 is modelled**: the taper runs along the roll
# axis (the diagonal perpendicular to the planar director), from 50 µm at one
# corner to 20 µm at the other. A taper along the director would give a roll
# that tightens along its length (the proboscis), not a cone; only a
# thickness that changes along the axis makes the radius change along it.
#
# This demo shows how to
#
# - load the two scene files in `demos/cones/`,
# - check what resolution the film needs (`lcfilm check` prints the same):
#   both bend diagonally, so neither gets the strip's few cells across,
# - solve them and read the cone that `final.shape_fit` fitted to the
#   mid-surface (apex, axis, half-angle, residual),
# - draw each cone looking down its axis and from the side.
#
# There is no formula for these shapes; `benchmarks/shapes.py` shows how the
# half-angle converges across the fidelities (benchmarks/results/shapes.md). Set
# `LCFILM_FAST=1` for a quick, coarse run (the test suite does).

# +
import os
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpi4py import MPI  # noqa: E402

import lcfilm  # noqa: E402
from lcfilm.plan.fidelity import resolve  # noqa: E402
from lcfilm.post.metrics import MidSurface  # noqa: E402

FAST = os.environ.get("LCFILM_FAST", "") not in ("", "0")
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path("demos").resolve()
output = Path("output")
rank0 = MPI.COMM_WORLD.rank == 0
lcfilm.configure_logging(quiet=True)
# -

# ## The scenes and their resolution

scenes = {}
for name in ("quarter_cone", "square_cone"):
    scene = lcfilm.Scene.from_toml(HERE / "cones" / f"{name}.toml")
    if FAST:
        scene = replace(scene, model=replace(scene.model, fidelity="fast"))
    scenes[name] = scene
    disc = resolve(scene)
    if rank0:
        r = disc.resolution
        print(f"{scene.name}: {r['case']} — natural curvature {r['along_x']:.3f} /mm along x, "
              f"{r['along_y']:.3f} /mm along y; cells {disc.size:.2f} × {disc.size_across or disc.size:.2f} mm, "
              f"{disc.cells_per_ply[0]} through the thickness ({disc.fidelity})")

# ## Solve and fit
#
# `shape_fit` tries a plane, a cylinder, a cone and a helicoid and keeps the
# simplest that fits clearly better than the ones it contains.

results = {name: lcfilm.solve(scene, out=output / name) for name, scene in scenes.items()}
for result in results.values():
    assert result.completed, result.message
    fit = result.final["shape_fit"]
    if rank0:
        print(f"{result.scene.name}: {fit['kind']}, half-angle {fit.get('half_angle_deg', float('nan')):.2f}°, "
              f"apex {np.round(fit.get('apex', [np.nan] * 3), 2).tolist()} mm, axis "
              f"{np.round(fit.get('axis', [np.nan] * 3), 3).tolist()}, residual {fit['residual']:.4f} mm; "
              f"{result.dofs} DOFs, {result.wall_time_s:.0f} s")

# ## Pictures
#
# The mid-surface points, coloured by their height along the fitted axis:
# looking down the axis (from the apex) and from the side.

surfaces = {}
for name, result in results.items():
    problem = result.problem
    half = result.discretisation["kind"] == "half"
    surface = MidSurface(problem.mesh, result.scene.geometry, problem.kin, mirror=half)
    surfaces[name] = surface.points(problem.u)

if rank0:
    output.mkdir(exist_ok=True)
    figure, axes = plt.subplots(2, 2, figsize=(10, 9))
    for column, (name, result) in enumerate(results.items()):
        fit = result.final["shape_fit"]
        points = surfaces[name]
        axis = np.array(fit.get("axis", [0.0, 0.0, 1.0]))
        apex = np.array(fit.get("apex", points.mean(axis=0)))
        helper = np.eye(3)[np.argmin(np.abs(axis))]
        e1 = np.cross(axis, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(axis, e1)
        d = points - apex
        along, u, v = d @ axis, d @ e1, d @ e2
        down, side = axes[0, column], axes[1, column]
        down.scatter(u, v, c=along, s=6, cmap="viridis")
        down.set_aspect("equal")
        down.set_title(f"{result.scene.name}: down the axis")
        side.scatter(along, u, c=along, s=6, cmap="viridis")
        side.set_aspect("equal")
        side.set_title(f"from the side: half-angle {fit.get('half_angle_deg', float('nan')):.2f}°")
        side.set_xlabel("distance from the apex along the axis (mm)")
    figure.tight_layout()
    figure.savefig(output / "seed_cones.png", dpi=120)
    print(f"wrote {output / 'seed_cones.png'}")
