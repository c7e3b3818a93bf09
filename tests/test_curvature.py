"""The per-point curvature field against exact bent shapes."""

import dolfinx.fem
import dolfinx.mesh
import numpy as np
import pytest
from mpi4py import MPI

from lcfilm import _compat
from lcfilm.fem.kinematics import Solid, lamina_curvatures

R = 2.0


def _curvatures(mapping):
    mesh = dolfinx.mesh.create_box(MPI.COMM_WORLD, [np.array([-0.4, -0.3, 0.0]), np.array([0.4, 0.3, 0.05])],
                                   [12, 8, 2], dolfinx.mesh.CellType.hexahedron)
    u = dolfinx.fem.Function(_compat.vector_space(mesh, "Lagrange", 3))
    u.interpolate(lambda x: mapping(x) - x)
    Q = _compat.scalar_space(mesh, "DG", 0)
    values = []
    for expr in lamina_curvatures(Solid(), u):
        f = dolfinx.fem.Function(Q)
        _compat.interpolate_expression(f, expr)
        values.append(f.x.array.copy())
    cells = np.arange(mesh.topology.index_map(3).size_local, dtype=np.int32)
    z = dolfinx.mesh.compute_midpoints(mesh, 3, cells)[:, 2]
    return [v[: len(cells)] for v in values], z


def test_cylinder_bent_towards_plus_z():
    """Laminae Z = const rolled on cylinders of radius R − Z about an axis above the film. Tolerance:
    degree-3 interpolation of the exact map (1e-4 here); a reference-length curvature would be off by Z/R ≈ 0.6 %."""
    (kappa, mean, gauss), z = _curvatures(lambda x: np.vstack([(R - x[2]) * np.sin(x[0] / R), x[1],
                                                                R - (R - x[2]) * np.cos(x[0] / R)]))
    assert kappa == pytest.approx(1.0 / (R - z), rel=1e-3)
    assert mean == pytest.approx(0.5 / (R - z), rel=1e-3)
    assert np.abs(gauss).max() < 1e-4 / R**2


def test_cylinder_bent_towards_minus_z_is_negative():
    (kappa, _, _), z = _curvatures(lambda x: np.vstack([(R + x[2]) * np.sin(x[0] / R), x[1],
                                                         -R + (R + x[2]) * np.cos(x[0] / R)]))
    assert kappa == pytest.approx(-1.0 / (R + z), rel=1e-3)


def test_sphere_has_gaussian_curvature():
    """The plane projected onto spheres of radius R − Z centred at (0, 0, R): κ₁ = κ₂ = 1/(R − Z)."""
    def sphere(x):
        d = np.vstack([x[0], x[1], -np.sqrt(R**2 - x[0] ** 2 - x[1] ** 2)]) / R
        return np.array([[0.0], [0.0], [R]]) + (R - x[2]) * d

    (kappa, mean, gauss), z = _curvatures(sphere)
    assert kappa == pytest.approx(1.0 / (R - z), rel=1e-3)
    assert mean == pytest.approx(1.0 / (R - z), rel=1e-3)
    assert gauss == pytest.approx(1.0 / (R - z) ** 2, rel=1e-3)


def test_saddle_reports_the_principal_curvature_not_zero():
    """z = (X² − Y²)/(2R) at the origin: H = 0, K = −1/R², κ = ±1/R."""
    def saddle(x):
        return np.vstack([x[0], x[1], x[2] + (x[0] ** 2 - x[1] ** 2) / (2 * R)])

    mesh_centre = _curvatures(saddle)
    (kappa, mean, gauss), _ = mesh_centre
    # Cells nearest the origin: |κ| ≈ 1/R there, while H stays near 0.
    i = np.argmin(np.abs(mean))
    assert abs(kappa[i]) == pytest.approx(1.0 / R, rel=0.1)
