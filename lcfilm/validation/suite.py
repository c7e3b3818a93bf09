"""Analytical validation cases: the scenes, their closed-form answers, and the comparison table.

Each case is a scene plus the local radius of curvature r_c(s) that theory
predicts along the strip; the computed r_c is the reference-arc-length
derivative of the centerline's bending rotation, averaged over a window of
±5 % of the length, at stations away from the clamp and the free end.

Two references for the ply cases: Timoshenko's small-strain formula, and
its finite-strain counterpart for the model solved here
(:func:`lcfilm.analytical.finite_strain_laminate_curvature`). They differ
at first order in the mismatch strain (1.6 % at the seed's ΔT = 90 K,
Δε = 3.2 %), so the pass/fail test uses the finite-strain reference and the
table shows both.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..post.metrics import CenterlineShape, windowed_curvature
from ..scene import Director, Geometry, Material, Model, Ply, Scene, Solver, Temperature, Thickness
from .analytical import finite_strain_laminate_curvature, splay_curvature, timoshenko_curvature

STATIONS = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8)  # fractions of the length: past the clamp's boundary layer
# (about one width: 5 mm on the seed's strips) and short of the free end
WINDOW = 0.05
TOLERANCE = {"fast": 0.08, "balanced": 0.02, "accurate": 0.01}  # relative, on r_c


@dataclass(frozen=True)
class Case:
    name: str
    scene: Scene
    expected_radius: Callable[[np.ndarray], np.ndarray]  # classical (small-strain) r_c at reference arc lengths s
    description: str
    finite_strain_radius: Callable[[np.ndarray], np.ndarray] | None = None  # the model's own large-strain r_c


def _strip(name: str, thickness: Thickness, plies: tuple[Ply, ...], material: Material, end: float,
           director: Director | None = None, length: float = 20.0, width: float = 5.0) -> Scene:
    return Scene(name=name, geometry=Geometry(shape="rectangle", length=length, width=width, thickness=thickness),
                 director=director or Director(profile="layers"), layers=plies, material=material,
                 temperature=Temperature(start=material.reference_temperature, end=end), solver=Solver())


def bilayer_scene(name: str, modulus_ratio: float, bottom_fraction: float = 0.5, delta_T: float = 90.0,
                  thickness: Thickness | None = None) -> Scene:
    """Homeotropic bottom / planar top bilayer of the seed; bottom ply E1 = 1000 MPa, top E1 / modulus_ratio."""
    material = Material(E_parallel=1000.0, E_perpendicular=1000.0, nu_parallel=0.3, nu_perpendicular=0.3,
                        alpha_parallel=-9.0e-5, alpha_perpendicular=2.7e-4, reference_temperature=20.0)
    E2 = 1000.0 / modulus_ratio
    top_material = replace(material, E_parallel=E2, E_perpendicular=E2, path="layers[1].material")
    plies = (Ply(fraction=bottom_fraction, tilt=90.0, index=0),
             Ply(fraction=1.0 - bottom_fraction, tilt=0.0, material=top_material, index=1))
    thickness = thickness or Thickness(kind="linear", start=0.05, end=0.02, start_point=(0.0, 0.0),
                                       end_point=(20.0, 0.0))
    return _strip(name, thickness, plies, material, 20.0 + delta_T)


def _bilayer_plies(scene: Scene) -> list[tuple[float, float, float, tuple[float, float, float]]]:
    """(fraction, E, ν, diagonal eigenstrain) bottom to top: homeotropic ε* = (ε⊥, ε⊥, ε∥), planar (ε∥, ε⊥, ε⊥)."""
    plies = []
    for i, ply in enumerate(scene.plies):
        material = scene.ply_material(i)
        par, perp = material.strains(scene.temperature.end)
        eps = (perp, perp, par) if abs(ply.tilt) == 90.0 else (par, perp, perp)
        plies.append((ply.fraction, material.E_parallel, material.nu_parallel, eps))
    return plies


def bilayer_expectation(scene: Scene) -> Callable[[np.ndarray], np.ndarray]:
    """Timoshenko's r_c(s) for the local thickness (small strain)."""
    bottom, top = scene.plies
    m = bottom.fraction / top.fraction
    n = scene.ply_material(0).E_parallel / scene.ply_material(1).E_parallel
    eps_par, eps_perp = scene.ply_material(0).strains(scene.temperature.end)
    mismatch = eps_perp - eps_par  # along x: the homeotropic ply expands by ε⊥, the planar one by ε∥
    thickness = scene.geometry.thickness

    def radius(s):
        return 1.0 / timoshenko_curvature(thickness.evaluate(s, 0 * s), mismatch, m, n)

    return radius


def bilayer_finite_strain(scene: Scene) -> Callable[[np.ndarray], np.ndarray]:
    """The large-strain laminate r_c(s): the curvature scales exactly as 1/H, so one solve serves all s."""
    plies = _bilayer_plies(scene)
    kappa_unit = finite_strain_laminate_curvature(plies, 1.0)
    thickness = scene.geometry.thickness

    def radius(s):
        return thickness.evaluate(s, 0 * s) / kappa_unit

    return radius


def splay_scene(name: str = "splay", thickness: float = 0.03, delta_T: float = 30.0) -> Scene:
    material = Material(E_parallel=1000.0, E_perpendicular=1000.0, nu_parallel=0.3, nu_perpendicular=0.3,
                        alpha_parallel=-9.0e-5, alpha_perpendicular=2.7e-4, reference_temperature=20.0)
    return Scene(name=name, geometry=Geometry(shape="rectangle", length=20.0, width=5.0,
                                              thickness=Thickness(kind="uniform", value=thickness)),
                 director=Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0), material=material,
                 temperature=Temperature(start=20.0, end=20.0 + delta_T), solver=Solver())


def splay_expectation(scene: Scene) -> Callable[[np.ndarray], np.ndarray]:
    eps_par, eps_perp = scene.material.strains(scene.temperature.end)
    h = scene.geometry.thickness.value

    def radius(s):
        return np.full_like(np.asarray(s, dtype=float), 1.0 / float(splay_curvature(eps_par - eps_perp, h)))

    return radius


def splay_finite_strain(scene: Scene, plies: int = 200) -> Callable[[np.ndarray], np.ndarray]:
    """The large-strain laminate r_c of a planar-axis splay (thin plies at the profile's values; the
    transverse-shear part of ε*, which does not bend a free laminate, is left out)."""
    eps_par, eps_perp = scene.material.strains(scene.temperature.end)
    director = scene.director
    zeta = (np.arange(plies) + 0.5) / plies
    tilt = np.radians(director.tilt_bottom + (director.tilt_top - director.tilt_bottom) * zeta)
    delta = eps_par - eps_perp
    layers = [(1.0 / plies, scene.material.E_parallel, scene.material.nu_parallel,
               (eps_perp + delta * np.cos(t) ** 2, eps_perp, eps_perp + delta * np.sin(t) ** 2)) for t in tilt]
    kappa_unit = finite_strain_laminate_curvature(layers, 1.0, points_per_ply=2)
    h = scene.geometry.thickness

    def radius(s):
        return h.evaluate(s, 0 * s) / kappa_unit

    return radius


def splay_curvature_of_cells(scene: Scene, cells: int) -> float:
    """Beam curvature of the splay profile as ``cells`` DG0 cells hold it (constant at each cell's midpoint).

    Equal moduli: κ = 12/h³ Σ_cells ε*_xx(ζ_mid) ∫_cell (z − h/2) dz, exact for the piecewise-constant profile.
    """
    eps_par, eps_perp = scene.material.strains(scene.temperature.end)
    edges = np.linspace(0.0, 1.0, cells + 1)
    mid = 0.5 * (edges[1:] + edges[:-1])
    tilt = np.radians(scene.director.tilt_bottom + (scene.director.tilt_top - scene.director.tilt_bottom) * mid)
    eps_xx = eps_perp + (eps_par - eps_perp) * np.cos(tilt) ** 2
    moment = np.sum(eps_xx * ((edges[1:] - 0.5) ** 2 - (edges[:-1] - 0.5) ** 2) / 2.0)
    return float(-12.0 * moment / scene.geometry.thickness.value)


def bilayer_case(name: str, modulus_ratio: float, bottom_fraction: float = 0.5, delta_T: float = 90.0,
                 thickness: Thickness | None = None, description: str = "") -> Case:
    scene = bilayer_scene(name, modulus_ratio, bottom_fraction, delta_T, thickness)
    return Case(name, scene, bilayer_expectation(scene), description, bilayer_finite_strain(scene))


def cases() -> list[Case]:
    taper = "taper 50→20 µm, ΔT 90 K"
    return [
        bilayer_case("bilayer-M1", 1.0, description=f"Timoshenko, E1 = E2, {taper}"),
        bilayer_case("bilayer-M2", 1.0, description="Timoshenko, E1 = E2, in-plane cells halved"),
        bilayer_case("bilayer-M3", 2.0, description=f"Timoshenko, E1 = 2 E2, {taper}"),
        bilayer_case("bilayer-M4", 10.0, description=f"Timoshenko, E1 = 10 E2, {taper}"),
        bilayer_case("bilayer-unequal", 2.0, bottom_fraction=0.3, delta_T=40.0,
                     thickness=Thickness(kind="uniform", value=0.04),
                     description="Timoshenko general form, plies 30/70 %, E1 = 2 E2, 40 µm, ΔT 40 K"),
        Case("splay", splay_scene(), splay_expectation(splay_scene()),
             "laminate theory, splay 90°→0°, 30 µm, ΔT 30 K", splay_finite_strain(splay_scene())),
    ]


def prepare(case: Case, fidelity: str) -> Scene:
    scene = replace(case.scene, model=Model(fidelity=fidelity))
    if case.name == "bilayer-M2":
        from ..plan.fidelity import resolve

        disc = resolve(scene)
        scene = replace(scene, model=Model(fidelity=fidelity, size=disc.size / 2))
    return scene


def compare(case: Case, shape: CenterlineShape, length: float) -> list[tuple[float, float, float, float]]:
    """(s, classical r_c, reference r_c, computed r_c) at the stations; the reference is the finite-strain
    solution where the case has one, else the classical formula."""
    s = np.array(STATIONS) * length
    computed = 1.0 / windowed_curvature(shape, s, WINDOW * length)
    classical = np.asarray(case.expected_radius(s), dtype=float)
    reference = np.asarray(case.finite_strain_radius(s), dtype=float) if case.finite_strain_radius else classical
    return list(zip(s.tolist(), classical.tolist(), reference.tolist(), computed.tolist()))


def run_validation(fidelity: str = "balanced", wanted: list[str] | None = None, printer=print) -> bool:
    from ..run.solve import solve

    selected = [c for c in cases() if not wanted or c.name in wanted]
    if wanted and len(selected) != len(wanted):
        known = ", ".join(c.name for c in cases())
        raise ValueError(f"--case: unknown case in {wanted}; known: {known}")
    tolerance = TOLERANCE[fidelity]
    printer(f"lcfilm validate --fidelity {fidelity}: local radius of curvature r_c (mm) along the strip;")
    printer(f"pass: |error| against the reference <= {100 * tolerance:.1f} % (reference: finite-strain laminate "
            "for plies, else the classical formula)")
    printer(f"{'case':<16} {'s mm':>6} {'classical':>10} {'reference':>10} {'computed':>10} {'err class %':>11} "
            f"{'err ref %':>9} {'DOFs':>7} {'time s':>7}")
    all_ok = True
    for case in selected:
        scene = prepare(case, fidelity)
        tick = time.perf_counter()
        result = solve(scene)
        elapsed = time.perf_counter() - tick
        if not result.completed:
            printer(f"{case.name:<16} FAILED: {result.message}")
            all_ok = False
            continue
        rows = compare(case, result.shape, scene.geometry.length)
        worst = 0.0
        for k, (s, classical, reference, computed) in enumerate(rows):
            error = (computed - reference) / reference
            worst = max(worst, abs(error))
            tail = f" {result.dofs:>7d} {elapsed:>7.1f}" if k == 0 else ""
            printer(f"{case.name if k == 0 else '':<16} {s:>6.2f} {classical:>10.5f} {reference:>10.5f} "
                    f"{computed:>10.5f} {100 * (computed - classical) / classical:>+11.2f} {100 * error:>+9.2f}{tail}")
        ok = worst <= tolerance
        all_ok &= ok
        printer(f"{'':<16} {'max |error| against the reference':>50} {100 * worst:>6.2f}  {'ok' if ok else 'FAIL'}"
                f"  ({case.description})")
    return all_ok
