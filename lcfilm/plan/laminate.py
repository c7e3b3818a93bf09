"""Natural shape of the local stack: classical laminate theory on the film's own director field.

At an in-plane point the film is a stack of thin laminae, each a transversely
isotropic material about its director n(ζ) with eigenstrain ε*(ζ). Under plane
stress (σ_zz = σ_xz = σ_yz = 0) a lamina's in-plane stress is Q (ε − ε*) with
the reduced stiffness Q = C_ii − C_io C_oo⁻¹ C_oi, and the free stack takes
the mid-plane strain and curvature that make its force and moment resultants
vanish:

    [A B; B D] [ε0; κ] = [N*; M*],   (A, B, D) = ∫ Q (1, z, z²) dz,   (N*, M*) = ∫ Q ε* (1, z) dz.

This is Timoshenko's bilayer and the splay's 12 Δε/(π² h) in one formula, for
any plies, tilts, twists, in-plane angle and local thickness. It is linear
(small strain): the model's answer differs at finite strain by a few per cent
at most, which is all a resolution estimate needs. Curvatures here take
lcfilm's sign: positive when the film bends towards +z.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene import Scene
from .director import director_vectors, in_plane_angle, tilt_and_twist
from .material import StiffnessCoefficients, material_values

VOIGT = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))  # engineering shears in the last three
IN_PLANE = [0, 1, 5]  # xx, yy, xy
OUT_OF_PLANE = [2, 3, 4]  # zz, yz, xz
CONTINUOUS_SEGMENTS = 48  # midpoint rule through a continuous profile: < 1e-3 relative error on a splay


def stiffness_voigt(c: StiffnessCoefficients, n: np.ndarray) -> np.ndarray:
    """6×6 Voigt stiffness (engineering shears) about directors n (k, 3): shape (k, 6, 6). The coefficients are
    numbers, or one per director as (k, 1, 1) arrays.

    Built column by column from the tensor form of ``material.stress`` applied to unit strains, so
    it is the model's own stiffness.
    """
    N = np.einsum("ki,kj->kij", n, n)
    k = len(n)
    C = np.empty((k, 6, 6))
    identity = np.eye(3)
    for J, (p, q) in enumerate(VOIGT):
        e = np.zeros((3, 3))
        e[p, q] = e[q, p] = 1.0 if p == q else 0.5
        trN = np.einsum("kij,ij->k", N, e)
        S = (c.lam * np.trace(e) * identity + 2.0 * c.mu_T * e
             + c.a * (trN[:, None, None] * identity + np.trace(e) * N)
             + 2.0 * (c.mu_L - c.mu_T) * (np.einsum("ij,kjl->kil", e, N) + np.einsum("kij,jl->kil", N, e))
             + c.b * trN[:, None, None] * N)
        for I, (i, j) in enumerate(VOIGT):
            C[:, I, J] = S[:, i, j]
    return C


def reduced_stiffness(C: np.ndarray) -> np.ndarray:
    """Plane-stress in-plane stiffness (k, 3, 3) in (xx, yy, xy engineering) from C (k, 6, 6)."""
    Cii = C[:, IN_PLANE][:, :, IN_PLANE]
    Cio = C[:, IN_PLANE][:, :, OUT_OF_PLANE]
    Coi = C[:, OUT_OF_PLANE][:, :, IN_PLANE]
    Coo = C[:, OUT_OF_PLANE][:, :, OUT_OF_PLANE]
    return Cii - Cio @ np.linalg.solve(Coo, Coi)


def in_plane_eigenstrain(n: np.ndarray, eps_parallel: float, eps_perpendicular: float) -> np.ndarray:
    """(ε*_xx, ε*_yy, 2 ε*_xy) of ε* = ε⊥ I + (ε∥ − ε⊥) n⊗n, shape (k, 3)."""
    d = eps_parallel - eps_perpendicular
    return np.column_stack([eps_perpendicular + d * n[:, 0] ** 2, eps_perpendicular + d * n[:, 1] ** 2,
                            2.0 * d * n[:, 0] * n[:, 1]])


@dataclass(frozen=True)
class StackResponse:
    """Free mid-plane strain and curvature of the local stacks at points, one temperature."""

    membrane: np.ndarray  # (p, 2, 2) mean strain through the thickness
    curvature: np.ndarray  # (p, 2, 2) natural curvature tensor, lcfilm's sign (1/mm)


def _profile(scene: Scene, h: np.ndarray):
    """Segments through the thickness at each point: edges z (p, m + 1), ply index (m,), tilt and twist
    (m,) in radians. A uniform ply is one segment; a continuous profile that varies is sampled."""
    director = scene.director
    if scene.layers:
        fractions = np.atleast_2d(scene.ply_fractions_at(h).T)  # (p, plies)
        if fractions.shape[0] != len(h):
            fractions = np.broadcast_to(fractions, (len(h), len(scene.layers)))
        edges = np.concatenate([np.zeros((len(h), 1)), np.cumsum(fractions, axis=1)], axis=1) * h[:, None]
        tilt = np.radians([p.tilt for p in scene.layers])
        twist = np.radians([p.angle for p in scene.layers])
        return edges, np.arange(len(scene.layers)), tilt, twist
    m = 1 if uniform_through_thickness(scene) else CONTINUOUS_SEGMENTS
    zeta = np.linspace(0.0, 1.0, m + 1)
    tilt, twist = tilt_and_twist(director, 0.5 * (zeta[1:] + zeta[:-1]))
    return zeta[None, :] * h[:, None], np.zeros(m, dtype=int), tilt, twist


def uniform_through_thickness(scene: Scene) -> bool:
    """True for a continuous profile whose director does not change with ζ."""
    d = scene.director
    if scene.layers:
        return False
    return (d.profile == "uniform" or (d.profile == "splay" and d.tilt_bottom == d.tilt_top)
            or (d.profile == "twist" and d.angle_bottom == d.angle_top))


def stack_stiffness(scene: Scene, xy: np.ndarray, temperature, h: np.ndarray | None = None,
                    with_energy: bool = False) -> tuple[np.ndarray, ...]:
    """A, B, D (p, 3, 3) and N*, M* (p, 3) about the bottom face (z from 0 to h) at in-plane points ``xy``
    (``h``: the thickness there, when the caller has it) at ``temperature``: one number, or one per point (a
    temperature field); ``with_energy``: also W* (p,), ½ ∫ ε*ᵀ Q ε* dz, the energy per area of the flat film
    held flat (what the stored energy is at zero strain)."""
    xy = np.asarray(xy, dtype=float)
    h = scene.geometry.thickness.evaluate(xy[:, 0], xy[:, 1]) if h is None else h
    temperature = np.broadcast_to(np.asarray(temperature, dtype=float), (len(xy),))
    # Each distinct (in-plane angle, temperature) once: a uniform director at one temperature (or the shell's
    # nodes, many to a cell) shares them.
    angle = in_plane_angle(scene.director.in_plane, xy[:, 0], xy[:, 1])
    pairs, at = np.unique(np.column_stack([angle, temperature]), axis=0, return_inverse=True)
    at = np.asarray(at).ravel()
    angles, temperatures = pairs[:, 0], pairs[:, 1]
    edges, plies, tilt, twist = _profile(scene, h)
    p, q = len(xy), len(angles)
    A, B, D = (np.zeros((p, 3, 3)) for _ in range(3))
    N_star, M_star, W_star = np.zeros((p, 3)), np.zeros((p, 3)), np.zeros(p)
    for j, ply in enumerate(plies):
        values = material_values(scene.ply_material(int(ply)), temperatures)  # (q, 7): λ, μT, μL, a, b, ε∥, ε⊥
        coefficients = StiffnessCoefficients(*(values[:, k, None, None] for k in range(5)))
        n = director_vectors(np.full(q, tilt[j]), np.full(q, twist[j]), angles)
        Q = reduced_stiffness(stiffness_voigt(coefficients, n))[at]
        e_star = in_plane_eigenstrain(n, values[:, 5], values[:, 6])[at]
        z0, z1 = edges[:, j], edges[:, j + 1]
        w0, w1, w2 = z1 - z0, 0.5 * (z1**2 - z0**2), (z1**3 - z0**3) / 3.0
        A += Q * w0[:, None, None]
        B += Q * w1[:, None, None]
        D += Q * w2[:, None, None]
        Qe = np.einsum("kij,kj->ki", Q, e_star)
        N_star += Qe * w0[:, None]
        M_star += Qe * w1[:, None]
        W_star += 0.5 * np.einsum("ki,ki->k", e_star, Qe) * w0
    return (A, B, D, N_star, M_star, W_star) if with_energy else (A, B, D, N_star, M_star)


def through_thickness_mean(scene: Scene, h: np.ndarray, per_ply) -> np.ndarray:
    """The mean through the thickness of one value per ply (a density, say) where the film's thickness is
    ``h`` (p,): the plies' values by their depths."""
    h = np.asarray(h, dtype=float)
    edges, plies, _, _ = _profile(scene, h)
    return (np.diff(edges, axis=1) @ np.asarray(per_ply, dtype=float)[plies]) / h


def areal_density(scene: Scene, h: np.ndarray) -> np.ndarray:
    """The film's mass per area ∫ ρ dz (tonne/mm²) where its thickness is ``h`` (p,)."""
    densities = [scene.ply_material(i).density for i in range(len(scene.plies))]
    return np.asarray(h, dtype=float) * through_thickness_mean(scene, h, densities)


def stack_response(scene: Scene, xy: np.ndarray, temperature: float) -> StackResponse:
    """Laminate theory at in-plane points ``xy`` (p, 2) at one uniform temperature."""
    xy = np.asarray(xy, dtype=float)
    h = scene.geometry.thickness.evaluate(xy[:, 0], xy[:, 1])
    A, B, D, N_star, M_star = stack_stiffness(scene, xy, temperature, h)
    system = np.block([[A, B], [B, D]])
    solution = np.linalg.solve(system, np.concatenate([N_star, M_star], axis=1)[:, :, None])[:, :, 0]
    eps0, kappa = solution[:, :3], solution[:, 3:]
    mean = eps0 + 0.5 * h[:, None] * kappa
    # ε(z) = ε0 + z κ: κ < 0 shortens the top, which bends the film towards +z (lcfilm's positive sign).
    return StackResponse(membrane=_tensor(mean), curvature=-_tensor(kappa))


def _tensor(voigt: np.ndarray) -> np.ndarray:
    """(p, 3) engineering (xx, yy, 2xy) → (p, 2, 2) tensors."""
    t = np.empty((len(voigt), 2, 2))
    t[:, 0, 0], t[:, 1, 1] = voigt[:, 0], voigt[:, 1]
    t[:, 0, 1] = t[:, 1, 0] = 0.5 * voigt[:, 2]
    return t


def principal(tensor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Principal values (p, 2), larger magnitude first, and their directions (p, 2, 2) as columns."""
    values, vectors = np.linalg.eigh(tensor)
    order = np.argsort(-np.abs(values), axis=1)
    values = np.take_along_axis(values, order, axis=1)
    vectors = np.take_along_axis(vectors, order[:, None, :], axis=2)
    return values, vectors
