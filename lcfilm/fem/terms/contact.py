"""Contact with a rigid plate z = plane, on every face of the film, by a penalty; Coulomb friction in dynamics.

With p = plane − z the penetration of a deformed surface point, the plate pushes back along +z with
the pressure k f(p). A static solve takes the plain ramp f = ⟨p⟩₊, its tangent k wherever p ≥ 0:
the semi-smooth Newton holds a film lying on the plate from its first iteration and settles the
heavy elastica in a few. A dynamic step takes a C¹ ramp: 0 for p ≤ 0, p²/(4ε) up to 2ε, p − ε
beyond. Measured on a 30 mm triangle lying on the plate and heated: with the plain ramp Newton
flipped points in and out of contact and did not converge in 30 iterations at any step down to
25 µs; with ε = 10⁻³ of the thinnest thickness it converges (6–15 iterations). ε keeps the
penetration within its 1 % bound (with the soft first slope below, a film at rest sinks by about
0.7ε, 7 × 10⁻⁴ of its thickness);
a ramp centred on p = 0 instead pushed a film lying on the plate up with a thousand times its
weight. The smooth ramp's zero slope at p = 0 would leave a static free film's tangent singular,
hence the plain one there.

``penalty = "auto"`` takes k = 10⁻³ E/h (E the smallest modulus, h the thinnest thickness): a
thousandth of the film's own through-thickness stiffness, soft enough to leave the tangent's
conditioning alone, and stiff enough that a film resting on the plate sinks by ρ g h / k, about
10⁻⁷ of its thickness (the run reports the largest penetration it finds).

A dynamic step under gravity with the auto penalty adds a soft first slope: the law is
k_s f(p) + (k − k_s) f(p − 10ε) with k_s ε = 8 ρ g h. Measured on the 30 mm triangle lying on the plate:
with k alone a film at rest sinks only 2√(ε ρ g h / k) ≈ 0.03 ε, deep in the ramp's quadratic start
where its slope vanishes. Each Newton step first threw the touching points to p ≈ ε, and Newton on
p²/(4ε) only halves p per iteration: the residual fell by ¼ per iteration whatever ε or ρ∞, 10.75
iterations a step, steps of 50 µs. With the soft slope a film at rest sits at p ≈ 0.7ε, where the slope
is a third of k_s, and Newton converges quadratically again. The soft slope carries up to 72 ρ g h
within 10ε (the at-rest bound, 1 % of the thickness): a film lying on the plate, or a contact line
carrying its lifted parts. Beyond 10ε the full penalty k takes heavier patches and impacts, which may
still exceed the bound (the run warns). Triangle, 3 ms: 20 steps and 99 s instead of 57
and 263 s. Variants measured and not taken: the soft slope alone, 7 steps, but a film standing on a
small patch sank to 5–40 % of its thickness; the full penalty from 30ε, 12 steps, patches at 3–9 %;
from 4ε, 35 steps (contact lines sat on the second ramp's start, nearly flat next to k).
The law stays convex, so the argument below (an impact only loses energy) holds.

Friction (``friction`` μ > 0, dynamics only) is Coulomb's, regularised by the slip rate: the traction
−μ P(p) ṡ/√(|ṡ|² + v_ε²), P the contact pressure, ṡ = (u_{n+1} − u_n)_t / Δt the in-plane slip rate
and v_ε = ``slip_speed``; the full μ P opposes slip faster than v_ε, so a film that should stick creeps at about v_ε.

In a dynamic step the plate acts on the step's end point u_{n+1}, not on the generalized mid-point:
for a convex contact energy Φ that work, ∇Φ(u_{n+1})·Δu, is at least Φ(u_{n+1}) − Φ(u_n), so an impact
can only lose energy. Evaluated at the mid-point, a strip dropped 0.5 mm bounced back to 1.5 times
its height (measured: the contact switched on inside steps and did net positive work).
"""

from __future__ import annotations

import numpy as np
import ufl

from . import Context

AUTO_PENALTY = 1e-3
SMOOTHING = 1e-3  # ε of the ramp, per thinnest thickness
REST_RAMP = 8.0  # dynamics under gravity: the first slope k_s, with k_s ε = REST_RAMP ρ g h …
STIFF_ONSET = 10.0  # … up to this many ε (1 % of the thickness: the at-rest bound), then the full penalty


class PlateContact:
    name = "contact"

    def __init__(self, section, context: Context):
        self.c = context
        self.plane = float(section.plane)
        # The smooth ramp in time steps, and in the static start of a dynamic run (run.settle), so that it is at
        # rest under the law the steps then use.
        smooth = context.u_previous is not None or context.dynamic_contact
        self.smoothing = SMOOTHING * context.reference_thickness if smooth else 0.0
        if section.penalty == "auto":
            self.penalty = AUTO_PENALTY * context.stiffness / context.reference_thickness
        else:
            self.penalty = float(section.penalty)
        # Dynamics under gravity: a soft first slope, so that a film at rest sits on the ramp where its
        # slope is well away from zero (see the module's docstring); the full penalty from STIFF_ONSET ε.
        self.rest_penalty = self.penalty
        scene = context.scene
        if self.smoothing > 0.0 and scene.gravity is not None and section.penalty == "auto":
            density = max(scene.ply_material(i).density for i in range(len(scene.plies)))
            weight = density * float(np.linalg.norm(scene.gravity.g)) * context.reference_thickness
            self.rest_penalty = min(self.penalty, REST_RAMP * weight / self.smoothing)
        self.friction = float(section.friction) if context.u_previous is not None else 0.0
        self.slip_speed = float(section.slip_speed)

    def _depth(self):
        return self.plane - self.c.position[2]

    def _laws(self):
        """(stiffness, onset) pairs whose ramps sum to the contact law."""
        if self.rest_penalty == self.penalty:
            return ((self.penalty, 0.0),)
        return ((self.rest_penalty, 0.0), (self.penalty - self.rest_penalty, STIFF_ONSET * self.smoothing))

    def _ramp(self, p):
        """f(p): the pressure per unit penalty of one ramp."""
        eps = self.smoothing
        if eps == 0.0:
            return ufl.max_value(p, 0.0)
        return ufl.conditional(ufl.le(p, 0.0), 0.0, ufl.conditional(ufl.ge(p, 2.0 * eps), p - eps, p**2 / (4.0 * eps)))

    def _ramp_slope(self, p):
        eps = self.smoothing
        if eps == 0.0:  # active where the surface touches or penetrates: held from the first iteration
            return ufl.conditional(ufl.ge(p, 0.0), 1.0, 0.0)
        return ufl.conditional(ufl.le(p, 0.0), 0.0, ufl.conditional(ufl.ge(p, 2.0 * eps), 1.0, p / (2.0 * eps)))

    def _ramp_potential(self, p):
        """Φ(p) = ∫ f: the energy per unit penalty and area of one ramp."""
        eps = self.smoothing
        if eps == 0.0:
            return 0.5 * ufl.max_value(p, 0.0) ** 2
        return ufl.conditional(ufl.le(p, 0.0), 0.0, ufl.conditional(
            ufl.ge(p, 2.0 * eps), 0.5 * (p - eps) ** 2 + eps**2 / 6.0, p**3 / (12.0 * eps)))

    def pressure(self):
        p = self._depth()
        return sum(k * self._ramp(p - onset) for k, onset in self._laws())

    def _pressure_slope(self):
        p = self._depth()
        return sum(k * self._ramp_slope(p - onset) for k, onset in self._laws())

    def _potential(self):
        p = self._depth()
        return sum(k * self._ramp_potential(p - onset) for k, onset in self._laws())

    def _slip_rate(self):
        """The in-plane slip rate over the step, (u_{n+1} − u_n)_t / Δt (mm/s)."""
        c = self.c
        slip = (c.vector(c.u_end) - c.vector(c.u_previous)) / c.time_step
        return ufl.as_vector([slip[0], slip[1]])

    def _friction_residual(self) -> ufl.Form:
        """μ k f(p) ṡ/√(|ṡ|² + v_ε²) · v_t: the traction opposing slip, in the residual's sign."""
        c, rate = self.c, self._slip_rate()
        direction = rate / ufl.sqrt(ufl.dot(rate, rate) + self.slip_speed**2)
        test = c.vector(c.v)
        return self.friction * self.pressure() * ufl.dot(direction, ufl.as_vector([test[0], test[1]])) * c.ds

    def residual(self) -> ufl.Form:
        normal = -self.pressure() * self.c.vector(self.c.v)[2] * self.c.ds
        return normal + self._friction_residual() if self.friction > 0.0 else normal

    def jacobian(self) -> ufl.Form:
        stiffness = self.c.end_scale * self._pressure_slope()
        normal = stiffness * self.c.vector(self.c.du)[2] * self.c.vector(self.c.v)[2] * self.c.ds
        if self.friction == 0.0:
            return normal
        return normal + ufl.derivative(self._friction_residual(), self.c.u, self.c.du)

    def power(self) -> dict:
        """Friction's power at a converged step: μ k f(p) |ṡ|² / √(|ṡ|² + v_ε²) (solvers.energy)."""
        if self.friction == 0.0 or self.c.u_previous is None:
            return {}
        rate = self._slip_rate()
        slip = ufl.dot(rate, rate) / ufl.sqrt(ufl.dot(rate, rate) + self.slip_speed**2)
        return {"friction_power": self.c.energy_factor * self.friction * self.pressure() * slip * self.c.ds}

    def energies(self) -> dict:
        return {"contact_energy": self.c.energy_factor * self._potential() * self.c.ds}

    def quantities(self) -> dict:
        c = self.c
        touching = ufl.conditional(ufl.gt(self._depth(), 0.0), 1.0, 0.0)
        # The pressure's first moments about the reference origin: with the force, the centre of pressure, the
        # material point of the film the plate's push acts through (FilmProblem.term_values).
        reference = c.reference_position
        return {"contact_force": c.energy_factor * self.pressure() * c.ds,
                "contact_area": c.energy_factor * touching * c.ds,
                "contact_moment_x": c.energy_factor * reference[0] * self.pressure() * c.ds,
                "contact_moment_y": c.energy_factor * reference[1] * self.pressure() * c.ds}

