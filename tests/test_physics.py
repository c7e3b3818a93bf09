"""Analytical validation in the test suite's budget: small rotations exactly, large ones at fast settings.

The full-size cases (ΔT = 90 K, several turns, `accurate`) run in
`lcfilm validate --fidelity accurate` and `benchmarks/fidelity.py`.
"""

from dataclasses import replace

import numpy as np
import pytest
from mpi4py import MPI

from lcfilm.post.metrics import windowed_curvature
from lcfilm.run.solve import solve
from lcfilm.scene import Model, Solver, Temperature, Thickness
from lcfilm.validation import (
    STATIONS,
    bilayer_expectation,
    bilayer_scene,
    splay_curvature_of_cells,
    splay_scene,
)
from lcfilm.validation.analytical import splay_curvature, tapered_spiral_rotation


def radius_errors(scene, result, stations=STATIONS):
    s = np.array(stations) * scene.geometry.length
    computed = 1.0 / windowed_curvature(result.shape, s, 0.05 * scene.geometry.length)
    expected = bilayer_expectation(scene)(s)
    return (computed - expected) / expected


@pytest.mark.parametrize("ratio, bottom", [(1.0, 0.5), (10.0, 0.5), (2.0, 0.3)])
def test_bilayer_small_rotation_matches_timoshenko(ratio, bottom):
    """ΔT = 2 K: the linear regime, where Timoshenko's formula is exact up to discretisation (< 1 %).

    The flat film's clamp boundary layer reaches about 1.5 widths (7 mm) into the strip when the plies'
    moduli differ tenfold (+1.5 % at 6 mm, whatever the mesh), so the stations start at half the length.
    """
    scene = bilayer_scene("small", ratio, bottom_fraction=bottom, delta_T=2.0)
    scene = replace(scene, model=Model(size=0.5, size_across=2.5, cells_through_thickness=1, degree=2))
    result = solve(scene)
    assert result.completed
    errors = radius_errors(scene, result, stations=(0.5, 0.6, 0.7, 0.8))
    assert np.max(np.abs(errors)) < 0.01, errors


def test_bilayer_rolls_several_turns_fast():
    """ΔT = 90 K at `fast`: the total rotation follows ∫κ ds of Timoshenko's local curvature (log taper)."""
    scene = replace(bilayer_scene("m1", 1.0), model=Model(fidelity="fast"))
    result = solve(scene)
    assert result.completed, result.message
    expected_turns = tapered_spiral_rotation(1.5 * 3.6e-4 * 90.0, 20.0, 0.05, 0.02) / (2 * np.pi)
    assert expected_turns > 4.5
    assert result.final["turns"] == pytest.approx(expected_turns, rel=0.1)
    assert result.self_intersection is None  # the tapered spiral's coils nest without touching


def test_in_plane_refinement_converges_at_second_order():
    """Degree 2, ΔT = 10 K (half a turn): halving the cell size along the strip cuts the error ~4×.

    At 10 K the finite-strain difference from Timoshenko's small-strain formula is 0.15 %, far below the
    discretisation errors compared here.
    """
    errors = []
    for size in (1.6, 0.8):
        scene = replace(bilayer_scene("conv", 1.0, delta_T=10.0),
                        model=Model(size=size, size_across=2.5, cells_through_thickness=1, degree=2))
        result = solve(scene)
        assert result.completed
        errors.append(np.mean(np.abs(radius_errors(scene, result))))
    rate = np.log2(errors[0] / errors[1])
    assert rate > 1.5, (errors, rate)


def test_splay_through_thickness_cells_converge_at_second_order():
    """DG0 holds a continuous splay as a staircase: the curvature error falls as 1/cells², and at each
    resolution the film bends as laminate theory predicts for that staircase."""
    errors = []
    for cells in (2, 4):
        scene = replace(splay_scene(delta_T=2.0), model=Model(size=1.0, size_across=2.5, degree=3,
                                                             cells_through_thickness=cells))
        result = solve(scene)
        assert result.completed
        s = np.array(STATIONS) * scene.geometry.length
        kappa = np.mean(windowed_curvature(result.shape, s, 1.0))
        staircase = splay_curvature_of_cells(scene, cells)
        assert kappa == pytest.approx(staircase, rel=0.01)
        exact = float(splay_curvature(-3.6e-4 * 2.0, 0.03))
        errors.append(abs(kappa - exact) / exact)
    assert np.log2(errors[0] / errors[1]) > 1.7, errors


def test_tapered_thickness_curvature_follows_local_thickness():
    """A uniform-thickness and a tapered strip at equal local thickness bend alike (local theory)."""
    tapered = replace(bilayer_scene("t", 1.0, delta_T=2.0), model=Model(size=0.5, size_across=2.5, degree=2,
                                                                       cells_through_thickness=1))
    result = solve(tapered)
    s = np.array([10.0])
    k_tapered = windowed_curvature(result.shape, s, 1.0)[0]
    uniform = replace(tapered, geometry=replace(tapered.geometry, thickness=Thickness(value=0.035)),
                      temperature=Temperature(start=20.0, end=22.0))
    k_uniform = windowed_curvature(solve(uniform).shape, s, 1.0)[0]
    assert k_tapered == pytest.approx(k_uniform, rel=0.01)


def test_mixed_newton_converges_to_the_equilibrium_of_plain_newton():
    """The mixed-integration-point Jacobian changes Newton's path, not its residual: from the mixed solution,
    plain Newton (consistent Jacobian) is already converged and stays put."""
    from lcfilm.fem.mesh import build_mesh, mesh_spec
    from lcfilm.fem.problem import FilmProblem
    from lcfilm.plan.fidelity import resolve
    from lcfilm.solvers.newton import NewtonSolver

    scene = replace(bilayer_scene("newton", 1.0, delta_T=20.0),
                    model=Model(size=1.0, size_across=2.5, cells_through_thickness=1, degree=2))
    disc = resolve(scene)
    problem = FilmProblem(scene, build_mesh(mesh_spec(scene, disc)), disc)
    mixed = NewtonSolver(problem, scene.solver)
    problem.set_temperature(40.0)
    report = mixed.solve(20.0)
    assert report.converged and report.iterations > 3
    u = problem.u.x.array.copy()
    plain = NewtonSolver(problem, replace(scene.solver, stress_predictor="displacement", atol=1e-7))
    again = plain.solve(40.0)
    assert again.converged and again.iterations <= 1
    assert np.max(np.abs(problem.u.x.array - u)) < 1e-9 * np.max(np.abs(u))
    mixed.destroy()
    plain.destroy()


def test_tetrahedral_cells_bend_like_hexahedral_ones():
    """The tetrahedral option (degree 2) reproduces Timoshenko in the linear regime, less tightly."""
    scene = replace(bilayer_scene("tets", 1.0, delta_T=2.0),
                    model=Model(size=0.5, size_across=1.0, cells_through_thickness=1, degree=2, cell="tetrahedron"))
    result = solve(scene)
    assert result.completed
    assert np.max(np.abs(radius_errors(scene, result))) < 0.03


def test_temperature_tables_match_constant_coefficients():
    """Tabulated ε(T) equal to α ΔT gives the constant-α answer; moduli falling 10× through a glass
    transition (ratio kept) leave an equal-ply bilayer's curvature unchanged (Timoshenko, m = 1)."""
    from lcfilm.scene import Table

    base = replace(bilayer_scene("tables", 1.0, delta_T=4.0),
                   model=Model(size=1.0, size_across=2.5, cells_through_thickness=1, degree=2))
    reference = solve(base).final["turns"]
    temps = (0.0, 20.0, 22.0, 100.0)
    material = replace(base.material,
                       strain_parallel=Table(temps, tuple(-9e-5 * (t - 20.0) for t in temps)),
                       strain_perpendicular=Table(temps, tuple(2.7e-4 * (t - 20.0) for t in temps)),
                       modulus_parallel=Table(temps, (1000.0, 1000.0, 100.0, 100.0)),
                       modulus_perpendicular=Table(temps, (1000.0, 1000.0, 100.0, 100.0)))
    top = replace(material, path="layers[1].material")
    plies = (base.layers[0], replace(base.layers[1], material=top))
    tabulated = solve(replace(base, material=material, layers=plies)).final["turns"]
    assert tabulated == pytest.approx(reference, rel=2e-3)


def test_large_rotation_matches_the_finite_strain_laminate():
    """ΔT = 60 K, one full turn: the film follows the large-strain laminate solution (0.5 %), which here
    lies 1.1 % from Timoshenko's small-strain formula: the comparison tells the two apart."""
    from lcfilm.validation import bilayer_finite_strain

    scene = replace(bilayer_scene("fs", 1.0, delta_T=60.0, thickness=Thickness(value=0.05)),
                    geometry=replace(bilayer_scene("fs", 1.0).geometry, length=10.0, thickness=Thickness(value=0.05)),
                    model=Model(kind="3d", size=0.5, size_across=2.5, cells_through_thickness=1, degree=3))
    result = solve(scene)
    assert result.completed, result.message
    assert result.final["turns"] > 0.9
    s = np.array([6.0, 7.0, 8.0])  # past the clamp's boundary layer (about half the width)
    computed = 1.0 / windowed_curvature(result.shape, s, 0.5)
    finite = bilayer_finite_strain(scene)(s)
    timoshenko = bilayer_expectation(scene)(s)
    assert np.max(np.abs(computed / finite - 1)) < 0.005
    assert np.min(np.abs(computed / timoshenko - 1)) > 0.007

    # The per-cell curvature field (what the pictures colour by) is the spatial curvature of each
    # lamina: its two plies' radii average to the deformed mid-line's radius, the rotation of the
    # centerline over a window divided by the window's deformed length (measured 0.34 % apart: the cells
    # sit at y = ±1.25 mm, the centerline at y = 0).
    problem = result.problem
    kappa = problem.quantities.curvature_fields()["curvature"].x.array[problem.material.cell_dofs]
    owned = problem.mesh.topology.index_map(3).size_local
    x = problem.cells.midpoints[:owned, 0]
    window = (x > 5.5) & (x < 8.5)
    comm = problem.comm
    radius_sum = comm.allreduce(np.sum(1.0 / kappa[:owned][window]), op=MPI.SUM)
    radius_field = radius_sum / comm.allreduce(int(window.sum()), op=MPI.SUM)
    shape = result.shape
    inside = (shape.s >= 5.5) & (shape.s <= 8.5)
    deformed_length = np.sum(np.linalg.norm(np.diff(shape.position[inside], axis=0), axis=1))
    s_in = shape.s[inside]
    rotation = windowed_curvature(shape, np.array([7.0]), 0.5 * (s_in[-1] - s_in[0]))[0] * (s_in[-1] - s_in[0])
    assert radius_field == pytest.approx(deformed_length / rotation, rel=5e-3)
    curvatures = problem.quantities.curvature_fields()
    gauss = curvatures["gaussian_curvature"].x.array[problem.material.cell_dofs][:owned][window]
    assert np.max(np.abs(gauss)) < 0.05 * np.min(kappa[:owned][window]) ** 2  # a cylinder


def test_arc_length_and_temperature_steps_agree_where_the_path_does_not_turn():
    """On a monotonic path both continuations land on the same state at the end temperature."""
    finals = {}
    for method in ("steps", "arc-length"):
        scene = replace(bilayer_scene("arc", 1.0, delta_T=30.0),
                        model=Model(size=0.5, size_across=2.5, cells_through_thickness=1, degree=2),
                        solver=Solver(method=method))
        result = solve(scene)
        assert result.completed, result.message
        assert result.final["temperature"] == pytest.approx(50.0, abs=1e-12)
        finals[method] = result.final
    assert finals["arc-length"]["turns"] == pytest.approx(finals["steps"]["turns"], rel=1e-7)
    assert finals["arc-length"]["arc_length"] > 30.0  # the path's length counts the displacement too


def test_tapered_splay_rolls_into_a_logarithmic_spiral():
    """κ = C / h(s) with h linear: total rotation Θ = C L ln(h0/h1) / (h0 − h1), C = 12 |Δε| / π².
    35 → 15 µm, ΔT 34 K: just over two turns, within 3 % (balanced; measured −2.2 %)."""
    thickness = Thickness(kind="linear", start=0.035, end=0.015, start_point=(0.0, 0.0), end_point=(20.0, 0.0))
    scene = replace(splay_scene(delta_T=34.0), model=Model(fidelity="balanced"))
    scene = replace(scene, geometry=replace(scene.geometry, thickness=thickness))
    result = solve(scene)
    assert result.completed, result.message
    mismatch = 3.6e-4 * 34.0
    expected = tapered_spiral_rotation(12 * mismatch / np.pi**2, 20.0, 0.035, 0.015) / (2 * np.pi)
    assert expected > 2.0
    assert result.final["turns"] == pytest.approx(expected, rel=0.03)


def test_a_uniform_strip_rolled_past_one_turn_is_flagged():
    """Uniform thickness: every coil has the same radius, so past one turn the film passes through itself."""
    scene = replace(bilayer_scene("uniform", 1.0, delta_T=60.0, thickness=Thickness(value=0.05)),
                    model=Model(fidelity="fast"))
    result = solve(scene)
    assert result.completed
    assert result.final["turns"] > 1.5
    assert result.self_intersection is not None
    turns_then = next(s["turns"] for s in result.steps if s["temperature"] == result.self_intersection)
    assert turns_then > 0.9
    assert result.summary()["self_intersection"] == result.self_intersection
