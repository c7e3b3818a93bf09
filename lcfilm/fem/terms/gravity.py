"""Gravity: the body force ρ g, ramped by the load factor in a static solve."""

from __future__ import annotations

import numpy as np
import ufl

from . import Context


class GravityLoad:
    name = "gravity"

    def __init__(self, section, context: Context):
        self.c = context
        self.g = ufl.as_vector([float(v) for v in section.g])
        self.magnitude = float(np.linalg.norm(section.g))

    def body_force(self):
        return self.c.load_factor * self.c.density * self.g

    def residual(self) -> ufl.Form:
        return -ufl.dot(self.body_force(), self.c.vector(self.c.v)) * self.c.dx

    def jacobian(self):
        return None  # a dead load: no stiffness

    def energies(self) -> dict:
        # Potential of the weight, zero in the reference state.
        work = ufl.dot(self.body_force(), self.c.vector(self.c.u))
        return {"gravity_energy": -self.c.energy_factor * work * self.c.dx}

    def quantities(self) -> dict:
        # The weight's component against g, for balances (a film on the plate: contact force = weight).
        unit = self.g / self.magnitude
        return {"weight": self.c.energy_factor * ufl.dot(self.body_force(), unit) * self.c.dx}
