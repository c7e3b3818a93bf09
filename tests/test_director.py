"""Director profiles and in-plane patterns, and their DG0 representation."""

import numpy as np
import pytest

from lcfilm.plan.director import cell_directors, director_vectors, in_plane_angle, tilt_and_twist
from lcfilm.scene import Director, InPlane, Ply


def test_splay_is_linear_in_thickness_fraction():
    theta, phi = tilt_and_twist(Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0), np.array([0, 0.25, 1]))
    assert np.allclose(np.degrees(theta), [90.0, 67.5, 0.0])
    assert np.allclose(phi, 0.0)


def test_twist_is_linear_in_thickness_fraction():
    theta, phi = tilt_and_twist(Director(profile="twist", angle_bottom=0.0, angle_top=90.0), np.array([0, 0.5, 1]))
    assert np.allclose(np.degrees(phi), [0.0, 45.0, 90.0])
    n = director_vectors(theta, phi, np.zeros(3))
    assert np.allclose(n[1], [np.sqrt(0.5), np.sqrt(0.5), 0.0])


@pytest.mark.parametrize("pattern, expected", [("azimuthal", 90.0), ("radial", 0.0), ("uniform", 0.0)])
def test_in_plane_patterns(pattern, expected):
    gamma = in_plane_angle(InPlane(pattern=pattern, center=(1.0, 1.0)), np.array([3.0]), np.array([1.0]))
    assert np.degrees(gamma[0]) == pytest.approx(expected)


def test_callable_pattern_and_offset():
    pattern = InPlane(pattern="callable", function=lambda x, y: np.arctan2(y, 1.0), angle=10.0)
    assert np.degrees(in_plane_angle(pattern, np.array([0.0]), np.array([1.0]))[0]) == pytest.approx(55.0)


def test_unit_length_and_homeotropic():
    n = director_vectors(np.radians([90.0, 30.0]), np.radians([0.0, 20.0]), np.radians([0.0, 15.0]))
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert np.allclose(n[0], [0, 0, 1], atol=1e-15)
    assert np.allclose(n[1], [np.cos(np.pi / 6) * np.cos(np.radians(35)), np.cos(np.pi / 6) * np.sin(np.radians(35)),
                              0.5])


def test_layers_take_their_ply_tilt():
    plies = (Ply(fraction=0.5, tilt=90.0, index=0), Ply(fraction=0.5, tilt=0.0, angle=30.0, index=1))
    n = cell_directors(Director(profile="layers"), plies, np.array([0, 1]), np.zeros((2, 3)), np.array([0.2, 0.8]))
    assert np.allclose(n[0], [0, 0, 1], atol=1e-15)
    assert np.allclose(n[1], [np.cos(np.pi / 6), 0.5, 0.0])


def test_dg0_director_field_on_a_film():
    """n⊗n per cell equals the profile at the cell's midpoint thickness fraction."""
    from lcfilm.fem.mesh import build_mesh, mesh_spec
    from lcfilm.fem.problem import FilmProblem
    from lcfilm.plan.fidelity import resolve
    from lcfilm.scene import Geometry, Model, Scene, Thickness

    scene = Scene(geometry=Geometry(length=2.0, width=1.0, thickness=Thickness(kind="linear", start=0.04, end=0.02,
                                                                                 start_point=(0, 0), end_point=(2, 0))),
                  director=Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0), model=Model(size=0.5,
                                                                                                   cells_through_thickness=4))
    disc = resolve(scene)
    problem = FilmProblem(scene, build_mesh(mesh_spec(scene, disc)), disc)
    zeta = problem.cells.zeta
    assert np.allclose(np.sort(np.unique(np.round(zeta, 9))), [0.125, 0.375, 0.625, 0.875])
    theta = np.radians(90.0 * (1 - zeta))
    N = problem.material.N.x.array.reshape(-1, 3, 3)[problem.material.cell_dofs]
    assert np.allclose(N[:, 2, 2], np.sin(theta) ** 2)
    assert np.allclose(N[:, 0, 2], np.sin(theta) * np.cos(theta))
