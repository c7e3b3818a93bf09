# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # The tapered "proboscis": a splay strip that rolls up several turns
#
# Sol et al. (Chem. Commun. 2019) made splay-aligned liquid-crystal network
# strips whose thickness tapers along the director and watched them roll up
# like a butterfly's proboscis when heated, tighter at the thin end. Here
# the splay is modelled, as in the seed, by three plies: homeotropic at the
# bottom, tilted 45° in the middle, planar on top, with depths that depend on
# the local total thickness (a table, as measured by SEM). The strip is
# 20 mm × 5 mm, 35 → 15 µm thick, clamped at its thick end and heated from
# 19 °C to 100 °C through the network's glass transition near 65 °C.
#
# **The material curves and ply depths are representative, not measured**:
# the seed shows the trends but does not list the numbers. They are plain
# CSV files in `demos/proboscis/`; replace them with your own (DMA moduli,
# free thermal strains, SEM depths) and run again.
#
# This demo shows how to
#
# - read a scene file whose material and ply fractions come from CSV tables,
# - solve it with `lcfilm.solve`, keeping every step's centerline,
# - print the turns and the local radius of curvature r_c against
#   temperature (the seed's Fig. 3.8 trend), next to a laminate-theory
#   estimate,
# - plot the turns, r_c and side views of the rolling strip,
# - draw the deformed film coloured by its per-point curvature at three
#   temperatures (the seed's Fig. 3.6) from the results directory.
#
# Set `LCFILM_FAST=1` for a quick, coarse run (the test suite does).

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
from lcfilm.post.metrics import windowed_curvature  # noqa: E402
from lcfilm.validation.analytical import layered_strip_turns  # noqa: E402

FAST = os.environ.get("LCFILM_FAST", "") not in ("", "0")
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path("demos").resolve()
output = Path("output")
rank0 = MPI.COMM_WORLD.rank == 0
lcfilm.configure_logging(quiet=True)
# -

# ## The scene
#
# `proboscis_roll.toml` holds the geometry, the three plies (each with a
# `fraction = { file = ..., column = ... }` table against thickness), the
# tabulated material and the temperature programme. Its fidelity is
# `balanced`; the fast mode switches to `fast`.

scene = lcfilm.Scene.from_toml(HERE / "proboscis_roll.toml")
if FAST:
    scene = replace(scene, model=replace(scene.model, fidelity="fast"))
if rank0:
    for h in (0.015, 0.025, 0.035):
        shares = ", ".join(f"{f:.2f}" for f in scene.ply_fractions_at(h))
        print(f"ply fractions at {1000 * h:.0f} µm (homeotropic, tilted, planar): {shares}")

# ## Solve
#
# The continuation takes temperature steps and would hand over to
# arc-length continuation if they stalled (they do not here).
# `keep_shapes=True` keeps the deformed centerline of every converged step.

result = lcfilm.solve(scene, out=output / "proboscis_roll", keep_shapes=True)
assert result.completed, result.message

# ## Turns and r_c against temperature
#
# r_c is the local radius of curvature: the reference-arc-length derivative
# of the centerline's rotation, averaged over ±1 mm, at a quarter, half and
# three quarters of the length (thickness 30, 25, 20 µm). The laminate
# estimate integrates the beam-theory curvature of the local three-ply
# stack along the strip.

stations = np.array([0.25, 0.5, 0.75]) * scene.geometry.length
thickness = scene.geometry.thickness.evaluate(stations, 0 * stations)
rows = []
for record, shape in zip(result.steps[1:], result.shapes[1:]):
    T = record["temperature"]
    radius = 1.0 / windowed_curvature(shape, stations, 1.0)
    rows.append((T, record["turns"], layered_strip_turns(scene, T), *radius))
if rank0:
    heads = "  ".join(f"r_c {1000 * h:.0f} µm" for h in thickness)
    print(f"{'T °C':>6}  {'turns':>6}  {'laminate':>8}  {heads}")
    for T, turns, estimate, *radius in rows:
        print(f"{T:6.1f}  {turns:6.3f}  {estimate:8.3f}  " + "  ".join(f"{r:11.3f}" for r in radius))
    final = result.final
    print(f"{scene.name}: {final['turns']:.3f} turns at {final['temperature']:.0f} °C, {result.dofs} DOFs, "
          f"{len(result.steps) - 1} steps, {result.wall_time_s:.0f} s"
          + (f"; passes through itself from {result.self_intersection:.1f} °C" if result.self_intersection
             else "; the coils stay clear of each other"))

# ## Plot
#
# Left: turns against temperature, the glass transition marked. Middle: r_c
# at the three stations (it falls steeply through the transition, where the
# strains accelerate, and is smallest at the thin end). Right: side views of
# the centerline (x–z) at a few temperatures.

if rank0:
    output.mkdir(exist_ok=True)
    table = np.array(rows)
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(14, 4.2))
    ax1.plot(table[:, 0], table[:, 1], "o-", label="lcfilm")
    ax1.plot(table[:, 0], table[:, 2], "--", color="grey", label="laminate estimate")
    ax1.axvline(65.0, color="k", lw=0.6, ls=":")
    ax1.set(xlabel="temperature (°C)", ylabel="turns", title="rolling")
    ax1.legend()
    for k, h in enumerate(thickness):
        ax2.semilogy(table[:, 0], table[:, 3 + k], "o-", label=f"{1000 * h:.0f} µm")
    ax2.axvline(65.0, color="k", lw=0.6, ls=":")
    ax2.set(xlabel="temperature (°C)", ylabel="r_c (mm)", title="local radius of curvature")
    ax2.legend(title="local thickness")
    picks = np.unique(np.linspace(1, len(result.shapes) - 1, min(4, len(result.shapes) - 1)).astype(int))
    for i in picks:
        p = result.shapes[i].position
        ax3.plot(p[:, 0], p[:, 2], label=f"{result.steps[i]['temperature']:.0f} °C")
    ax3.set(xlabel="x (mm)", ylabel="z (mm)", title="side view", aspect="equal")
    ax3.legend()
    fig.tight_layout()
    fig.savefig(output / "proboscis_roll.png", dpi=120)
    print(f"wrote {output / 'proboscis_roll.png'}")

# ## The deformed film, coloured by curvature
#
# Every written step in `output/proboscis_roll/film.pvd` (and `film_p2.pvd`)
# carries `curvature` per cell: the principal curvature of larger
# magnitude, 1/r_c in 1/mm, positive when bending towards +z, along with
# `gaussian_curvature`, the director, the ply and the temperature (open it in
# ParaView, *Warp By Vector* on `displacement`, colour by `curvature`).
# `lcfilm.post.pictures.render` draws chosen steps off-screen with pyvista, on one
# colour scale; here three temperatures, side by side: the roll tightens
# towards the thin end.

if rank0:
    from PIL import Image

    from lcfilm.post.pictures import render

    pictures = render(output / "proboscis_roll", wanted=[45.0, 70.0, 100.0], field="curvature", size=(900, 700))
    images = [Image.open(p).convert("RGB") for p in pictures]
    sequence = Image.new("RGB", (sum(i.width for i in images), max(i.height for i in images)), "white")
    x = 0
    for image in images:
        sequence.paste(image, (x, 0))
        x += image.width
    sequence.save(output / "proboscis_roll_sequence.png")
    print(f"wrote {output / 'proboscis_roll_sequence.png'} from {', '.join(p.name for p in pictures)}")
