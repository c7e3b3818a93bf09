"""The extremes: each case converges to its known answer or stops with a clear message.

All run on the section model (auto picks it for these strips), so each takes a second or less. The
references: the finite-strain laminate (the model's own large-strain answer for plies,
``analytical.finite_strain_laminate_curvature``), Timoshenko where the mismatch is tiny, laminate
theory for splay profiles. Tolerances: the local r_c at the validation stations (30–80 % of the
length), 1 % against the reference at balanced unless a case says why it needs more.
"""

from dataclasses import replace

import numpy as np
import pytest

from lcfilm.plan.checks import SLENDERNESS_LIMIT, scene_warnings
from lcfilm.run.solve import solve
from lcfilm.scene import Director, Geometry, Material, Scene, SceneError, Solver, Temperature, Thickness
from lcfilm.validation import bilayer_case, bilayer_finite_strain, compare
from lcfilm.validation.analytical import splay_curvature, tapered_spiral_rotation, timoshenko_curvature


def worst_error(case, result) -> float:
    rows = compare(case, result.shape, case.scene.geometry.length)
    return max(abs(computed - reference) / reference for _, _, reference, computed in rows)


def solved(case, **model):
    scene = replace(case.scene, model=replace(case.scene.model, **model))
    result = solve(scene)
    assert result.completed, result.message
    assert result.discretisation["kind"] == "section"
    return result


UNIFORM_40 = Thickness(kind="uniform", value=0.04)


@pytest.mark.parametrize("ratio", [100.0, 0.01])
def test_ply_modulus_contrast(ratio):
    case = bilayer_case(f"contrast-{ratio:g}", ratio, delta_T=30.0, thickness=UNIFORM_40)
    assert worst_error(case, solved(case)) < 0.01


@pytest.mark.parametrize("delta_T", [150.0, -40.0])
def test_large_mismatch_and_cooling(delta_T):
    """ΔT = 150 K is a 5.4 % mismatch (Timoshenko is 2.7 % off there; the finite-strain laminate is the
    reference); cooling bends the strip the other way."""
    case = bilayer_case(f"dT-{delta_T:g}", 1.0, delta_T=delta_T, thickness=UNIFORM_40)
    result = solved(case)
    assert np.sign(result.final["turns"]) == np.sign(delta_T)
    assert worst_error(case, result) < 0.01


def test_tiny_temperature_change():
    """ΔT = 1e-3 K: the residual is ~1e-5 of a 10 K step's, and the answer still the formula's."""
    case = bilayer_case("tiny", 2.0, delta_T=1e-3, thickness=UNIFORM_40)
    result = solved(case)
    rows = compare(case, result.shape, 20.0)
    assert max(abs(c - e) / e for _, e, _, c in rows) < 0.01  # Timoshenko: finite strain is 1e-5 here
    assert result.final["turns"] > 0


def test_strong_anisotropy():
    """E∥/E⊥ = 100 in a homeotropic/planar bilayer: along the strip the bottom ply is E⊥ stiff, the top
    E∥, so Timoshenko's modulus ratio is 1/100 (small ΔT: the small-strain formula is the reference; the
    plies' in-plane Poisson coupling differs, which plane stress across the width leaves free)."""
    material = Material(E_parallel=1000.0, E_perpendicular=10.0, nu_parallel=0.3, nu_perpendicular=0.3)
    case = bilayer_case("anisotropic", 1.0, delta_T=10.0, thickness=UNIFORM_40)
    scene = replace(case.scene, material=material,
                    layers=tuple(replace(p, material=None) for p in case.scene.layers))
    par, perp = material.strains(30.0)
    expected = 1.0 / timoshenko_curvature(0.04, perp - par, 1.0, 10.0 / 1000.0)
    result = solve(scene)
    assert result.completed and result.discretisation["kind"] == "section"
    rows = compare(replace(case, scene=scene, expected_radius=lambda s: np.full_like(s, expected),
                           finite_strain_radius=None), result.shape, 20.0)
    assert max(abs(c - e) / e for _, e, _, c in rows) < 0.02


def test_nearly_incompressible():
    """ν = 0.49: no volumetric locking in bending (the thin film's σ_zz = 0 leaves its volume free)."""
    case = bilayer_case("nu-049", 1.0, delta_T=30.0, thickness=UNIFORM_40)
    material = replace(case.scene.material, nu_parallel=0.49, nu_perpendicular=0.49)
    top = replace(case.scene.layers[1].material, nu_parallel=0.49, nu_perpendicular=0.49)
    scene = replace(case.scene, material=material,
                    layers=(replace(case.scene.layers[0], material=None), replace(case.scene.layers[1], material=top)))
    reference = replace(case, scene=scene, finite_strain_radius=bilayer_finite_strain(scene))
    result = solve(scene)
    assert result.completed
    assert worst_error(reference, result) < 0.01


def splay_strip(length: float, thickness: Thickness, delta_T: float) -> Scene:
    return Scene(name="splay", geometry=Geometry(length=length, width=length / 4, thickness=thickness),
                 director=Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0),
                 material=Material(E_parallel=1000.0, E_perpendicular=1000.0),
                 temperature=Temperature(start=20.0, end=20.0 + delta_T), solver=Solver())


def test_slender_film_converges_on_the_solid_models_up_to_their_limit():
    """L/h = 2000 (2 µm, 4 mm) solves to the splay formula on the section; L/h = 10⁴ (the issue's 2 µm × 20 mm)
    is refused by a solid model before meshing, with the reason, instead of cutting back for minutes or
    converging wrong (auto gives it to the shell: test_shell_scene)."""
    scene = splay_strip(4.0, Thickness(kind="uniform", value=0.002), 1.0)
    result = solve(scene)
    assert result.completed
    par, perp = scene.material.strains(21.0)
    expected = float(splay_curvature(par - perp, 0.002)) * 4.0 / (2 * np.pi)
    assert result.final["turns"] == pytest.approx(expected, rel=0.015)  # 8 DG0 cells: −0.65 % staircase
    slender = splay_strip(20.0, Thickness(kind="uniform", value=0.002), 1.0)
    with pytest.raises(SceneError, match="too slender"):
        solve(replace(slender, model=replace(slender.model, kind="section")))
    assert SLENDERNESS_LIMIT == 2000.0


def test_hundredfold_taper_rolls_into_the_log_spiral():
    """h from 200 µm to 2 µm over 4 mm (L/h_min = 2000): the local splay curvature 12Δε/(π²h) integrated.
    The log spiral assumes a slowly varying thickness; here dh/dx = 0.05 and the director's tilt, set by
    ζ = z/h(x), varies along every fibre, so the formula is itself good to about that slope: measured
    −6.7 %, held to 10 % (the 35 → 15 µm spiral of test_physics, slope 0.001, is within 2.2 %)."""
    scene = splay_strip(4.0, Thickness(kind="linear", start=0.2, end=0.002, start_point=(0.0, 0.0),
                                       end_point=(4.0, 0.0)), 1.0)
    result = solve(scene)
    assert result.completed, result.message
    par, perp = scene.material.strains(21.0)
    coefficient = 12.0 * abs(par - perp) / np.pi**2
    expected = tapered_spiral_rotation(coefficient, 4.0, 0.2, 0.002) / (2 * np.pi)
    assert result.final["turns"] == pytest.approx(expected, rel=0.10)


def test_many_turns_are_flagged_as_self_intersecting():
    """A 20 µm bilayer heated by 100 K rolls more than 8 turns: right against the finite-strain laminate,
    and the run says from which temperature the film passes through itself."""
    case = bilayer_case("many-turns", 1.0, delta_T=100.0, thickness=Thickness(kind="uniform", value=0.02))
    result = solved(case)
    assert result.final["turns"] > 8
    assert worst_error(case, result) < 0.01
    assert result.self_intersection is not None and 20.0 < result.self_intersection < 120.0


def test_mismatch_beyond_small_strain_is_warned():
    case = bilayer_case("hot", 1.0, delta_T=1000.0, thickness=UNIFORM_40)
    warnings = scene_warnings(case.scene)
    assert len(warnings) == 1 and "36" in warnings[0] and "10 %" in warnings[0]
    assert scene_warnings(bilayer_case("m1", 1.0).scene) == []
