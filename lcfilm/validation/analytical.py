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

    κ = ∫E ε* (z − z_n) dz / ∫E (z − z_n)² dz, z_n the modulus-weighted centroid; positive when the top
    is longer (bent towards −z: the opposite of lcfilm's turns).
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


def finite_strain_laminate_curvature(plies, thickness: float, wide: bool = True, points_per_ply: int = 200) -> float:
    """Curvature (per reference length) of a freely rolled laminate strip at finite strain.

    The large-strain counterpart of Timoshenko's formula for the model lcfilm solves: St Venant–Kirchhoff
    plies (isotropic, ``(fraction, E, nu, (ε*_xx, ε*_yy, ε*_zz))`` bottom to top) with a Green–Lagrange
    eigenstrain, bent into an exact cylinder. A fibre at height Z maps to radius ρ(Z) with stretches
    λx = κ ρ (κ per reference arc length), λy (uniform), λz = ρ'(Z); σ_zz = 0 through the thin film gives
    λz, and a cut across the strip carries no force, no moment and (wide strip, ``wide``) no transverse
    force: ∫λx Sxx dZ = ∫λx² Sxx dZ = 0 and ∫Syy / λx dZ = 0 (or σ_yy = 0 pointwise for a narrow beam).
    As the eigenstrains go to zero this tends to Timoshenko's curvature. Positive: bent towards +z
    (the top fibres shorter), the sign of lcfilm's turns.
    """
    from scipy.optimize import fsolve

    fractions = np.array([p[0] for p in plies], dtype=float)
    edges = np.concatenate([[0.0], np.cumsum(fractions)]) * thickness

    def integrate(kappa, lam_x0, lam_y):
        """March λx up through the plies (RK4); return the three resultants."""
        totals = np.zeros(3)
        lam_x = lam_x0
        height = 0.0  # ρ(Z) − ρ(0) = ∫ λz dZ
        for (_, E, nu, eps), z0, z1 in zip(plies, edges[:-1], edges[1:]):
            ex, ey, ez = eps
            def state(lx, E=E, nu=nu, ex=ex, ey=ey, ez=ez):
                return _svk_ply_state(lx, lam_y, E, nu, ex, ey, ez, wide)

            n = points_per_ply
            dz = (z1 - z0) / n
            values = []
            for k in range(n + 1):
                lz, Sxx, Syy = state(lam_x)
                values.append((lam_x * Sxx, lam_x * Sxx * height, Syy / lam_x))
                if k < n:  # RK4 on d(λx, ρ − ρ0)/dZ = (κ λz, λz)
                    l1 = state(lam_x)[0]
                    l2 = state(lam_x + 0.5 * dz * kappa * l1)[0]
                    l3 = state(lam_x + 0.5 * dz * kappa * l2)[0]
                    l4 = state(lam_x + dz * kappa * l3)[0]
                    step = dz * (l1 + 2 * l2 + 2 * l3 + l4) / 6.0
                    lam_x += kappa * step
                    height += step
            values = np.array(values)
            weights = np.ones(n + 1)
            weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0  # Simpson (n even)
            totals += dz / 3.0 * weights @ values
        return totals

    # Start from the small-strain laminate answer.
    z = np.linspace(0.0, thickness, 2001)
    index = np.minimum(np.searchsorted(edges[1:], z, side="right"), len(plies) - 1)
    modulus = np.array([plies[i][1] for i in index])
    exx = np.array([plies[i][3][0] for i in index])
    kappa0 = -laminate_curvature(z / thickness, modulus, exx, thickness)
    trap = np.trapezoid if hasattr(np, "trapezoid") else np.trapz
    mean = trap(modulus * exx, z) / trap(modulus, z)
    zn = trap(modulus * z, z) / trap(modulus, z)
    scale = np.array([1.0, thickness, 1.0])
    guess = [kappa0 * thickness, 1.0 + mean + kappa0 * zn, 1.0 + float(np.mean([p[3][1] for p in plies]))]

    def equations(unknowns):
        kappa = unknowns[0] / thickness
        res = integrate(kappa, unknowns[1], unknowns[2]) / (np.array([p[1] for p in plies]).max() * thickness)
        if not wide:
            res[2] = unknowns[2] - 1.0  # λy unused
        return res / scale

    solution, info, ok, message = fsolve(equations, guess, full_output=True, xtol=1e-13)
    if ok != 1:
        raise RuntimeError(f"finite-strain laminate: no solution ({message})")
    return float(-solution[0] / thickness)


def _svk_ply_state(lx, lam_y, E, nu, ex, ey, ez, wide: bool):
    """(λz, Sxx, Syy) of an isotropic SVK fibre with stretch λx = lx, σ_zz = 0 (and σ_yy = 0 unless wide)."""
    Exx = 0.5 * (lx**2 - 1.0)
    if wide:  # the plate's uniform transverse stretch λy
        Eyy = 0.5 * (lam_y**2 - 1.0)
        Ezz = ez - nu / (1.0 - nu) * (Exx - ex + Eyy - ey)
        c = E / (1.0 - nu**2)
        Sxx = c * ((Exx - ex) + nu * (Eyy - ey))
        Syy = c * ((Eyy - ey) + nu * (Exx - ex))
    else:  # narrow beam: uniaxial stress
        Ezz = ez - nu * (Exx - ex)
        Sxx = E * (Exx - ex)
        Syy = 0.0
    return np.sqrt(1.0 + 2.0 * Ezz), Sxx, Syy


def axial_modulus(E_parallel: float, E_perpendicular: float, G_parallel: float, nu_parallel: float,
                  tilt_deg: float) -> float:
    """Young's modulus along x of a transversely isotropic ply whose director is tilted by θ in x–z."""
    c, s = math.cos(math.radians(tilt_deg)), math.sin(math.radians(tilt_deg))
    coupling = 1.0 / G_parallel - 2.0 * nu_parallel / E_parallel
    compliance = c**4 / E_parallel + s**4 / E_perpendicular + coupling * c**2 * s**2
    return 1.0 / compliance


def layered_strip_turns(scene, temperature: float, samples: int = 201) -> float:
    """Beam-theory estimate of the turns of a layered strip along x (plies with x–z tilts).

    Each ply carries its axial modulus E_x(θ) and free strain ε_x = ε∥ cos²θ + ε⊥ sin²θ at ``temperature``;
    the local curvature is the laminate curvature at the local thickness and ply fractions, integrated
    along the strip. Exact in the small-strain limit for equal moduli; it ignores the tilted plies'
    shear coupling and the plate's transverse stresses otherwise, so it is an estimate to compare with.
    """
    geometry = scene.geometry
    x = np.linspace(0.0, geometry.length, samples)
    h = geometry.thickness.evaluate(x, np.zeros_like(x))
    curvature = np.empty_like(x)
    for k, thickness in enumerate(h):
        fractions = scene.ply_fractions_at(float(thickness))
        edges = np.concatenate([[0.0], np.cumsum(fractions)])
        zeta = np.linspace(0.0, 1.0, 1201)
        index = np.minimum(np.searchsorted(edges[1:], zeta, side="right"), len(fractions) - 1)
        moduli, strains = [], []
        for i, ply in enumerate(scene.plies):
            material = scene.ply_material(i)
            E1, E2 = material.moduli(temperature)
            par, perp = material.strains(temperature)
            c2 = math.cos(math.radians(ply.tilt)) ** 2
            moduli.append(axial_modulus(E1, E2, material.shear_modulus(E1, E2), material.nu_parallel, ply.tilt))
            strains.append(par * c2 + perp * (1.0 - c2))
        curvature[k] = -laminate_curvature(zeta, np.array(moduli)[index], np.array(strains)[index], float(thickness))
    trap = np.trapezoid if hasattr(np, "trapezoid") else np.trapz
    return float(trap(curvature, x) / (2.0 * math.pi))
