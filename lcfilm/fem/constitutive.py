"""The film's constitutive law in pure UFL: transversely isotropic St Venant–Kirchhoff stress about the
director's structural tensor N = n⊗n, the thermal eigenstrain, and the completion of the strain that a
reduced model needs (the section's plane stress across the strip). ``plan.material`` holds the numbers."""

from __future__ import annotations

import ufl


def stress(e, N, lam, mu_T, mu_L, a, b):
    """Second Piola–Kirchhoff stress S = C(N) : e."""
    I = ufl.Identity(3)
    trN = ufl.inner(e, N)
    return (lam * ufl.tr(e) * I + 2.0 * mu_T * e + a * (trN * I + ufl.tr(e) * N)
            + 2.0 * (mu_L - mu_T) * (e * N + N * e) + b * trN * N)


def plane_stress_completion(e, N, lam, mu_T, mu_L, a, b):
    """e + t e_y⊗e_y with the t that makes S_yy = 0: the strain across a narrow strip's section.

    The stress is linear in the strain, so t = −S(e)_yy / S(e_y⊗e_y)_yy is exact; the same map applied
    to a strain variation gives its consistent linearisation (the plane-stress reduced stiffness).
    """
    Y = ufl.as_matrix([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    C = (N, lam, mu_T, mu_L, a, b)
    return e - stress(e, *C)[1, 1] / stress(Y, *C)[1, 1] * Y


def plane_strain_completion(e):
    """e with its component across the width zero: a wide strip's cut held straight, its elastic strain across
    it nil (the film's strain there is its eigenstrain). A strain variation of the section has none to drop."""
    Y = ufl.as_matrix([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    return e - e[1, 1] * Y


def eigenstrain(N, eps_parallel, eps_perpendicular):
    """ε* = ε⊥ I + (ε∥ − ε⊥) N."""
    return eps_perpendicular * ufl.Identity(3) + (eps_parallel - eps_perpendicular) * N


class ConstitutiveModel:
    """Stress, eigenstrain and strain completion of one film, on its DG0 material fields (``fem.fields``).

    ``across`` (the section): "plane stress", S_yy = 0 fixes the strain across the strip, or "plane strain",
    the elastic strain across it is zero; the 3D models (None) have every strain component from the
    displacement. ``eigenstrain_stress`` is the eigenstrain in the mixed-Newton
    stress (``fem.forms``), at the temperature of the step's start.
    """

    rates_written_out = True  # ∂S/∂T at fixed strain is stress(e, N, rates) − C : ε*' (fem.forms)

    def __init__(self, fields, across: str | None = None):
        f = self.fields = fields.functions
        self.N = fields.N
        self.coefficients = (f["lam"], f["mu_T"], f["mu_L"], f["a"], f["b"])
        self.rates = tuple(f[f"{name}_rate"] for name in ("lam", "mu_T", "mu_L", "a", "b"))
        self.eigenstrain = eigenstrain(self.N, f["eps_par"], f["eps_perp"])
        self.eigenstrain_rate = eigenstrain(self.N, f["eps_par_rate"], f["eps_perp_rate"])
        self.eigenstrain_stress = eigenstrain(self.N, f["eps_par_s"], f["eps_perp_s"])
        if across not in (None, "plane stress", "plane strain"):
            raise ValueError(f"across: expected None, 'plane stress' or 'plane strain', got {across!r}")
        self.across = across

    def complete(self, e):
        """The strain the law sees: e itself, e + t e_y⊗e_y with S_yy = 0 (plane stress), or e without its yy
        component (plane strain)."""
        if self.across == "plane stress":
            return plane_stress_completion(e, self.N, *self.coefficients)
        return plane_strain_completion(e) if self.across == "plane strain" else e

    def stress(self, e):
        """S = C(N) : e of a strain already completed."""
        return stress(e, self.N, *self.coefficients)

    def completed_stress(self, e):
        """S of a strain (or strain variation) before its completion: what the physics terms use."""
        return self.stress(self.complete(e))
