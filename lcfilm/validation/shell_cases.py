"""Scenes for ``[model] kind = "shell"`` past the solid models' slenderness limit, each with its analytical
turns: Timoshenko's bilayer and the splay's 12 Δε / (π² h) on a 2 µm strip 20 mm long (10⁴ thicknesses), and
a tenfold taper's log spiral (2 400 thinnest thicknesses). ``tests/test_shell_scene.py`` asserts them and
``benchmarks/shell_scenes.py`` measures them at each fidelity."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..plan.laminate import stack_response
from ..scene import Model, Scene, Thickness
from .analytical import splay_curvature, tapered_spiral_rotation, timoshenko_curvature
from .shell_strip import MISMATCH_PER_KELVIN, MODULUS_RATIO, bilayer
from .suite import splay_scene

THICKNESS = 2e-3  # mm


@dataclass(frozen=True)
class ShellCase:
    name: str
    scene: Scene
    turns: float  # the analytical answer
    reference: str  # what it is


def rolled_bilayer(thickness: float = THICKNESS, turns: float = 0.8, **model) -> ShellCase:
    """The seed's bilayer (modulus ratio 2), 20 mm × 5 mm, clamped at x = 0, heated until laminate theory
    rolls it ``turns``; against Timoshenko's curvature."""
    probe = bilayer(thickness, 1.0)
    per_kelvin = stack_response(probe, np.zeros((1, 2)), probe.temperature.end).curvature[0, 0, 0]
    delta_T = turns * 2 * math.pi / probe.geometry.length / per_kelvin
    scene = replace(bilayer(thickness, delta_T), model=Model(kind="shell", **model))
    kappa = float(timoshenko_curvature(thickness, MISMATCH_PER_KELVIN * delta_T, 1.0, MODULUS_RATIO))
    return ShellCase("bilayer", scene, kappa * scene.geometry.length / (2 * math.pi), "Timoshenko")


def slender_splay(thickness: float = THICKNESS, delta_T: float = 1.0, **model) -> ShellCase:
    """A 90° → 0° splay strip, 20 mm × 5 mm, clamped at x = 0; against 12 Δε / (π² h)."""
    scene = replace(splay_scene("slender splay", thickness, delta_T), model=Model(**model))
    par, perp = scene.material.strains(scene.temperature.end)
    kappa = float(splay_curvature(par - perp, thickness))
    return ShellCase("splay", scene, kappa * scene.geometry.length / (2 * math.pi), "12 Δε / (π² h)")


def tapered_splay(length: float = 4.8, thick: float = 0.02, thin: float = THICKNESS, delta_T: float = 1.0,
                  **model) -> ShellCase:
    """The splay strip tapered linearly from ``thick`` at the clamp to ``thin`` at its tip; against the log
    spiral, the local splay curvature integrated along it."""
    scene = splay_scene("tapered splay", thin, delta_T)
    taper = Thickness(kind="linear", start=thick, end=thin, start_point=(0.0, 0.0), end_point=(length, 0.0))
    scene = replace(scene, geometry=replace(scene.geometry, length=length, width=length / 4, thickness=taper),
                    model=Model(**model))
    par, perp = scene.material.strains(scene.temperature.end)
    coefficient = 12.0 * abs(par - perp) / math.pi**2
    turns = tapered_spiral_rotation(coefficient, length, thick, thin) / (2 * math.pi)
    return ShellCase("taper", scene, float(turns), "log spiral")
