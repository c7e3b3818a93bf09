# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # On the hot plate: the seed's triangle, a square, a rectangle and a parallelogram
#
# A splay film (20 µm; homeotropic ply on the plate, 45°, planar on top) lies
# flat on a rigid plate at its flat temperature T_f = 62 °C under gravity. At
# t = 0 the plate's heat is switched on, with one of two temperature models:
#
# - `hot-plate`, the seed's rule: 72 °C wherever the film touches the plate,
#   falling linearly with the distance from the contact region to 33 °C at
#   26 mm;
# - `heat-exchange`: every cell's own heat balance with the plate, through
#   the air gap under it, and with the air (which gives heating and cooling a
#   lag).
#
# - `hot-plate` with a lag (beyond the seed): the same rule, but every cell
#   follows it over 7 ms, the heat exchange's heating time of a film lying on
#   the plate (ρ c h g0 / k_air = 6.9 ms), so that a change of the contact set
#   is a ramp, not a jump of kelvins (on the seed's instantaneous rule the
#   triangle and the square chatter, and the parallelogram is too costly to
#   run).
#
# Two controls go with the triangle, both with the heat exchange (the model
# under which the triangle keeps moving): a plate below 70 °C (65 °C) and the film
# turned over (planar side on the plate). The seed observed the
# triangle and the parallelogram rocking (forward tip speed 7.2 cm/s ± 17 %),
# the square and the rectangle toppling and lying nearly flat, and the
# controls doing nothing.
#
# This demo shows how to
#
# - derive scenes from one scene file (another shape, temperature model or
#   stacking) with `dataclasses.replace`,
# - read the classification of the motion from the result (`summary.json`'s
#   `motion`: cycles, forward tip speed, final state, and why),
# - plot the tracked tip's height against time, as the seed's Figs. 4.3 and
#   4.5 do, and tabulate the outcomes,
# - plot the apex against a base corner to tell a rock from a breathing,
# - render two runs side by side at the same instants (`lcfilm.post.pictures`).
#
# Its run length is `LCFILM_HOT_PLATE_END` seconds of film time (default
# 0.25 s: four rocking cycles of the heat-exchange triangle. At fast on one
# core a case takes 5–30 min, the square and the parallelogram the longest;
# docs/notes/hot_plate.md has each case's cost and outcome). `LCFILM_HOT_PLATE_CASES`
# picks cases by name (comma-separated, e.g. `triangle_heat-exchange`).
# The shapes symmetric about the x axis (triangle, square, rectangle) run as
# the x–z section weighted by their width w(x), minutes where the 3D film
# takes hours; `LCFILM_HOT_PLATE_MODEL=3d` runs them in 3D. The parallelogram
# has no such axis and is always 3D.
# `LCFILM_FAST=1` runs the triangle with the heat exchange alone, for 6 ms
# (the test suite does).

# +
import os
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpi4py import MPI  # noqa: E402

import lcfilm  # noqa: E402
import lcfilm.post.motion  # noqa: E402
import lcfilm.post.pictures  # noqa: E402
from lcfilm.scene import Temperature  # noqa: E402

FAST = os.environ.get("LCFILM_FAST", "") not in ("", "0")
MODEL = os.environ.get("LCFILM_HOT_PLATE_MODEL", "section")  # or "3d": the whole film, 10× the DOFs
END = 6e-3 if FAST else float(os.environ.get("LCFILM_HOT_PLATE_END", "0.25"))
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path("demos").resolve()
output = Path("output")
rank0 = MPI.COMM_WORLD.rank == 0
lcfilm.configure_logging(quiet=True)
# -

# ## The scenes
#
# `demos/hot_plate/triangle.toml` holds the film, its material (flat at
# 62 °C, glass transition near 80 °C, 1200 kg/m³; the tables in
# `demos/hot_plate/` are representative, not measured) and the plate. The
# other shapes replace its geometry and markers (their corners).

# +
triangle = lcfilm.Scene.from_toml(HERE / "hot_plate" / "triangle.toml")
SHAPES = {
    "triangle": triangle.geometry.vertices,
    "square": ((0.0, -15.0), (30.0, -15.0), (30.0, 15.0), (0.0, 15.0)),
    "rectangle": ((0.0, -7.5), (30.0, -7.5), (30.0, 7.5), (0.0, 7.5)),
    "parallelogram": ((0.0, -7.5), (30.0, -7.5), (38.660254, 7.5), (8.660254, 7.5)),
}
HEAT_EXCHANGE = Temperature(kind="heat-exchange", plate=72.0, air=25.0, initial=62.0)


def scene_for(shape: str, model: str = "hot-plate", control: str = "") -> lcfilm.Scene:
    vertices = SHAPES[shape]
    scene = replace(triangle, name=f"{shape}, {model}{', ' + control if control else ''}",
                    geometry=replace(triangle.geometry, vertices=vertices),
                    output=replace(triangle.output, markers=vertices, every=5),
                    dynamics=replace(triangle.dynamics, end_time=END))
    # The parallelogram has no mirror axis along x: the section cannot hold it (lcfilm check says why).
    kind = "3d" if shape == "parallelogram" else MODEL
    scene = replace(scene, model=replace(scene.model, kind=kind))
    if model == "heat-exchange":
        scene = replace(scene, temperature=HEAT_EXCHANGE)
    if control == "lag 7 ms":
        scene = replace(scene, temperature=replace(scene.temperature, lag=7e-3))
    if control == "plate at 65 °C":
        scene = replace(scene, temperature=replace(scene.temperature, plate=65.0))
    if control == "planar side down":  # turned over about x: the stack reversed, y → −y and z → −z
        scene = replace(scene, layers=tuple(replace(ply, tilt=-ply.tilt, angle=-ply.angle, index=i)
                                            for i, ply in enumerate(reversed(scene.layers))))
    return scene


def label_of(case: tuple[str, str, str]) -> str:
    return "_".join(w for w in case if w).replace(" ", "-").replace("°", "")


CASES = [("triangle", "heat-exchange", "")] if FAST else (
    [(shape, model, "") for shape in SHAPES for model in ("hot-plate", "heat-exchange")]
    + [(shape, "hot-plate", "lag 7 ms") for shape in SHAPES]
    + [("triangle", "heat-exchange", "plate at 65 °C"), ("triangle", "heat-exchange", "planar side down")])
if os.environ.get("LCFILM_HOT_PLATE_CASES"):
    CASES = [c for c in CASES if label_of(c) in os.environ["LCFILM_HOT_PLATE_CASES"].split(",")]
# -

# ## Run every case
#
# Each result carries `motion` (lcfilm/motion.py): the tracked point (the
# marker whose height varies most), its turning points, the rocking cycles
# (a fall then a rise of at least a *swing*), the forward speed of the
# rises, and the final state. A film still moving is `rocking` when one
# extremity falls as another rises (the seed's rock from tip to base) and
# `breathing` when they all rise and fall together (it curls and flattens
# in place); one whose swings have ended long before the end but that has
# not come to rest is `settling`. A run that ends while the film still moves
# with no cycle to show is `unresolved`, with the reason.

results = {}
for case in CASES:
    scene = scene_for(*case)
    results[case] = r = lcfilm.solve(scene, out=output / f"hot_plate_{label_of(case)}")
    if r.motion is None:  # fewer than two states: nothing to classify
        r.motion = {"classification": f"none ({r.status}: {r.message})", "reason": r.message, "cycles": 0,
                    "forward_tip_speed_mm_s": None, "lift_max_mm": 0.0, "duration_s": 0.0, "tracked_point": 0}
    if rank0:
        print(f"{scene.name}: {r.status}, {len(r.steps) - 1} steps to t = {r.final['time']:.4g} s in "
              f"{r.wall_time_s:.0f} s; {r.motion['classification']}: {r.motion['reason']}")

# ## The outcomes

if rank0:
    print("| shape | temperature | control | motion | cycles | phase | centre of pressure x mm | "
          "forward tip speed mm/s | lift mm | film time s | wall s | swings mm |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (shape, model, control), r in results.items():
        m = r.motion
        speed = m["forward_tip_speed_mm_s"]
        swings = " ".join(f"{w:+.1f}" for w in m.get("swings_mm", []))
        lowest = lcfilm.post.motion.lowest_phase(m)  # < 0: an extremity moves against the tracked one (a rock)
        phase = "—" if lowest is None else f"{lowest:+.2f}"
        pressure = m.get("contact_center_range_mm")  # where the plate pushed after the curl-up
        travel = "—" if pressure is None else f"{pressure[0][0]:.1f}–{pressure[0][1]:.1f}"
        print(f"| {shape} | {model} | {control or '—'} | {m['classification']} | {m['cycles']} | {phase} | "
              f"{travel} | {'—' if speed is None else f'{speed:.1f}'} | {m['lift_max_mm']:.3f} | "
              f"{m['duration_s']:.4g} | {r.wall_time_s:.0f} | {swings} |")

# ## Tip heights against time
#
# The tracked tip's mid-surface height above the plate, for every case (the
# seed's Figs. 4.3 and 4.5 plot the same for the triangle).

if rank0:
    fig, ax = plt.subplots(figsize=(7, 4))
    for r in results.values():
        m = r.motion
        t = [s["time"] * 1e3 for s in r.steps]
        z = [s["markers"][m["tracked_point"]][2] - 0.01 for s in r.steps]
        ax.plot(t, z, label=r.scene.name)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("tracked tip height above the plate (mm)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(output / "hot_plate_tip_heights.png", dpi=120)
    print(f"wrote {output / 'hot_plate_tip_heights.png'}")

# ## Rock or breathe?
#
# The seed's triangle rocks from tip to base: one end rises as the other
# falls, and the part that touches the plate moves from one end towards the
# other. Plotting the apex and a base corner together, and the centre of
# pressure (where on the film the plate pushes, its distance from the
# base), shows which the model's triangle does (`motion`'s phase and
# `contact_center_range_mm` measure the same), for the heat exchange and the
# rule with a lag side by side where both were run.

pair = [c for c in (("triangle", "heat-exchange", ""), ("triangle", "hot-plate", "lag 7 ms")) if c in results]
if rank0 and pair:
    centroid = sum(x for x, _ in triangle.geometry.vertices) / 3.0  # where a film lying flat is pushed
    fig, axes = plt.subplots(2, len(pair), figsize=(7 * len(pair), 4.8), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": (2, 1)})
    for (ax, below), case in zip(axes.T, pair):
        r = results[case]
        t = [s["time"] * 1e3 for s in r.steps]
        for index, label in ((1, "apex"), (0, "base corner")):
            ax.plot(t, [s["markers"][index][2] - 0.01 for s in r.steps], label=label)
        ax.set_ylabel("height above the plate (mm)")
        ax.set_title(f"{r.scene.name}: {r.motion['classification']}", fontsize=9)
        ax.legend(fontsize=8)
        below.plot(t, [s["contact_center"][0] if s.get("contact_center") else float("nan") for s in r.steps], "k")
        below.axhline(centroid, color="0.6", linestyle="--", linewidth=1.0)
        below.annotate("centroid", (t[-1], centroid), textcoords="offset points", xytext=(-4, 3), ha="right",
                       fontsize=7, color="0.4")
        below.set_ylim(0.0, triangle.geometry.vertices[1][0])  # from the base (x = 0) to the apex
        below.set_ylabel("centre of pressure\nfrom the base (mm)", fontsize=8)
        below.set_xlabel("time (ms)")
    fig.tight_layout()
    fig.savefig(output / "hot_plate_triangle_tips.png", dpi=100)
    print(f"wrote {output / 'hot_plate_triangle_tips.png'}")

# ## What the fast run must show
#
# Within 6 ms of switching the plate on, the triangle's tips lift by more than
# ten thicknesses while a contact region, less than half of the film, still
# touches the plate.

if FAST and rank0:
    r = results[("triangle", "heat-exchange", "")]
    assert r.completed, r.message
    assert r.motion["lift_max_mm"] > 10 * 0.02, r.motion
    assert any(0.0 < s["contact_area"] < 0.5 * triangle.geometry.area() for s in r.steps[1:]), \
        "the contact region should shrink below half the film"

# ## The triangle against the square
#
# Both heat-exchange runs rendered at the same instants, coloured by
# temperature (the plate's heat reaches the film where it touches).

pair = [("triangle", "heat-exchange", ""), ("square", "heat-exchange", "")]
if rank0 and all(case in results for case in pair):
    instants = [0.0, 0.035, 0.1, END]
    fig, axes = plt.subplots(2, len(instants), figsize=(3.2 * len(instants), 5.2), squeeze=False)
    for row, case in enumerate(pair):
        directory = output / f"hot_plate_{label_of(case)}"
        paths = lcfilm.post.pictures.render(directory, wanted=instants, field="temperature", size=(900, 700))
        for ax, path in zip(axes[row], paths):
            ax.imshow(plt.imread(path))
        for ax in axes[row]:
            ax.set_axis_off()
        axes[row, 0].set_title(case[0], loc="left", fontsize=10)
    fig.tight_layout()
    fig.savefig(output / "hot_plate_triangle_vs_square.png", dpi=110)
    print(f"wrote {output / 'hot_plate_triangle_vs_square.png'}")
