# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Timoshenko's bilayer: a tapered planar/homeotropic strip rolls up
#
# A liquid-crystal network strip made of two plies, homeotropic at the
# bottom (director along z) and planar on top (director along the strip),
# is clamped at its thick end and heated by 90 K. Along the strip the
# planar ply contracts (α∥ < 0) while the homeotropic ply expands (α⊥ > 0),
# so the strip rolls up towards its top face, several full turns, more
# tightly where it is thinner. Timoshenko's bimetal formula predicts the
# local radius of curvature from the local thickness H and the ply modulus
# ratio m:
#
# $$ r_c = \frac{H\,(m + 1/m + 14)}{24\,(\alpha_\perp - \alpha_\parallel)\,\Delta T} $$
#
# This demo shows how to
#
# - compose the seed's validation scenes M1–M4 in Python (two plies, a
#   per-ply modulus override, a linear thickness taper),
# - solve them with `lcfilm.solve` at a chosen fidelity,
# - read the deformed centerline and compare its local radius of curvature
#   with Timoshenko's formula, as a table and a plot.
#
# Set `LCFILM_FAST=1` for a quick, coarse run (the test suite does).

# +
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpi4py import MPI  # noqa: E402

import lcfilm  # noqa: E402
from lcfilm.post.metrics import windowed_curvature  # noqa: E402
from lcfilm.validation import STATIONS, bilayer_case, cases, compare, prepare  # noqa: E402

FAST = os.environ.get("LCFILM_FAST", "") not in ("", "0")
fidelity = "fast" if FAST else "balanced"
output = Path("output")
rank0 = MPI.COMM_WORLD.rank == 0
lcfilm.configure_logging(quiet=True)
# -

# ## The scenes
#
# `bilayer_scene` builds the strip: 20 mm × 5 mm, thickness 50 → 20 µm,
# bottom ply E1 = 1000 MPa, top ply E1/m. M2 is M1 on a mesh twice as fine
# along the strip.

selected = ["bilayer-M1", "bilayer-M4"] if FAST else ["bilayer-M1", "bilayer-M2", "bilayer-M3", "bilayer-M4"]
demo_cases = [c for c in cases() if c.name in selected]
if FAST:  # a shorter heating: fewer steps, still past two turns
    demo_cases = [bilayer_case("bilayer-M1", 1.0, delta_T=40.0), bilayer_case("bilayer-M4", 10.0, delta_T=40.0)]

# ## Solve and compare
#
# The local curvature is the derivative of the centerline's bending rotation
# with respect to the reference arc length, averaged over ±1 mm, at
# stations away from the clamp and the free end.

results = {}
if rank0:
    print(f"{'case':<12} {'s mm':>6} {'r_c FE':>9} {'Timoshenko':>11} {'error %':>8} {'finite strain':>13} "
          f"{'error %':>8}   DOFs  time s  turns")
for case in demo_cases:
    scene = prepare(case, fidelity)
    result = lcfilm.solve(scene, out=output / case.name)
    results[case.name] = (case, scene, result)
    rows = compare(case, result.shape, scene.geometry.length)
    for k, (s, timoshenko, finite, computed) in enumerate(rows):
        tail = f"  {result.dofs:>6d} {result.wall_time_s:>6.1f} {result.final['turns']:>6.2f}" if k == 0 else ""
        if rank0:
            print(f"{case.name if k == 0 else '':<12} {s:>6.1f} {computed:>9.4f} {timoshenko:>11.4f} "
                  f"{100 * (computed - timoshenko) / timoshenko:>+8.2f} {finite:>13.4f} "
                  f"{100 * (computed - finite) / finite:>+8.2f}{tail}")

# ## Plot: radius of curvature along the strip

if rank0:
    fig, (ax_r, ax_shape) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name, (case, scene, result) in results.items():
        s = np.linspace(0.1, 0.9, 41) * scene.geometry.length
        r_fe = 1.0 / windowed_curvature(result.shape, s, 1.0)
        line, = ax_r.plot(s, r_fe, "o", ms=3, label=f"{name} FE")
        ax_r.plot(s, case.expected_radius(s), "-", color=line.get_color(), label=f"{name} Timoshenko")
        xyz = result.shape.position
        ax_shape.plot(xyz[:, 0], xyz[:, 2], color=line.get_color(), label=name)
    ax_r.axvspan(STATIONS[0] * 20, STATIONS[-1] * 20, color="0.93", zorder=0)  # the compared stretch
    ax_r.set_xlabel("reference arc length s (mm)")
    ax_r.set_ylabel("radius of curvature r_c (mm)")
    ax_r.legend(fontsize=7)
    ax_shape.set_aspect("equal")
    ax_shape.set_xlabel("x (mm)")
    ax_shape.set_ylabel("z (mm)")
    ax_shape.set_title("deformed centerline (side view)")
    fig.tight_layout()
    output.mkdir(exist_ok=True)
    fig.savefig(output / "timoshenko_bilayer.png", dpi=120)
    print(f"plot: {output / 'timoshenko_bilayer.png'}")
