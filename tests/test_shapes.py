"""Shapes that are not rolls, against their known answers: the Modes–Warner cone (found by branch switching
from the flat disk), the radial pattern's saddle, twisted-nematic ribbons in both regimes, and the helix of
a strip cut at an angle to its director.

Known answers are linear-theory values, so the temperature steps are small where that matters (the twist
and helix cases, Δε ≤ 0.4 %); the cone's metric is exact at finite strain in the model's own Green–Lagrange
measure (λ = √(1 + 2ε)), so it is tested at ΔT = 80 K.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import run_cli

from lcfilm.post.metrics import MidSurface
from lcfilm.post.shape_fit import fit_cone
from lcfilm.run.solve import solve
from lcfilm.scene import Director, Geometry, InPlane, Material, Model, Scene, Supports, Temperature, Thickness

MATERIAL = Material(E_parallel=1000.0, E_perpendicular=1000.0, nu_parallel=0.3, nu_perpendicular=0.3)
H = 0.02
RADIUS = 5.0


def natural_curvature(delta_T: float) -> float:
    """12 Δε/(π² h): the splay's curvature and the twisted nematic's twist."""
    par, perp = MATERIAL.strains(20.0 + delta_T)
    return 12.0 * abs(par - perp) / (math.pi**2 * H)


def scene(geometry: Geometry, director: Director, delta_T: float, model: Model) -> Scene:
    return Scene(name="shape", geometry=geometry, director=director, material=MATERIAL,
                 temperature=Temperature(start=20.0, end=20.0 + delta_T), supports=Supports(clamp="none"),
                 model=model)


def disk(pattern: str, fidelity: str = "fast", kind: str = "auto") -> Scene:
    return scene(Geometry(shape="disk", radius=RADIUS, thickness=Thickness(value=H)),
                 Director(profile="uniform", in_plane=InPlane(pattern=pattern)), 80.0,
                 Model(fidelity=fidelity, kind=kind))


DISK_TOML = f"""
name = "modes-warner"
[geometry]
shape = "disk"
radius = {RADIUS}
thickness = {H}
[director]
profile = "uniform"
[director.in_plane]
pattern = "azimuthal"
[material]
E_parallel = 1000.0
E_perpendicular = 1000.0
[temperature]
start = 20.0
end = 100.0
[supports]
clamp = "none"
[model]
fidelity = "balanced"
"""


def metric_rise_angle(delta_T: float) -> float:
    """90° − β with sin β = λ∥/λ⊥: circles of radius r keep length 2πr λ∥ at slant distance r λ⊥."""
    par, perp = MATERIAL.strains(20.0 + delta_T)
    return 90.0 - math.degrees(math.asin(math.sqrt(1 + 2 * par) / math.sqrt(1 + 2 * perp)))


def annulus_points(result, inner: float, outer: float) -> np.ndarray:
    """Deformed mid-surface points whose reference radius lies in [inner, outer] × the radius."""
    problem = result.problem
    # The whole annulus (the half model's points mirrored): the cone's soft non-circular modes (every cone
    # over a curve of the same length is isometric) tilt a fit to half of it.
    half = result.discretisation["kind"] == "half"
    surface = MidSurface(problem.mesh, result.scene.geometry, problem.kin, mirror=half)
    reference, deformed = surface.reference_points(), surface.points(problem.u)
    r = np.hypot(reference[:, 0], reference[:, 1])
    keep = (r >= inner * RADIUS) & (r <= outer * RADIUS)
    return deformed[keep]


@pytest.fixture(scope="module")
def modes_warner():
    return solve(disk("azimuthal", "balanced"))


@pytest.fixture(scope="module")
def modes_warner_shell():
    return solve(disk("azimuthal", "fast", kind="shell"))


@pytest.mark.parametrize("case", ["modes_warner", "modes_warner_shell"])
def test_flat_disk_buckles_into_the_modes_warner_cone(case, request):
    """The 3D film at balanced, and the shell at fast (measured +0.31 %; +1.2 % at balanced, +0.14 % on cells of
    0.42 mm). The shell once found four "bifurcations" and no cone: after the switch its first step, 12 times
    the switched state's distance from the critical point, fell back onto the flat state (the continuation
    now steps half that distance once after a switch)."""
    result = request.getfixturevalue(case)
    assert result.completed
    events = result.stability["events"]
    assert len(events) == 1 and events[0]["kind"] == "bifurcation"
    # The flat disk is compressed around its circles from the first fraction of a kelvin.
    assert 20.0 <= events[0]["bracket"][0] < events[0]["bracket"][1] <= 21.0
    assert events[0]["negative_after"] == 0 and "+z" in events[0]["branch"]
    assert result.stability["negative_eigenvalues"] == 0
    assert result.final["shape_fit"]["kind"] == "cone"
    # Away from the tip and the rim, within 2 % of the metric's rise angle.
    cone = fit_cone(annulus_points(result, 0.3, 0.8))
    expected = metric_rise_angle(80.0)
    assert cone.parameters["rise_angle_deg"] == pytest.approx(expected, rel=0.02)
    # The stated side: the rim rises towards +z above the tip (the mean displacement of the mode).
    rim, tip = annulus_points(result, 0.9, 1.0), annulus_points(result, 0.0, 0.1)
    assert rim[:, 2].mean() > tip[:, 2].mean()


def test_modes_warner_cone_on_two_ranks(write_scene, tmp_path, modes_warner_shell):
    """At fast the flat disk once failed on 2 ranks only: the free film's point constraints were marked on
    their owner alone, so a rank that ghosted one assembled into its row and column. The shell takes the same
    constraints (fem.supports), the same inertia count and the same branch switch as the 3D film, at a quarter
    of the 3D film's cost here (27 s against 98 s), so it carries the check on 2 ranks; the 3D film's known
    answer is the serial test above."""
    reference = modes_warner_shell
    out = tmp_path / "out"
    text = DISK_TOML.replace('fidelity = "balanced"', 'fidelity = "fast"\nkind = "shell"')
    completed = run_cli("run", str(write_scene(text)), "--out", str(out), mpi=2)
    assert completed.returncode == 0, completed.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"]["kind"] == reference.discretisation["kind"]
    event, serial_event = summary["stability"]["events"][0], reference.stability["events"][0]
    # The side is the sign put on the computed mode (the shell's comes out negated), the same on 2 ranks; which
    # way the cone points is asserted below.
    assert event["side"] == serial_event["side"]
    assert event["branch"] == serial_event["branch"]
    parallel, serial = summary["final"]["shape_fit"], reference.final["shape_fit"]
    assert parallel["kind"] == serial["kind"] == "cone"
    assert parallel["rise_angle_deg"] == pytest.approx(serial["rise_angle_deg"], rel=1e-6)
    # The same cone, not its mirror image: the axis points the same way out of the plane.
    assert np.sign(parallel["axis"][2]) == np.sign(serial["axis"][2])


def test_radial_pattern_gives_negative_gaussian_curvature():
    result = solve(disk("radial"))
    assert result.completed and result.stability["events"][0]["kind"] == "bifurcation"
    problem = result.problem
    gauss = problem.quantities.curvature_fields()["gaussian_curvature"].x.array[problem.material.cell_dofs]
    r = np.hypot(problem.cells.midpoints[:, 0], problem.cells.midpoints[:, 1])
    annulus = (r > 0.3 * RADIUS) & (r < 0.8 * RADIUS)
    local = np.array([gauss[annulus].sum(), annulus.sum()], dtype=float)
    total = problem.comm.allreduce(local)
    assert total[0] / total[1] < 0.0  # an anticone: more than 2π of angle round every circle


def ribbon(width: float, delta_T: float, model: Model) -> Scene:
    return scene(Geometry(shape="rectangle", length=10.0, width=width, thickness=Thickness(value=H)),
                 Director(profile="twist", tilt=0.0, angle_bottom=-45.0, angle_top=45.0), delta_T, model)


def test_narrow_twisted_nematic_ribbon_is_a_helicoid():
    """Width 0.1 mm ≪ √(h/κ) = 0.68 mm: the free twist 12Δε/(π²h) (8 cells through the staircase: −0.65 %)."""
    result = solve(ribbon(0.1, 2.0, Model(fidelity="balanced")))
    assert result.completed
    fit = result.final["shape_fit"]
    assert fit["kind"] == "helicoid"
    expected = natural_curvature(2.0)
    assert abs(fit["twist_rate"]) == pytest.approx(expected, rel=0.02)
    assert abs(fit["cross_section_rotation"]["twist_rate"]) == pytest.approx(expected, rel=0.02)


def test_wide_twisted_nematic_ribbon_coils_on_a_cylinder():
    """Width 4 mm ≫ √(h/κ) = 0.30 mm: the saddle gives way (a bifurcation) to a cylinder of curvature
    (1 − ν) κ about one of the ±45° directions (bending energy of a developable shape, minimised)."""
    result = solve(ribbon(4.0, 10.0, Model(fidelity="fast")))
    assert result.completed
    assert [e["kind"] for e in result.stability["events"]] == ["bifurcation"]
    fit = result.final["shape_fit"]
    assert fit["kind"] == "cylinder"
    assert 1.0 / fit["radius"] == pytest.approx((1.0 - 0.3) * natural_curvature(10.0), rel=0.03)
    axis = np.array(fit["axis"])
    diagonal = max(abs(axis @ np.array([1.0, 1.0, 0.0])), abs(axis @ np.array([1.0, -1.0, 0.0]))) / math.sqrt(2)
    assert diagonal > 0.99


def test_strip_cut_at_an_angle_to_its_director_coils_into_a_helix():
    """A splay strip whose director is at ψ = 30° to its length: a helix of pitch angle ψ on a cylinder of
    the ψ = 0 strip's radius π²h/(12Δε)."""
    psi = 30.0
    result = solve(scene(Geometry(shape="rectangle", length=10.0, width=0.3, thickness=Thickness(value=H)),
                         Director(profile="splay", tilt_bottom=90.0, tilt_top=0.0,
                                  in_plane=InPlane(pattern="uniform", angle=psi)),
                         10.0, Model(fidelity="fast", cells_through_thickness=8)))
    assert result.completed
    fit = result.final["shape_fit"]
    assert fit["kind"] == "cylinder"
    assert 1.0 / fit["radius"] == pytest.approx(natural_curvature(10.0), rel=0.02)
    tangents = np.diff(result.shape.position, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1)[:, None]
    pitch = np.degrees(np.arcsin(np.abs(tangents @ np.array(fit["axis"]))))
    assert pitch.mean() == pytest.approx(psi, abs=0.5)
