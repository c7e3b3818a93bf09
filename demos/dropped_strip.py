# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # A strip dropped onto a plate, curling as it falls
#
# A bilayer strip (homeotropic ply below, planar above, 50 µm, 10 × 1 mm) is
# let go 0.5 mm above a rigid plate while its temperature rises by 10 K in
# 5 ms. It curls as it falls, lands on the middle of its arc, rocks on the
# plate and settles. Gravity, frictionless contact with the plate (a
# penalty), inertia (generalized-α with ρ∞ = 1: no numerical dissipation)
# and a little Rayleigh mass damping (30 /s) are the terms the scene
# switches on; `lcfilm check` lists them.
#
# This demo shows how to
#
# - load a scene with `[gravity]`, `[contact]` and `[dynamics]` sections and
#   a temperature table against time,
# - run it and read its `history.csv` (the marker at the strip's middle, the
#   energies, the contact force),
# - check the energy balance: the total energy (kinetic + elastic + weight)
#   may only fall while the temperature holds still,
# - draw the heights, the energies and the contact force against time, and
#   animate the frames (`lcfilm render --animate` does the same).
#
# Set `LCFILM_FAST=1` for a quick, coarse, shortened run (the test suite does).

# +
import os
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpi4py import MPI  # noqa: E402

import lcfilm  # noqa: E402
from lcfilm.post.plots import load_history  # noqa: E402
from lcfilm.run.diagnostics import energy_growth  # noqa: E402

FAST = os.environ.get("LCFILM_FAST", "") not in ("", "0")
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path("demos").resolve()
output = Path("output")
rank0 = MPI.COMM_WORLD.rank == 0
lcfilm.configure_logging(quiet=True)
# -

# ## The scene

scene = lcfilm.Scene.from_toml(HERE / "motion" / "dropped_strip.toml")
if FAST:
    scene = replace(scene, model=replace(scene.model, fidelity="fast"),
                    dynamics=replace(scene.dynamics, end_time=0.03))

# ## Run
#
# Each converged time step is a row of `history.csv`; `summary.json` holds
# the same records and `dynamics.energy_growth`.

result = lcfilm.solve(scene, out=output / "dropped_strip")
history = load_history(output / "dropped_strip" / "history.csv")
if rank0:
    print(f"{scene.name}: {result.status} ({result.message}); {result.dofs} DOFs, {len(result.steps) - 1} steps, "
          f"{result.wall_time_s:.1f} s")
    final = result.final
    print(f"final: middle at z = {final['markers'][0][2]:.4f} mm, contact force / weight = "
          f"{final['contact_force'] / final['weight']:.3f}, largest penetration {final['penetration_ratio']:.1e} h")
    print(f"energy growth while the temperature held still: {energy_growth(result.steps):.1e} of the largest energy")

# ## Heights, energies and contact force against time

if rank0:
    t = history["time"] * 1e3
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    axes[0].plot(t, history["tip_z"], label="end")
    axes[0].plot(t, history["m0_z"], label="middle")
    axes[0].axhline(scene.contact.plane, color="k", lw=0.8)
    axes[0].set(xlabel="time (ms)", ylabel="height of the mid-thickness (mm)")
    axes[0].legend()
    # Once the heating stops (5 ms) nothing feeds the film: its total energy may only fall.
    total = history["kinetic_energy"] + history["elastic_energy"] + history["gravity_energy"]
    heated = t >= 5.0
    axes[1].plot(t, history["kinetic_energy"] * 1e6, label="kinetic")
    axes[1].plot(t[heated], (total[heated] - total[heated][0]) * 1e6, label="total, change after the heating")
    axes[1].set(xlabel="time (ms)", ylabel="energy (nJ)")
    axes[1].legend()
    axes[2].plot(t, history["contact_force"] * 1e6)
    axes[2].axhline(result.final["weight"] * 1e6, color="k", lw=0.8, ls="--", label="weight")
    axes[2].set(xlabel="time (ms)", ylabel="contact force (µN)")
    axes[2].legend()
    fig.suptitle("a curling strip dropped onto a plate")
    fig.tight_layout()
    output.mkdir(exist_ok=True)
    fig.savefig(output / "dropped_strip.png", dpi=110)
    print(f"wrote {output / 'dropped_strip.png'}")

# ## Animation
#
# The frames are written every fifth step (`[output] every`), labelled by
# time; this is `lcfilm render output/dropped_strip --animate`.

if rank0 and not FAST:
    from lcfilm.post.pictures import render

    for path in render(output / "dropped_strip", wanted=["last"], field="curvature", animate=True,
                       size=(900, 500)):
        print(f"wrote {path}")
