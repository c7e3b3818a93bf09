"""Inertia and Rayleigh damping, written for the generalized-α method (Chung & Hulbert 1993).

The Newton unknown of a time step is the displacement at the generalized mid-point,
w = u_{n+1−αf} = (1 − αf) u_{n+1} + αf u_n, so every static term (elasticity with its mixed
Jacobian, gravity, contact) is evaluated on w by its own unchanged form. From w:

    u_{n+1} = (w − αf u_n) / (1 − αf)
    a_{n+1} = (u_{n+1} − u_n − Δt v_n) / (β Δt²) − (1 − 2β)/(2β) a_n
    v_{n+1} = v_n + Δt ((1 − γ) a_n + γ a_{n+1})

and the balance M a_{n+1−αm} + C v_{n+1−αf} + R(w) = 0 holds with x_{n+1−α} = (1 − α) x_{n+1} + α x_n
and C = α_M M + β_K K(w) (Rayleigh; K the material part of the elastic tangent). With ρ∞ the spectral radius at infinite
frequency: αm = (2ρ∞ − 1)/(ρ∞ + 1), αf = ρ∞/(ρ∞ + 1), γ = ½ − αm + αf, β = ¼ (1 − αm + αf)².

The elastic stress takes the generalized energy-momentum form (Simo & Tarnow 1992; Kuhl & Crisfield
1999): the strain in it is (1 − αf) E_{n+1} + αf E_n, not E(w). For St Venant–Kirchhoff that is
E(w) + ½ αf (1 − αf) ΔHᵀΔH (ΔH the step's displacement gradient), and with ρ∞ = 1 the step then
conserves kinetic + elastic energy exactly. Plain generalized-α does not: measured on a bilayer
cantilever after a 0.1 K step, its energy wandered by 10 % of the kinetic energy within 10 periods and
at 1 K it blew up (stiff membrane modes exchanging energy through the geometric nonlinearity).
"""

from __future__ import annotations

import dolfinx.fem
import ufl

from ..kinematics import green_lagrange_second_variation, green_lagrange_variation
from . import Context


def alpha_parameters(rho_infinity: float) -> dict[str, float]:
    alpha_m = (2.0 * rho_infinity - 1.0) / (rho_infinity + 1.0)
    alpha_f = rho_infinity / (rho_infinity + 1.0)
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (1.0 - alpha_m + alpha_f) ** 2
    return {"alpha_m": alpha_m, "alpha_f": alpha_f, "gamma": gamma, "beta": beta}


class Inertia:
    name = "inertia"

    def __init__(self, section, context: Context):
        c = self.c = context
        V = c.u.function_space
        self.settings = section
        self.parameters = alpha_parameters(section.rho_infinity)
        self.u_n = c.u_previous
        self.v_n = dolfinx.fem.Function(V, name="velocity")
        self.a_n = dolfinx.fem.Function(V, name="acceleration")
        self.dt = c.time_step  # shared with the terms that need it (friction's slip rate)
        p = self.parameters
        am, af, gamma, beta = p["alpha_m"], p["alpha_f"], p["gamma"], p["beta"]
        dt, w, u_n, v_n, a_n = self.dt, c.u, self.u_n, self.v_n, self.a_n
        u_new = (w - af * u_n) / (1.0 - af)
        a_new = (u_new - u_n - dt * v_n) / (beta * dt**2) - (1.0 - 2.0 * beta) / (2.0 * beta) * a_n
        v_new = v_n + dt * ((1.0 - gamma) * a_n + gamma * a_new)
        self.a_mid = (1.0 - am) * a_new + am * a_n
        self.v_mid = (1.0 - af) * v_new + af * v_n
        # d a_mid / dw and d v_mid / dw (scalars): the Jacobian's mass and damping shifts.
        self.shift_a = (1.0 - am) / (beta * dt**2 * (1.0 - af))
        self.shift_v = gamma / (beta * dt)
        self.mass_damping = float(section.damping_mass)
        self.stiffness_damping = float(section.damping_stiffness)

    def _mass(self, a, v):
        return self.c.density * ufl.dot(self.c.vector(a), self.c.vector(v)) * self.c.dx

    def _material_stiffness(self, rate):
        """β_K's K: the material part of the tangent, C : δE(rate) : δE(v) at w (its change with w left out of
        the Jacobian). Not the full tangent: a prestressed film's geometric stiffness is indefinite, and
        with it the damping fed energy in (measured: a curled bilayer strip flew off the plate)."""
        c = self.c
        H = c.grad(c.u)
        return ufl.inner(c.stress(green_lagrange_variation(H, c.grad(rate))),
                         green_lagrange_variation(H, c.grad(c.v))) * c.dx

    def _energy_momentum_strain(self):
        """½ αf (1 − αf) ΔHᵀΔH with ΔH = ∇(w − u_n)/(1 − αf): what E(w) lacks of the averaged strain."""
        af = self.parameters["alpha_f"]
        G = self.c.grad(self.c.u - self.u_n)
        return 0.5 * af / (1.0 - af) * G.T * G

    def residual(self) -> ufl.Form:
        c = self.c
        form = self._mass(self.a_mid + self.mass_damping * self.v_mid, c.v)
        if c.energy_momentum is not None:  # the shell's own correction (its stiffness damping is refused)
            return form + c.energy_momentum(self.u_n, self.parameters["alpha_f"])
        H, Hv = c.grad(c.u), c.grad(c.v)
        form = form + ufl.inner(c.stress(self._energy_momentum_strain()), green_lagrange_variation(H, Hv)) * c.dx
        if self.stiffness_damping:
            form = form + self.stiffness_damping * self._material_stiffness(self.v_mid)
        return form

    def jacobian(self) -> ufl.Form:
        c = self.c
        form = (self.shift_a + self.mass_damping * self.shift_v) * self._mass(c.du, c.v)
        af = self.parameters["alpha_f"]
        if c.energy_momentum is not None:
            return form + ufl.derivative(c.energy_momentum(self.u_n, af), c.u, c.du)
        H, Hv, Hdu = c.grad(c.u), c.grad(c.v), c.grad(c.du)
        G = c.grad(c.u - self.u_n)
        correction = self._energy_momentum_strain()
        form = form + (ufl.inner(c.stress(af / (1.0 - af) * ufl.sym(G.T * Hdu)), green_lagrange_variation(H, Hv))
                       + ufl.inner(c.stress(correction), green_lagrange_second_variation(Hdu, Hv))) * c.dx
        if self.stiffness_damping:
            form = form + self.stiffness_damping * self.shift_v * self._material_stiffness(c.du)
        return form

    def power(self) -> dict:
        """The damping's power at a converged step (its mid-point velocity): C v_mid · v_mid (solvers.energy)."""
        c, v = self.c, self.v_mid
        power = self.mass_damping * self._mass(v, v)
        if self.stiffness_damping:
            H = c.grad(c.u)
            Hv = green_lagrange_variation(H, c.grad(v))
            power = power + self.stiffness_damping * ufl.inner(c.stress(Hv), Hv) * c.dx
        return {"damping_power": c.energy_factor * power} if (self.mass_damping or self.stiffness_damping) else {}

    def energies(self) -> dict:
        # Kinetic energy of the state the step ends on (v_n once the step has been accepted).
        return {"kinetic_energy": 0.5 * self.c.energy_factor * self._mass(self.v_n, self.v_n)}

    def quantities(self) -> dict:
        return {}

    def mass_form(self) -> ufl.Form:
        return self._mass(self.c.du, self.c.v)
