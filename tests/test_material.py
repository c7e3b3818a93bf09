"""The tensor-form stiffness equals the rotated Voigt stiffness C' = T C (R T R⁻¹)⁻¹ of the source method."""

import numpy as np
import pytest
import ufl
from mpi4py import MPI

from lcfilm.fem.constitutive import stress
from lcfilm.plan.material import coefficients, stress_numpy, voigt_stiffness_axis1

CONSTANTS = [
    (1000.0, 1000.0, 0.3, 0.3, 1000.0 / 2.6),  # isotropic
    (2000.0, 500.0, 0.35, 0.45, 300.0),
    (300.0, 3000.0, 0.05, 0.2, 150.0),
]

R = np.diag([1, 1, 1, 2, 2, 2.0])  # Reuter: engineering ↔ tensor shear strains


def bond_stress_matrix(a: np.ndarray) -> np.ndarray:
    """T: Voigt stress transformation for the rotation a (rows: new axes in old coordinates)."""
    T = np.zeros((6, 6))
    pairs = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    for I, (i, j) in enumerate(pairs):
        for J, (k, l) in enumerate(pairs):
            if k == l:
                T[I, J] = a[i, k] * a[j, l]
            else:
                T[I, J] = a[i, k] * a[j, l] + a[i, l] * a[j, k]
    return T


def to_voigt_strain(e: np.ndarray) -> np.ndarray:
    return np.array([e[0, 0], e[1, 1], e[2, 2], 2 * e[1, 2], 2 * e[0, 2], 2 * e[0, 1]])


def from_voigt_stress(s: np.ndarray) -> np.ndarray:
    return np.array([[s[0], s[5], s[4]], [s[5], s[1], s[3]], [s[4], s[3], s[2]]])


def random_rotation(rng) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


@pytest.mark.parametrize("constants", CONSTANTS)
def test_tensor_form_matches_rotated_voigt(constants):
    rng = np.random.default_rng(7)
    C = voigt_stiffness_axis1(*constants)
    c = coefficients(*constants)
    for _ in range(20):
        Q = random_rotation(rng)  # columns: material axes in global coordinates; axis 1 = director
        n = Q[:, 0]
        a = Q  # global ← material; the source method rotates material → global with T(aᵀ)
        T = bond_stress_matrix(a)
        C_global = T @ C @ np.linalg.inv(R @ T @ np.linalg.inv(R))
        e = rng.normal(size=(3, 3))
        e = 0.5 * (e + e.T)
        voigt = from_voigt_stress(C_global @ to_voigt_strain(e))
        tensor = stress_numpy(e, np.outer(n, n), c)
        assert np.allclose(tensor, voigt, rtol=1e-10, atol=1e-9 * np.abs(voigt).max())
        # α' = R T R⁻¹ α: the rotated eigenstrain equals ε⊥ I + (ε∥ − ε⊥) n⊗n.
        alpha = np.array([-9e-5, 2.7e-4, 2.7e-4, 0, 0, 0])
        rotated = R @ T @ np.linalg.inv(R) @ alpha
        expected = 2.7e-4 * np.eye(3) + (-9e-5 - 2.7e-4) * np.outer(n, n)
        assert np.allclose(to_voigt_strain(expected), rotated, atol=1e-15)


def test_engineering_constants_recovered():
    E1, E2, nu12, nu23, G12 = CONSTANTS[1]
    c = coefficients(*CONSTANTS[1])
    N = np.diag([1.0, 0, 0])
    # Uniaxial stress along the director: strain from the compliance, stress back from the tensor form.
    e = np.diag([1 / E1, -nu12 / E1, -nu12 / E1])
    assert np.allclose(stress_numpy(e, N, c), np.diag([1.0, 0, 0]), atol=1e-12)
    # Transverse shear: G23 = E2 / (2 (1 + nu23)).
    e = np.zeros((3, 3))
    e[1, 2] = e[2, 1] = 0.5
    assert stress_numpy(e, N, c)[1, 2] == pytest.approx(E2 / (2 * (1 + nu23)))
    e = np.zeros((3, 3))
    e[0, 1] = e[1, 0] = 0.5
    assert stress_numpy(e, N, c)[0, 1] == pytest.approx(G12)


def test_ufl_stress_equals_numpy_stress():
    """The UFL expression the forms use evaluates to the numpy reference."""
    import dolfinx.fem
    import dolfinx.mesh

    from lcfilm import _compat

    mesh = dolfinx.mesh.create_unit_cube(MPI.COMM_SELF, 1, 1, 1, dolfinx.mesh.CellType.hexahedron)
    rng = np.random.default_rng(3)
    e = rng.normal(size=(3, 3))
    e = 0.5 * (e + e.T)
    n = rng.normal(size=3)
    n /= np.linalg.norm(n)
    c = coefficients(*CONSTANTS[1])
    one = dolfinx.fem.Constant(mesh, 1.0)  # binds the expression to the mesh
    expr = stress(one * ufl.as_matrix(e.tolist()), ufl.as_matrix(np.outer(n, n).tolist()), *c.as_tuple())
    V = _compat.tensor_space(mesh, "DG", 0)
    f = dolfinx.fem.Function(V)
    _compat.interpolate_expression(f, expr)
    assert np.allclose(f.x.array[:9].reshape(3, 3), stress_numpy(e, np.outer(n, n), c), rtol=1e-12)


def test_the_closed_form_coefficients_match_the_inverted_compliance():
    """``coefficients_array`` (closed form, what every cell's material is set from) against ``coefficients``
    (the 6 × 6 compliance inverted), over moduli ratios of 1e-3 to 1e3 and Poisson ratios up to 0.49."""
    from lcfilm.plan.material import coefficients_array

    rng = np.random.default_rng(7)
    for _ in range(50):
        E1, E2 = 10.0 ** rng.uniform(-1.5, 1.5, 2)
        nu12, nu23 = rng.uniform(0.0, 0.49, 2)
        G12 = 10.0 ** rng.uniform(-1.5, 1.5)
        exact = np.array(coefficients(E1, E2, nu12, nu23, G12).as_tuple())
        closed = coefficients_array(E1, E2, nu12, nu23, G12)[0]
        assert closed == pytest.approx(exact, rel=1e-9, abs=1e-12 * abs(exact).max())
