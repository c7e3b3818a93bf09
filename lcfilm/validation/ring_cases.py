"""Rings (``geometry.shape = "ring"``) with known answers: the bending energy of closing a straight strip, and a
ring resting on the plate under its own weight (Roark's ring supported at its base, loaded by its weight:
the vertical diameter shortens by (π²/4 − 2) q R⁴ / B, the horizontal one grows by 0.4292 q R⁴ / B, with q the
weight per length and B = E w h³ / 12, at ν = 0 and small q R³ / B). ``tests/test_ring.py`` asserts them."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..scene import Contact, Director, Geometry, Gravity, Material, Model, Output, Scene, Temperature, Thickness

VERTICAL = math.pi**2 / 4 - 2  # Roark: the vertical diameter's shortening per q R⁴ / B
HORIZONTAL = 0.4292  # … and the horizontal one's growth


@dataclass(frozen=True)
class RingCase:
    scene: Scene
    radius: float  # R = L / 2π, the mid-thickness's
    bending_stiffness: float  # B = E w h³ / 12 (N mm²)
    weight_per_length: float  # q = ρ g w h (N/mm)

    @property
    def closing_energy(self) -> float:
        """½ B (1/R)² L = 2π² B / L: the bending energy of closing the straight strip (N mm)."""
        return 2.0 * math.pi**2 * self.bending_stiffness / self.scene.geometry.length

    @property
    def sag_scale(self) -> float:
        """q R⁴ / B (mm): the diameters' changes under the ring's weight, per Roark's coefficients."""
        return self.weight_per_length * self.radius**4 / self.bending_stiffness

    @property
    def load_ratio(self) -> float:
        """q R³ / B: small for the linear answer to hold."""
        return self.sag_scale / self.radius


def elastic_ring(radius: float = 5.0, thickness: float = 0.05, width: float = 2.0, modulus: float = 1000.0,
                 density: float = 1.2e-9, resting: bool = True, **model) -> RingCase:
    """A uniform elastic ring (ν = 0, no eigenstrain) of mid-thickness radius ``radius``; ``resting``: on the
    plate under gravity, with markers at its bottom, top and sides (mid-thickness), else free and unloaded."""
    length = 2.0 * math.pi * radius
    bottom = 0.5 * length
    markers = ((bottom, 0.0), (0.0, 0.0), (0.25 * length, 0.0), (0.75 * length, 0.0))  # bottom, top, left, right
    material = Material(E_parallel=modulus, E_perpendicular=modulus, nu_parallel=0.0, nu_perpendicular=0.0,
                        alpha_parallel=0.0, alpha_perpendicular=0.0, density=density)
    scene = Scene(name="resting ring" if resting else "closed ring",
                  geometry=Geometry(shape="ring", length=length, width=width,
                                    thickness=Thickness(kind="uniform", value=thickness), bottom=bottom),
                  director=Director(profile="uniform", tilt=0.0), material=material,
                  temperature=Temperature(start=20.0, end=20.0), model=Model(**{"kind": "section", **model}),
                  output=Output(markers=markers), gravity=Gravity() if resting else None,
                  contact=Contact() if resting else None)
    return RingCase(scene=scene, radius=radius, bending_stiffness=modulus * width * thickness**3 / 12.0,
                    weight_per_length=density * 9810.0 * width * thickness)

