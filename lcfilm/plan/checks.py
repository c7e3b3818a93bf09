"""Warnings about valid scenes that the model may not answer well (``lcfilm check`` and ``run`` print them).

The model is large-rotation, *small-strain*: St Venant–Kirchhoff with a Green–Lagrange eigenstrain.
Above a mismatch |ε∥ − ε⊥| of 10 % its answer depends on modelling choices as much as on the data:
the Green–Lagrange and logarithmic readings of one measured strain differ by ε/2 relative (5 % at
10 %), the finite-strain laminate already lies 1.6 % from Timoshenko at 3.2 %, and St Venant–Kirchhoff
softens in compression (its nominal stress peaks at a stretch of 1/√3, a strain of −42 %). So the
threshold is 10 %, stated in every warning.
"""

from __future__ import annotations

import numpy as np

from ..scene import Scene, SceneError
from .heat_exchange import time_constants

SMALL_STRAIN_LIMIT = 0.10
# A solid model of a slender film has a tangent whose condition number grows as (L/h)⁴ (through-thickness
# stiffness against the film's global bending): measured 1e17 at L/h = 10⁴, beyond what LU in double
# precision resolves. Splay strips 2 µm thick (section, ΔT = 1 K) solved right (−0.8 %) at L/h = 2000
# and failed from 2500 on, one of them "converging" to a quarter of the right turns. So the models
# refuse a film more slender than this.
SLENDERNESS_LIMIT = 2000.0


# The shell's tangent has a condition number of about 12 (L/h)² (L/h_e)² (L the span, h_e the cell size), and
# Newton resolves its bending below (L/h)(L/h_e) = 4e6: every strip so measured rolled right, and erratically
# not from 5e6 on, one of them "converging" 5 % off (docs/notes/shell.md, benchmarks/shell.py --window).
SHELL_WINDOW = 4e6


def check_shell_window(scene: Scene, size: float) -> None:
    """Refuse a shell whose cells are too fine for its slenderness: past the window Newton's answer is lost to
    round-off."""
    ratio = slenderness(scene, "shell")
    span = ratio * scene.geometry.thickness.minimum()
    if ratio * span / size > SHELL_WINDOW:  # size: the smallest the mesh is asked for
        coarsest = ratio * span / SHELL_WINDOW
        key = "model.size" if scene.model.size is not None else "model.fidelity"
        raise SceneError(key, f"the shell's cells ({size:.3g} mm) are too fine for a film this slender (span "
                         f"{span:.4g} mm, {ratio:.4g} thinnest thicknesses): (span/h)(span/size) = "
                         f"{ratio * span / size:.3g} is above {SHELL_WINDOW:g}, past which the shell's tangent "
                         f"loses its bending to round-off (docs/notes/shell.md). Expected a cell size of at "
                         f"least {coarsest:.3g} mm (model.size, or a coarser model.fidelity), or a shorter "
                         "piece of the film")


def largest_mismatch(scene: Scene) -> tuple[float, float]:
    """(largest |ε∥ − ε⊥| over the plies and the temperature programme, the temperature where it occurs)."""
    temps = np.linspace(*scene.temperature.span, 41)
    best = (0.0, float(scene.temperature.start))
    for i in range(len(scene.plies)):
        material = scene.ply_material(i)
        for T in temps:
            par, perp = material.strains(float(T))
            best = max(best, (abs(par - perp), float(T)))
    return best


def slenderness(scene: Scene, model: str) -> float:
    """Largest in-plane dimension the model holds (the section: the length) over the thinnest thickness."""
    g = scene.geometry
    if g.is_strip:  # a ring's strip: its length (a closed ring's softest mode is shorter, so this errs safe)
        span = g.length if model == "section" else max(g.length, g.width)
    elif g.shape == "polygon":
        v = np.array(g.vertices)
        span = float(np.ptp(v[:, 0]) if model == "section" else np.ptp(v, axis=0).max())
    else:
        span = 2.0 * g.radius
    return span / g.thickness.minimum()


def check_model_limits(scene: Scene, model: str, shell_failed: tuple[str, ...] = ()) -> None:
    """Refuse, with the reason, a scene the solid models cannot resolve in double precision (``shell_failed``:
    why the shell does not hold it either, if it does not)."""
    ratio = slenderness(scene, model)
    if ratio > SLENDERNESS_LIMIT:
        shell = ("model.kind = 'shell' (which 'auto' picks for such a film where the shell holds the scene)"
                 if not shell_failed else "the shell, once it holds the scene (it does not now: "
                 + "; ".join(shell_failed) + ")")
        raise SceneError("geometry.thickness", f"the film is too slender for a solid model: its span over its "
                         f"thinnest thickness is {ratio:.4g}, above {SLENDERNESS_LIMIT:g}. The stiffness matrix's "
                         f"condition number grows as (span/thickness)⁴ and its bending is then lost to round-off "
                         f"(measured: wrong or no convergence from 2500 on). Expected {shell}, a shorter piece of "
                         f"the film (a strip's curvature is set by its local stack), or a thicker one")


def scene_warnings(scene: Scene) -> list[str]:
    mismatch, at = largest_mismatch(scene)
    warnings = []
    if mismatch > SMALL_STRAIN_LIMIT:
        warnings.append(f"the eigenstrain mismatch |ε∥ − ε⊥| reaches {100 * mismatch:.3g} % (at T = {at:.4g} °C), "
                        f"beyond the small-strain regime of this model ({100 * SMALL_STRAIN_LIMIT:.0f} %): the "
                        "strain measure and St Venant–Kirchhoff's compression behaviour then change the answer as "
                        "much as the data do")
    warnings += _heat_exchange_warnings(scene)
    warnings += _hot_plate_rule_warnings(scene)
    return warnings


def _hot_plate_rule_warnings(scene: Scene) -> list[str]:
    """The seed's rule without a lag: every change of the contact set is a jump in temperature, the thermal
    shocks that made the triangle and the square chatter on it and the parallelogram too costly to run."""
    programme = scene.temperature
    if programme.kind != "hot-plate" or programme.lag is not None or scene.dynamics is None:
        return []
    jump = max(abs(t - programme.far) for t in programme.plate_span)
    return [f"temperature.kind = 'hot-plate' without a lag is instantaneous: a cell that enters or leaves the "
            f"contact set jumps in temperature at once, by up to {jump:.3g} K × its "
            f"width / {programme.distance:.3g} mm, and a film can chatter on the plate with tiny steps "
            "(docs/notes/hot_plate.md); temperature.lag = τ (s) has each cell follow the rule over τ instead"]


def _heat_exchange_warnings(scene: Scene) -> list[str]:
    """A heat-exchange run shorter than a lifted film's cooling time in the air: its lifted parts are then
    still near their initial temperature at the end (the seed's rocking triangle had its tips at 33 °C)."""
    if scene.temperature.kind != "heat-exchange" or scene.dynamics is None:
        return []
    density = min(scene.ply_material(i).density for i in range(len(scene.plies)))
    touching, in_air = time_constants(scene.temperature, density, scene.geometry.thickness.minimum())
    if scene.dynamics.end_time >= in_air:
        return []
    cooled = 1.0 - np.exp(-scene.dynamics.end_time / in_air)
    return [f"dynamics.end_time = {scene.dynamics.end_time:.4g} s is shorter than the lifted film's cooling time in "
            f"the air, ρ c h / h_air = {in_air:.3g} s (the part on the plate follows the plate in {touching:.3g} s): a "
            f"lifted part cools by at most {100 * cooled:.2g} % of its difference from the air's temperature "
            f"({scene.temperature.air:.4g} °C) by the end, so the motion is the film's answer to its first heating, "
            "not to a thermal gradient the lifted parts have had time to take"]
