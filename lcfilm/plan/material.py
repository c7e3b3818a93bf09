"""Transversely isotropic St Venant–Kirchhoff material with thermal eigenstrain: its numbers (numpy).

Stiffness in tensor form about the director's structural tensor N = n⊗n
(Spencer's representation):

    S(e) = λ tr(e) I + 2 μT e + a (tr(eN) I + tr(e) N)
           + 2 (μL − μT)(eN + Ne) + b tr(eN) N

with the five coefficients (λ, μT, μL, a, b) computed from the engineering
constants E∥, E⊥, ν∥, ν⊥, G∥ (G⊥ = E⊥ / (2 (1 + ν⊥))).
Eigenstrain ε* = ε⊥ I + (ε∥ − ε⊥) N. The same law in UFL is ``fem.constitutive``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene import Material


@dataclass(frozen=True)
class StiffnessCoefficients:
    lam: float
    mu_T: float
    mu_L: float
    a: float
    b: float

    def as_tuple(self) -> tuple[float, float, float, float, float]:
        return (self.lam, self.mu_T, self.mu_L, self.a, self.b)


def voigt_stiffness_axis1(E1: float, E2: float, nu12: float, nu23: float, G12: float) -> np.ndarray:
    """6x6 Voigt stiffness (order 11, 22, 33, 23, 13, 12; engineering shears) with the axis along 1."""
    S = np.zeros((6, 6))
    S[0, 0] = 1.0 / E1
    S[1, 1] = S[2, 2] = 1.0 / E2
    S[0, 1] = S[1, 0] = S[0, 2] = S[2, 0] = -nu12 / E1
    S[1, 2] = S[2, 1] = -nu23 / E2
    S[3, 3] = 2.0 * (1.0 + nu23) / E2
    S[4, 4] = S[5, 5] = 1.0 / G12
    return np.linalg.inv(S)


def coefficients(E1: float, E2: float, nu12: float, nu23: float, G12: float) -> StiffnessCoefficients:
    """Spencer coefficients matching the Voigt stiffness about axis 1."""
    C = voigt_stiffness_axis1(E1, E2, nu12, nu23, G12)
    lam = C[1, 2]
    mu_T = 0.5 * (C[1, 1] - C[1, 2])
    mu_L = G12
    a = C[0, 1] - lam
    b = C[0, 0] - lam - 2.0 * mu_T - 2.0 * a - 4.0 * (mu_L - mu_T)
    return StiffnessCoefficients(lam, mu_T, mu_L, a, b)


def coefficients_array(E1, E2, nu12: float, nu23: float, G12) -> np.ndarray:
    """``coefficients`` for arrays of moduli (k,): the columns (λ, μT, μL, a, b), shape (k, 5).

    Closed form: the normal block of the compliance, [[p, q, q], [q, r, s], [q, s, r]] (p = 1/E1,
    q = −ν∥/E1, r = 1/E2, s = −ν⊥/E2), has the inverse C11 = (r + s)/D, C12 = −q/D, C22 = (p r − q²)/Δ,
    C23 = (q² − p s)/Δ with D = p (r + s) − 2 q² and Δ = (r − s) D; the shears do not enter (μL = G∥).
    A time step sets the material of every cell several times: this is 30× faster than inverting each
    cell's 6×6 compliance (tested against ``voigt_stiffness_axis1``)."""
    E1, E2, G12 = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in (E1, E2, G12)))
    p, q, r, s = 1.0 / E1, -nu12 / E1, 1.0 / E2, -nu23 / E2
    D = p * (r + s) - 2.0 * q * q
    delta = (r - s) * D
    C11, C12 = (r + s) / D, -q / D
    C22, C23 = (p * r - q * q) / delta, (q * q - p * s) / delta
    lam = C23
    mu_T = 0.5 * (C22 - C23)
    a = C12 - lam
    b = C11 - lam - 2.0 * mu_T - 2.0 * a - 4.0 * (G12 - mu_T)
    return np.column_stack([lam, mu_T, G12, a, b])


def material_values(material: Material, T) -> np.ndarray:
    """(λ, μT, μL, a, b, ε∥, ε⊥) at temperatures T (k,): shape (k, 7)."""
    T = np.atleast_1d(np.asarray(T, dtype=float))
    E1, E2 = (np.broadcast_to(np.asarray(E, dtype=float), T.shape) for E in material.moduli(T))
    strains = [np.broadcast_to(np.asarray(e, dtype=float), T.shape) for e in material.strains(T)]
    C = coefficients_array(E1, E2, material.nu_parallel, material.nu_perpendicular, material.shear_modulus(E1, E2))
    return np.column_stack([C, *strains])


def material_coefficients(material: Material, T: float) -> StiffnessCoefficients:
    E1, E2 = material.moduli(T)
    return coefficients(E1, E2, material.nu_parallel, material.nu_perpendicular, material.shear_modulus(E1, E2))


def stress_numpy(e: np.ndarray, N: np.ndarray, c: StiffnessCoefficients) -> np.ndarray:
    """The same stress on 3x3 numpy arrays (used by tests and checks)."""
    I = np.eye(3)
    trN = np.tensordot(e, N)
    return (c.lam * np.trace(e) * I + 2.0 * c.mu_T * e + c.a * (trN * I + np.trace(e) * N)
            + 2.0 * (c.mu_L - c.mu_T) * (e @ N + N @ e) + c.b * trN * N)
