"""What a finished (or stopped) run says about itself: warnings on what the model may not have resolved
(penetration of the plate, energy growth, time-step error), the motion of a film on a plate, and the
final shape fit. ``finish`` adds them all to the result."""

from __future__ import annotations

import logging

import numpy as np

from ..post.metrics import MidSurface, describe_shape
from ..post.motion import describe_motion
from ..solvers.energy import energy_balance
from .result import Result

logger = logging.getLogger(__name__)


def finish(result: Result, stepper, surface: MidSurface | None) -> None:
    """The diagnostics of a run that ended, however it ended (never in the way of its own outcome)."""
    problem = result.problem
    penetration_warning(result)
    if problem.inertia is not None and len(result.steps) > 1:
        energy_warning(result)
        step_error_warning(result, stepper)
    try:  # never in the way of the run's own outcome (or of Ctrl-C)
        result.motion = describe_motion(result.scene, result.steps, finished=result.status == "completed")
    except Exception as error:  # noqa: BLE001
        logger.warning("could not classify the motion: %s", error)
    if surface is not None and len(result.steps) > 1:
        result.steps[-1]["shape_fit"] = shape_fit(surface, problem)


ENERGY_GROWTH_BOUND = 1e-3  # of the run's largest energy, while the temperature holds still


def energy_growth(steps: list[dict]) -> float:
    """How much the total energy of a dynamic run grew over the steps in which nothing heated the film
    (the sum of its rises), relative to the run's largest kinetic, elastic or gravity energy."""
    def temperatures(record: dict) -> tuple:
        return tuple(record.get(k) for k in ("temperature", "temperature_min", "temperature_max"))

    rises = [b["total_energy"] - a["total_energy"] for a, b in zip(steps, steps[1:])
             if temperatures(a) == temperatures(b)]
    scale = max((abs(r.get(k, 0.0)) for r in steps for k in ("kinetic_energy", "energy", "gravity_energy")),
                default=0.0)
    return sum(max(rise, 0.0) for rise in rises) / scale if scale > 0 else 0.0


PENETRATION_BOUND = 0.01  # of the local thickness, at rest


def penetration_warning(result: Result) -> None:
    """Say so when the penalty let the film sink into the plate beyond its bound."""
    worst = max((r.get("penetration_ratio", 0.0) for r in result.steps), default=0.0)
    if worst > PENETRATION_BOUND:
        # Measured on the hot-plate films: on Gauss points the deepest nodes are corners a film stands on (the
        # turned-over triangle's apex tip 1.1 h down); on Lobatto's, a contact line narrower than a cell.
        if result.scene.geometry.shape == "ring":
            remedy = ("a ring rests on a line narrower than a cell, between two of the plate's points, and sinks "
                      "between them: a higher fidelity (or model.size) or a stiffer contact.penalty are the things "
                      "to try")
        elif result.discretisation.get("kind") == "shell":
            remedy = ("the shell's plate acts at the face's Gauss points, so a corner the film stands on goes "
                      "through: a smaller model.size (or a higher fidelity) or a stiffer contact.penalty are the "
                      "things to try")
        elif result.scene.contact.points == "gauss":
            remedy = ("the contact holds at the facets' interior points, so a corner the film stands on goes "
                      "through: contact.points = 'lobatto' holds the corners too; a higher fidelity or a stiffer "
                      "contact.penalty are the other things to try")
        else:
            remedy = ("a contact patch or line narrower than a cell is under-resolved: a higher fidelity (or "
                      "model.size) or a stiffer contact.penalty are the things to try")
        message = (f"the film penetrates the plate by up to {worst:.3g} of its thickness (bound "
                   f"{PENETRATION_BOUND:g}): {remedy}")
        result.warnings.append(message)
        logger.warning("warning: %s", message)


def energy_warning(result: Result) -> None:
    growth = energy_growth(result.steps)
    result.dynamics = {"energy_growth": growth, "energy_balance": energy_balance(result.steps)}
    if growth > ENERGY_GROWTH_BOUND:
        # The shell's energy-momentum stress is the membrane's: its bending is not conserved exactly at ρ∞ = 1
        # (a swinging cantilever: 0.4 % on steps of a 40th of its period; docs/notes/shell.md).
        remedy = ("smaller steps (dynamics.max_step)" if result.scene.dynamics.rho_infinity == 1.0
                  else "take dynamics.rho_infinity = 1 or smaller steps")
        message = (f"the total energy grew by {growth:.3g} of the run's largest energy while the temperature held "
                   f"still (bound {ENERGY_GROWTH_BOUND:g}): {remedy}")
        result.warnings.append(message)
        logger.warning("warning: %s", message)


def step_error_warning(result: Result, stepper) -> None:
    record = stepper.error_record()
    result.dynamics.update(record)
    if (not record["adaptive_steps"] and stepper.error_counts
            and record["largest_step_error_mm"] > record["step_error_tolerance_mm"]):
        message = (f"the fixed time steps left a local error estimate of up to {record['largest_step_error_mm']:.3g} "
                   f"mm, above dynamics.step_error × √area = {record['step_error_tolerance_mm']:.3g} mm: the motion is "
                   "not resolved in time; take smaller steps, or let them adapt (dynamics.max_step > time_step)")
        result.warnings.append(message)
        logger.warning("warning: %s", message)


def shape_fit(surface: MidSurface, problem) -> dict:
    """``final.shape_fit``; a fit that fails costs the run nothing but says why."""
    try:
        return describe_shape(surface, problem.u)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as error:
        logger.warning("no shape fit: %s", error)
        return {"kind": None, "message": str(error)}
