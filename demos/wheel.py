# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # The wheel: a tapered strip closed into a ring, on the hot plate
#
# The seed's last system (its ch. 5, Figs 5.4–5.6) is a wheel: a tapered
# film whose thick end is joined to its thin end, standing on a hot plate.
# The seed expects it to roll forward and back between two points one film
# length apart, driven by the same interplay of heating, cooling and gravity
# that makes the triangle rock. Here the hot-plate triangle's three-ply splay
# film (homeotropic outside, on the plate; 45°; planar inside) is tapered
# from 30 µm at the joint's thick side to 15 µm at its thin side, 30 mm long
# and 3 mm wide (`demos/wheel/wheel.toml`).
#
# A tapered ring is not balanced everywhere: its centre of mass lies
# R Δh / (2π h̄) ≈ 0.5 mm off its centre, towards the thick side's quarter
# turn from the joint. It stands there (`geometry.bottom = 7.5`), settled at
# rest on the plate at its flat temperature by a static solve; from t = 0 the
# plate's rule heats where it touches (72 °C there, 33 °C at 26 mm along the
# strip). The untapered ring of the same film (22.5 µm, the taper's mean) is
# the control.
#
# This demo shows how to
#
# - make a ring of a strip scene by its `shape` alone (`geometry.shape =
#   "ring"`: its supports default to none, its contact to Gauss points),
# - read a rolling body's motion from the result (`motion`: travel, net
#   travel, reversals and their times, forward and backward roll speeds,
#   rotation), and where it settled before the plate heated (`settled`),
# - plot the ring's centre against time from the step records (`ring`),
# - animate the run (`lcfilm.post.pictures.render`).
#
# `LCFILM_WHEEL_END` sets the film time (default 1.5 s: about nine
# reversals; 5 min a case on one core). `LCFILM_FAST=1` runs 5 ms of each
# (the test suite does). docs/guide/wheel.md has the findings.

# +
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpi4py import MPI  # noqa: E402

import lcfilm  # noqa: E402
import lcfilm.post.pictures  # noqa: E402

FAST = os.environ.get("LCFILM_FAST", "") not in ("", "0")
END = 5e-3 if FAST else float(os.environ.get("LCFILM_WHEEL_END", "1.5"))
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path("demos").resolve()
output = Path("output")
rank0 = MPI.COMM_WORLD.rank == 0
lcfilm.configure_logging(quiet=True)
# -

# ## The wheel and its control
#
# Both come from the one scene file; the control replaces the taper by its
# mean thickness (a uniform ring is balanced wherever it stands).

CASES = {
    "tapered 30 → 15 µm": {"dynamics.end_time": END},
    "untapered 22.5 µm": {"dynamics.end_time": END, "geometry.thickness": 0.0225, "geometry.bottom": 15.0},
}
results = {}
for name, overrides in CASES.items():
    scene = lcfilm.Scene.from_toml(HERE / "wheel" / "wheel.toml", overrides)
    label = name.split()[0]
    results[name] = r = lcfilm.solve(scene, out=output / f"wheel_{label}")
    if rank0:
        print(f"{name}: {r.status}, {len(r.steps) - 1} steps to t = {r.final['time']:.4g} s in "
              f"{r.wall_time_s:.0f} s; settled at rest in {r.settled['newton_iterations']} Newton iterations "
              f"(the plate carries {r.settled['contact_force'] / r.settled['weight']:.6f} of its weight)")

# ## The outcomes
#
# `motion` classifies a ring by its centre: `rolling` once the centre has
# travelled at least a swing (2 % of the film's size), a reversal being a
# turn of the centre by at least that much.

if rank0:
    print("| ring | motion | travel mm | net mm | reversals | first reversals s | forward / backward mm/s | "
          "rolled ° | film time s | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, r in results.items():
        m = r.motion
        first = ", ".join(f"{t:.3g}" for t in m["reversal_times_s"][:4]) or "—"
        speeds = " / ".join("—" if v is None else f"{v:.3g}" for v in (m["roll_forward_speed_mm_s"],
                                                                         m["roll_backward_speed_mm_s"]))
        print(f"| {name} | {m['classification']} | {m['travel_mm']:.3g} | {m['net_travel_mm']:+.3g} | "
              f"{m['reversals']} | {first} | {speeds} | {m['rotation_deg']:+.3g} | {m['duration_s']:.4g} | "
              f"{r.wall_time_s:.0f} |")

# ## The centre's travel against time

if rank0:
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for name, r in results.items():
        t = [s["time"] for s in r.steps]
        x = [s["ring"]["centre"][0] - r.steps[0]["ring"]["centre"][0] for s in r.steps]
        ax.plot(t, x, label=name)
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("centre's travel along x (mm)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(output / "wheel_travel.png", dpi=120)
    print(f"wrote {output / 'wheel_travel.png'}")

# ## An animation of the wheel

if rank0 and not FAST:
    written = lcfilm.post.pictures.render(output / "wheel_tapered", wanted=["last"], field="temperature", animate=True,
                                          size=(800, 600), every=5)
    print("wrote", written[-1])
