"""Scenes for ``[model] kind = "shell"`` past the solid models' slenderness limit, each with its analytical
turns: Timoshenko's bilayer and the splay's 12 Δε / (π² h) on a 2 µm strip 20 mm long (10⁴ thicknesses), and
a tenfold taper's log spiral (2 400 thinnest thicknesses). ``tests/test_shell_scene.py`` asserts them and
``benchmarks/shell_scenes.py`` measures them at each fidelity. And a free three-ply square (``three_ply_square``)
whose corner heights the shell and the 3D model are compared on (``benchmarks/shell_square.py``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..plan.laminate import principal, stack_response
from ..scene import Geometry, Material, Model, Output, Ply, Scene, Solver, Supports, Temperature, Thickness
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


SQUARE_CORNERS = ((0.0, -5.0), (10.0, -5.0), (10.0, 5.0), (0.0, 5.0))
SQUARE_CENTRE = ((5.0, 0.0), (4.5, 0.0), (5.5, 0.0), (5.0, -0.5), (5.0, 0.5))  # the centre and four points
# half a millimetre from it, which fix the tangent plane there


def three_ply_square(delta_T: float = 5.0, angle: float = 30.0, thickness: float = 0.02, **model) -> Scene:
    """A free 10 × 10 mm film, 20 µm thick, of the hot-plate triangle's three plies (homeotropic at the bottom,
    45°, planar on top; stiffness isotropic), its planar director at ``angle`` to the edges, heated by
    ``delta_T`` (times thickness / 20 µm: a thinner film bends as much, ``thickness`` in mm). Across the
    director every ply expands alike, so the film's natural shape is a cylinder about the direction across
    it, developable and stress-free but for the plies' own mismatch: no bifurcation, and corners at two
    heights (each pair across the centre alike). Markers: the four corners, then ``SQUARE_CENTRE``."""
    material = Material(E_parallel=1000.0, E_perpendicular=1000.0, nu_parallel=0.3, nu_perpendicular=0.3,
                        alpha_parallel=-9.0e-5, alpha_perpendicular=2.7e-4, reference_temperature=20.0)
    plies = tuple(Ply(fraction=f, tilt=t, angle=angle, index=i)
                  for i, (f, t) in enumerate(((1 / 3, 90.0), (1 / 3, 45.0), (1 / 3, 0.0))))
    return Scene(name="three-ply square", material=material, layers=plies,
                 geometry=Geometry(shape="rectangle", length=10.0, width=10.0,
                                   thickness=Thickness(kind="uniform", value=thickness)),
                 temperature=Temperature(start=20.0, end=20.0 + delta_T * thickness / 0.02), solver=Solver(),
                 supports=Supports(clamp="none"), output=Output(markers=SQUARE_CORNERS + SQUARE_CENTRE),
                 model=Model(**model))


def corner_heights(markers) -> np.ndarray:
    """The four corners' heights (mm) above the tangent plane at the centre, whatever rigid motion the free
    film's point constraints leave it in: the plane through the centre marker, normal to the plane fitted
    through the five ``SQUARE_CENTRE`` markers (on a cylinder through the centre their symmetric offsets
    tilt that fit by nothing). ``markers``: the deformed markers (9, 3)."""
    points = np.asarray(markers, dtype=float)
    near = points[4:9]
    normal = np.linalg.svd(near - near.mean(axis=0))[2][2]
    return (points[:4] - points[4]) @ (normal * np.sign(normal[2]))


def cylinder_corner_heights(scene: Scene) -> np.ndarray:
    """``corner_heights`` of the laminate's natural cylinder: the centre's curvature and mean strain of
    ``stack_response``, each marker carried onto the cylinder through the centre (its arc length along the
    curl, and across it, stretched by the mean strain). The edges' boundary layers (√(R h) wide) and the
    mid-surface's offset h/2 from the face the curvature is of, O(h κ) = 0.2 % here, are left out."""
    centre = np.array(SQUARE_CENTRE[0])
    response = stack_response(scene, centre[None, :], scene.temperature.end)
    values, vectors = principal(response.curvature)
    kappa, along = values[0, 0], vectors[0][:, 0]
    across = np.array([-along[1], along[0]])
    strain = response.membrane[0]
    offsets = np.array(SQUARE_CORNERS + SQUARE_CENTRE) - centre
    s = offsets @ along * (1.0 + along @ strain @ along)
    t = offsets @ across * (1.0 + across @ strain @ across)
    points = np.column_stack([np.sin(kappa * s) / kappa, t, (1.0 - np.cos(kappa * s)) / kappa])
    return corner_heights(points)
