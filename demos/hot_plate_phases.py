# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # The hot plate for 10 s: a phase table of shape × plate temperature
#
# The seed's hot-plate findings (its ch. 4) are comparisons: the triangle
# rocks on a 72 °C plate, squares and rectangles topple and lie flat, a
# plate below 70 °C moves nothing, and a plate raised to the glass
# transition stops the motion. `demos/hot_plate/experiment.toml` holds one
# physical parameter set for all of them, fixed before any run was looked
# at (each value's origin is written beside it): the heat exchange with the
# plate and the air, the air's drag as damping, friction 0.3. Every shape
# here has a mirror axis along x, so each run is the x–z section weighted by
# the film's width w(x): 10 s of film time in one to four minutes on one
# core.
#
# This demo shows how to
#
# - run a scene file over plate temperatures with `lcfilm.sweep`, one sweep
#   per shape (a shape is an override of `geometry.vertices` and of the
#   markers at its corners),
# - draw the phase table as a picture (`lcfilm.post.plots.phase_picture`),
# - animate one run of each shape (`lcfilm.post.pictures.render`),
# - raise the plate during a run with a plate temperature table in time, and
#   read the energy balance every dynamic run reports.
#
# `LCFILM_FAST=1` (the test suite) runs two temperatures for 5 ms. The full
# table (3 shapes × 8 temperatures, 2 runs at a time) takes about 40 min on
# 2 cores; `LCFILM_PHASE_JOBS` sets how many run at once.

# +
import json
import os
from pathlib import Path

import lcfilm
import lcfilm.post.pictures
import lcfilm.post.plots

FAST = os.environ.get("LCFILM_FAST", "") not in ("", "0")
JOBS = int(os.environ.get("LCFILM_PHASE_JOBS", "2"))
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path("demos").resolve()
SCENE = HERE / "hot_plate" / "experiment.toml"
END = 0.005 if FAST else 10.0
PLATES = [72.0, 85.0] if FAST else [60.0, 65.0, 70.0, 72.0, 75.0, 80.0, 85.0, 90.0]
output = Path("output")
output.mkdir(exist_ok=True)
lcfilm.configure_logging(quiet=True)
# -

# ## The shapes
#
# The triangle's apex lies along +x; the square and the 30 × 15 rectangle
# are symmetric about the x axis too. Each shape's markers are its corners.

SHAPES = {
    "triangle": [[0.0, -15.0], [25.980762, 0.0], [0.0, 15.0]],
    "square": [[0.0, -15.0], [30.0, -15.0], [30.0, 15.0], [0.0, 15.0]],
    "rectangle": [[0.0, -7.5], [30.0, -7.5], [30.0, 7.5], [0.0, 7.5]],
}
if FAST:
    SHAPES = {name: SHAPES[name] for name in ("triangle", "square")}


def overrides(vertices) -> list[str]:
    return [f"geometry.vertices={vertices}", f"output.markers={vertices}", f"dynamics.end_time={END}"]


# ## One sweep per shape
#
# Each sweep writes `sweep.csv` (one row per run: motion class, cycles,
# forward tip speed, lift, cost) and a results directory per run, and can be
# resumed (`resume=True` skips the rows that finished).

rows = {}
for name, vertices in SHAPES.items():
    rows[name] = lcfilm.sweep(SCENE, {"temperature.plate": PLATES}, out=output / f"phases_{name}",
                              overrides=overrides(vertices), jobs=JOBS, resume=True)
    for row in rows[name]:
        speed, wall = row["forward_tip_speed_mm_s"], row["wall_s"]
        print(f"{name:9s} {row['temperature.plate']:5.1f} °C: {row['status']}, {row['motion']}, "
              f"{row['cycles']} cycles, tip speed {'—' if speed is None else f'{speed:.0f} mm/s'}, "
              f"{'—' if wall is None else f'{wall:.0f}'} s")

# ## The phase table as a picture
#
# Colours run from still (never lifted, toppled flat, at rest curled) to
# moving (settling, breathing, rocking); a rock is labelled with its forward
# tip speed, the seed's 72 mm/s ± 17 % for its triangle.

picture = lcfilm.post.plots.phase_picture(rows, "temperature.plate", output / "hot_plate_phases.png",
                                          title=f"on the hot plate for {END:g} s (section, fast)")
print(f"wrote {picture}")

# ## One animation per shape
#
# The run at the seed's 72 °C of each shape, coloured by temperature, every
# 4th written frame (about 0.2 s of film time apart): the section's frames
# are swept across the width w(x), so the film is drawn whole.

for name, records in rows.items():
    seed_plate = next(r for r in records if r["temperature.plate"] == 72.0)
    if seed_plate["status"] != "completed":
        continue
    run = output / f"phases_{name}" / seed_plate["directory"]
    written = lcfilm.post.pictures.render(run, wanted=["last"], field="temperature", size=(480, 360),
                                          animate=True, every=1 if FAST else 4,
                                          directory=output / f"animation_{name}")
    print(f"{name}: {', '.join(str(p) for p in written)}")

# ## The plate raised past the glass transition
#
# The seed's film stopped moving when the plate was raised to 83 °C, its
# glass transition, as it began to deform plastically. A plate temperature
# can follow a table in time: here 72 °C for 4 s, raised to 90 °C over 1 s,
# then held. lcfilm's film is elastic, so what it predicts is the elastic
# answer to a softer, more strongly heated film; the run's energy balance
# says how much of the work the thermal strains did went where.

raised = lcfilm.Scene.from_toml(SCENE, overrides=[
    "temperature.plate={ time = [0.0, 4.0, 5.0], value = [72.0, 72.0, 90.0] }",
    f"dynamics.end_time={10.0 if not FAST else END}"])
result = lcfilm.solve(raised, out=output / "raised_plate")
dynamics = json.loads((output / "raised_plate" / "summary.json").read_text()).get("dynamics") or {}
balance = dynamics.get("energy_balance") or {}
motion = result.motion or {}
print(f"plate raised to 90 °C: {result.status}; {motion.get('classification')}: {motion.get('reason')}")
print("energy balance (N mm): " + (", ".join(f"{key} {value:.3g}" for key, value in balance.items()) or "none"))
