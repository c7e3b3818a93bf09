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


def rotation_matrix(axis, angle: float):
    """Rodrigues' rotation (numpy), used by invariance tests and rigid-motion checks."""
    import numpy as np

    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
