"""Large-rotation kinematics in pure UFL."""

from __future__ import annotations

import ufl


def deformation_gradient(u):
    return ufl.Identity(3) + ufl.grad(u)


def green_lagrange(u):
    """E = ½ (FᵀF − I)."""
    F = deformation_gradient(u)
    return 0.5 * (F.T * F - ufl.Identity(3))


def green_lagrange_variation(u, v):
    """First variation of E at u in the direction v: sym(Fᵀ ∇v)."""
    return ufl.sym(deformation_gradient(u).T * ufl.grad(v))


def green_lagrange_second_variation(du, v):
    """Second variation of E: sym(∇duᵀ ∇v) (independent of u)."""
    return ufl.sym(ufl.grad(du).T * ufl.grad(v))


def linearised_green_lagrange(u_base, u):
    """E(u_base) + dE(u_base)[u − u_base]: the strain the mixed Newton step predicts."""
    return green_lagrange(u_base) + green_lagrange_variation(u_base, u - u_base)


def lamina_curvatures(u):
    """Principal curvatures of the deformed lamina Z = const through each point (1/mm, spatial).

    The lamina's tangents are a_α = F e_α, its normal n = cof(F) e_z / |cof(F) e_z|; with the second
    fundamental form b_αβ = −∂n/∂X_α · a_β (positive when the lamina curves towards +n, i.e. towards
    +z while it is still flat, the sign of ``turns``) and the metric g_αβ = a_α · a_β, the shape
    operator g⁻¹b has mean curvature H = ½ tr and Gaussian curvature K = det b / det g. Returns
    (κ, H, K) with κ = H ± √(H² − K) the principal curvature of larger magnitude: 1/r_c of a roll.
    """
    F = deformation_gradient(u)
    cofactor_z = ufl.as_vector([F[1, 0] * F[2, 1] - F[2, 0] * F[1, 1],
                                F[2, 0] * F[0, 1] - F[0, 0] * F[2, 1],
                                F[0, 0] * F[1, 1] - F[1, 0] * F[0, 1]])  # a_1 × a_2
    n = cofactor_z / ufl.sqrt(ufl.dot(cofactor_z, cofactor_z))
    dn = ufl.grad(n)
    a = [ufl.as_vector([F[i, alpha] for i in range(3)]) for alpha in range(2)]
    b = [[-0.5 * (ufl.dot(dn[:, alpha], a[beta]) + ufl.dot(dn[:, beta], a[alpha])) for beta in range(2)]
         for alpha in range(2)]
    g = [[ufl.dot(a[alpha], a[beta]) for beta in range(2)] for alpha in range(2)]
    det_g = g[0][0] * g[1][1] - g[0][1] * g[1][0]
    mean = 0.5 * (g[1][1] * b[0][0] - 2.0 * g[0][1] * b[0][1] + g[0][0] * b[1][1]) / det_g
    gauss = (b[0][0] * b[1][1] - b[0][1] * b[1][0]) / det_g
    side = ufl.conditional(ufl.ge(mean, 0.0), 1.0, -1.0)
    dominant = mean + side * ufl.sqrt(ufl.max_value(mean * mean - gauss, 0.0))
    return dominant, mean, gauss


def rotation_matrix(axis, angle: float):
    """Rodrigues' rotation (numpy), used by invariance tests and rigid-motion checks."""
    import numpy as np

    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
