"""Closed-form references: Timoshenko's bilayer, laminate (beam) theory for through-thickness eigenstrain."""

from __future__ import annotations

import math

import numpy as np


def timoshenko_curvature(total_thickness, mismatch: float, thickness_ratio: float = 1.0,
                         modulus_ratio: float = 1.0):
    """Timoshenko (1925) bimetal curvature 1/r.

    1/r = 6 Δε (1 + m)² / (H [3 (1 + m)² + (1 + m n)(m² + 1/(m n))]),
    m = h1/h2 (thickness ratio), n = E1/E2 (modulus ratio), Δε the free-strain mismatch along the strip.
    """
    m, n = thickness_ratio, modulus_ratio
    H = np.asarray(total_thickness, dtype=float)
    return 6.0 * mismatch * (1 + m) ** 2 / (H * (3 * (1 + m) ** 2 + (1 + m * n) * (m**2 + 1.0 / (m * n))))


def timoshenko_radius_equal_plies(total_thickness, mismatch: float, modulus_ratio: float = 1.0):
    """r_c = H (m + 1/m + 14) / (24 Δε) for plies of equal thickness (m here is the modulus ratio)."""
    m = modulus_ratio
    return np.asarray(total_thickness, dtype=float) * (m + 1.0 / m + 14.0) / (24.0 * mismatch)


def laminate_curvature(zeta: np.ndarray, modulus: np.ndarray, eigenstrain: np.ndarray, thickness: float) -> float:
    """Beam curvature of a film with E(ζ) and free strain ε*(ζ) along its axis, ζ ∈ [0, 1] (trapezoid rule).

    κ = ∫E ε* (z − z_n) dz / ∫E (z − z_n)² dz, z_n the modulus-weighted centroid; positive = bottom longer.
    """
    z = np.asarray(zeta) * thickness
    E = np.asarray(modulus, dtype=float)
    e = np.asarray(eigenstrain, dtype=float)
    trap = np.trapezoid if hasattr(np, "trapezoid") else np.trapz
    zn = trap(E * z, z) / trap(E, z)
    return float(trap(E * e * (z - zn), z) / trap(E * (z - zn) ** 2, z))


def splay_curvature(mismatch: float, thickness) -> np.ndarray:
    """Homeotropic-bottom → planar-top linear splay, equal moduli: κ = 12 |Δε| / (π² h)."""
    return 12.0 * abs(mismatch) / (math.pi**2 * np.asarray(thickness, dtype=float))


def tapered_spiral_rotation(curvature_coefficient: float, length: float, h0: float, h1: float) -> float:
    """Total tangent rotation of a strip with κ = C / h(s), h linear from h0 to h1 over ``length``."""
    if math.isclose(h0, h1):
        return curvature_coefficient * length / h0
    return curvature_coefficient * length * math.log(h0 / h1) / (h0 - h1)
