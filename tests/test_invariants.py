"""Invariants of the model: stress-free free expansion, objectivity of the energy."""

import dolfinx.fem
import numpy as np
import pytest
import ufl

from lcfilm import _compat
from lcfilm.fem.kinematics import rotation_matrix
from lcfilm.fem.mesh import build_mesh, mesh_spec
from lcfilm.fem.problem import FilmProblem
from lcfilm.plan.fidelity import resolve
from lcfilm.plan.material import material_coefficients
from lcfilm.run.solve import solve
from lcfilm.scene import Director, Geometry, Material, Model, Scene, Supports, Temperature, Thickness

MATERIAL = Material(E_parallel=2000.0, E_perpendicular=800.0, nu_parallel=0.35, nu_perpendicular=0.4,
                    alpha_parallel=-9e-5, alpha_perpendicular=2.7e-4)


def tilted_film(**changes) -> Scene:
    base = dict(name="tilted", geometry=Geometry(length=4.0, width=2.0, thickness=Thickness(value=0.05)),
                director=Director(profile="uniform", tilt=30.0, angle=20.0), material=MATERIAL,
                temperature=Temperature(start=20.0, end=100.0), supports=Supports(clamp="none"),
                model=Model(kind="3d", size=1.0, cells_through_thickness=1))
    base.update(changes)
    return Scene(**base)


def eigenstrain_energy_scale(scene: Scene) -> float:
    """½ ε*:C:ε* V, the energy the film would store if held flat: what 'stress free' is measured against."""
    par, perp = scene.material.strains(scene.temperature.end)
    c = material_coefficients(scene.material, scene.temperature.end)
    from lcfilm.plan.material import stress_numpy

    n = np.array([1.0, 0, 0])
    eps = perp * np.eye(3) + (par - perp) * np.outer(n, n)
    volume = scene.geometry.area() * scene.geometry.thickness.value
    return 0.5 * float(np.tensordot(stress_numpy(eps, np.outer(n, n), c), eps)) * volume


def test_free_expansion_of_a_single_director_film_is_stress_free():
    scene = tilted_film()
    result = solve(scene)
    assert result.completed, result.message
    energy = result.problem.quantities.energy()
    assert energy < 1e-10 * eigenstrain_energy_scale(scene)
    assert abs(result.final["turns"]) < 1e-8
    # Homogeneous stretch: along x the film's length changes by the stress-free stretch of its x fibre.
    par, perp = scene.material.strains(scene.temperature.end)
    n = np.array([np.cos(np.radians(30)) * np.cos(np.radians(20)), np.cos(np.radians(30)) * np.sin(np.radians(20)),
                  np.sin(np.radians(30))])
    exx = perp + (par - perp) * n[0] ** 2
    stretch = np.linalg.norm(result.shape.position[-1] - result.shape.position[0]) / scene.geometry.length
    assert stretch == pytest.approx(np.sqrt(1 + 2 * exx), rel=1e-9)


def test_energy_is_unchanged_by_a_rigid_rotation():
    scene = tilted_film(supports=Supports(clamp="x-min"))
    disc = resolve(scene)
    problem = FilmProblem(scene, build_mesh(mesh_spec(scene, disc)), disc)
    problem.set_temperature(70.0)
    X = ufl.SpatialCoordinate(problem.mesh)
    bend = ufl.as_vector([0.01 * X[0] * X[1], 0.02 * X[1] ** 2 - 0.01 * X[2], 0.03 * X[0] ** 2 + 0.1 * X[2] * X[0]])
    _compat.interpolate_expression(problem.u, bend)
    energy = problem.quantities.energy()
    assert energy > 0
    R = rotation_matrix([1.0, 2.0, -0.5], 2.1)
    rotated = ufl.dot(ufl.as_matrix(R.tolist()), X + bend) - X
    _compat.interpolate_expression(problem.u, rotated)
    assert problem.quantities.energy() == pytest.approx(energy, rel=1e-10)


def test_zero_displacement_holds_the_eigenstrain_energy():
    """At u = 0 the energy is ½ ε*:C:ε* over the volume (checks the assembled energy form end to end)."""
    scene = tilted_film(director=Director(profile="uniform", tilt=0.0, angle=0.0))
    disc = resolve(scene)
    problem = FilmProblem(scene, build_mesh(mesh_spec(scene, disc)), disc)
    problem.set_temperature(scene.temperature.end)
    problem.u.x.array[:] = 0.0
    assert problem.quantities.energy() == pytest.approx(eigenstrain_energy_scale(scene), rel=1e-10)
    assert isinstance(problem.u, dolfinx.fem.Function)
