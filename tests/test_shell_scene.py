"""``[model] kind = "shell"``: the Kirchhoff–Love shell (``lcfilm.fem.shell_problem``) as a scene's model, run by
``lcfilm.solve`` like the solid models: Timoshenko's bilayer and the splay's curvature past the solid models'
slenderness limit, a taper's log spiral, ``auto`` choosing it for a film too slender for them, the same answer
on 2 ranks, and the scenes and keys it refuses."""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from lcfilm.plan import fidelity
from lcfilm.run.solve import solve
from lcfilm.scene import Contact, Dynamics, Model, SceneError, Temperature, Thickness
from lcfilm.validation.shell_cases import (
    THICKNESS,
    corner_heights,
    cylinder_corner_heights,
    rolled_bilayer,
    slender_splay,
    tapered_splay,
    three_ply_square,
)

try:
    from conftest import script_on_ranks
except ImportError:  # run as a script under mpirun
    script_on_ranks = None


def rolling_bilayer():
    return rolled_bilayer().scene


def summary(result) -> dict:
    return {"turns": result.final["turns"], "dofs": result.dofs, "completed": result.completed,
            "kind": result.discretisation["kind"]}


@pytest.fixture(scope="module")
def rolled():
    case = rolled_bilayer()
    return case, solve(case.scene)


def test_a_shell_scene_rolls_a_slender_bilayer_to_timoshenko(rolled):
    """L/h = 10⁴ at balanced fidelity (the default size: 0.3 rad of bending per cell): measured +0.13 % from
    Timoshenko's curvature; held to 1 % (the issue's bound)."""
    case, result = rolled
    assert result.completed, result.message
    assert result.discretisation["kind"] == "shell" and result.discretisation["cell"] == "triangle"
    assert result.final["turns"] == pytest.approx(case.turns, rel=0.01)
    # The steps are scaled to the film (hundredths of a kelvin here, not the solid models' 10 K).
    assert len(result.steps) > 5


def test_a_shell_run_writes_its_results_and_frames(tmp_path):
    """The results directory of a shell run is that of a solid one; its frames are wedges from the bottom face
    to the top, the top carried by the fibre (so their height is the film's thickness)."""
    import meshio

    scene = rolling_bilayer()
    scene = replace(scene, temperature=replace(scene.temperature, end=scene.temperature.start + 0.1))
    result = solve(scene, out=tmp_path)
    assert result.completed, result.message
    written = json.loads((tmp_path / "summary.json").read_text())
    assert written["model"]["kind"] == "shell" and written["status"] == "completed"
    frames = sorted((tmp_path / "frames").glob("*.vtu"))
    assert len(frames) == len(result.steps)
    last = meshio.read(frames[-1])
    assert "wedge" in last.cells_dict
    deformed = last.points + last.point_data["displacement"]
    half = len(last.points) // 2
    height = np.linalg.norm(deformed[half:] - deformed[:half], axis=1)
    assert height == pytest.approx(THICKNESS, rel=1e-2)  # the fibre keeps its length (to the strain's size)
    assert {"curvature", "director_tilt_deg", "temperature"} <= set(last.cell_data_dict)


def test_auto_takes_the_shell_for_a_film_too_slender_for_the_solid_models():
    """A 2 µm × 20 mm splay strip (L/h = 10⁴), which the solid models refuse: auto solves it with the shell, to
    the splay's 12 Δε / (π² h) within 1 %; asked for by name, a solid model is still refused."""
    case = slender_splay()
    disc = fidelity.resolve(case.scene)
    assert disc.model == "shell" and "slender" in disc.model_reason
    result = solve(case.scene)
    assert result.completed, result.message
    assert result.final["turns"] == pytest.approx(case.turns, rel=0.01)
    with pytest.raises(SceneError, match="too slender for a solid model"):
        fidelity.resolve(replace(case.scene, model=Model(kind="3d")))


def test_the_shell_rolls_a_tenfold_taper_beyond_the_solid_limit_into_its_log_spiral():
    """h from 20 µm to 2 µm over 4.8 mm, 2 400 thinnest thicknesses (refused by the solid models since round 1's
    2 % on it): the local splay curvature integrated, measured −0.33 %, held to 2 %. The thickness is a DG3
    field (exact for a linear taper): cell-constant it was 13 % short on a hundredfold one."""
    case = tapered_splay()
    result = solve(case.scene)
    assert result.completed, result.message
    assert result.discretisation["kind"] == "shell"
    assert result.final["turns"] == pytest.approx(case.turns, rel=0.02)


def test_a_free_three_ply_square_has_the_3d_models_corner_heights():
    """The hot-plate stack on a free 10 mm square, its director at 30° to the edges: a cylinder about the
    direction across it, its corners at two heights (2.64 and 0.20 mm above the centre's tangent plane). Both
    models converge at fast (benchmarks/shell_square.py): the shell's corners lie 0.08 % below the 3D model's
    and 0.21 % below the laminate's cylinder, which leaves out the free edges' boundary layers and the
    mid-surface's offset h/2 (O(h κ) = 0.2 %); held to 0.5 % and 1 %."""
    shell = solve(three_ply_square(kind="shell", fidelity="fast"))
    solid = solve(three_ply_square(kind="3d", fidelity="fast"))
    assert shell.completed and solid.completed and shell.discretisation["kind"] == "shell"
    heights = corner_heights(shell.final["markers"])
    assert heights == pytest.approx(corner_heights(solid.final["markers"]), rel=5e-3)
    cylinder = cylinder_corner_heights(shell.scene)
    assert heights == pytest.approx(cylinder, rel=1e-2)
    # Two heights, not one: the director's angle to the edges sets them (a corner's arc length along it).
    assert cylinder[0] > 10 * cylinder[1] > 0


def test_a_shell_scene_it_cannot_hold_is_refused_naming_the_key():
    slender = rolling_bilayer()
    with pytest.raises(SceneError, match=r"model.kind.*dynamics.damping.stiffness"):
        fidelity.resolve(replace(slender, temperature=replace(slender.temperature, end=slender.temperature.start),
                                 dynamics=Dynamics(end_time=0.01, time_step=1e-3, damping_stiffness=1e-5)))
    through_thickness = Temperature(kind="function", function=lambda x, y, z, t: x)
    with pytest.raises(SceneError, match=r"model.kind.*temperature.kind = 'function'"):
        fidelity.resolve(replace(slender, temperature=through_thickness))
    with pytest.raises(SceneError, match=r"model.kind.*contact.points = 'lobatto'"):
        fidelity.resolve(replace(slender, contact=Contact(points="lobatto")))
    with pytest.raises(SceneError, match="model.cells_through_thickness"):
        Model(kind="shell", cells_through_thickness=2)
    with pytest.raises(SceneError, match="model.cell"):
        Model(kind="shell", cell="tetrahedron")
    with pytest.raises(SceneError, match="model.degree"):
        Model(kind="shell", degree=1)
    # Under auto a solid model's mesh key keeps the slender film off the shell, and says so.
    with pytest.raises(SceneError, match=r"does not now: .*model.cells_through_thickness"):
        fidelity.resolve(replace(slender, model=Model(cells_through_thickness=4)))
    # Past the shell's own round-off window, (L/h)(L/h_e) > 4e6: L/h = 10⁵ on cells of 0.05 mm.
    thinner = replace(slender, geometry=replace(slender.geometry, thickness=Thickness(kind="uniform", value=2e-4)),
                      model=Model(kind="shell", size=0.05))
    with pytest.raises(SceneError, match=r"model.size.*at least 0.5 mm"):
        fidelity.resolve(thinner)
    # Auto with what the shell does not hold falls back to the solid models, which refuse it and say why the
    # shell does not take it either.
    with pytest.raises(SceneError, match=r"too slender.*the shell, once it holds the scene.*temperature.kind"):
        fidelity.resolve(replace(slender, temperature=through_thickness, model=Model()))


@pytest.mark.mpi
def test_a_shell_scene_solves_the_same_on_two_ranks(rolled, tmp_path):
    parallel = script_on_ranks(__file__, tmp_path / "rolled.json")
    serial = summary(rolled[1])
    assert parallel["completed"] and parallel["kind"] == "shell" and parallel["dofs"] == serial["dofs"]
    # The partition changes the round-off, which the slender film's tangent amplifies (test_shell: 5e-7).
    assert parallel["turns"] == pytest.approx(serial["turns"], rel=1e-5)


if __name__ == "__main__":  # under mpirun: the rolled bilayer, written by rank 0
    result = summary(solve(rolling_bilayer()))
    if MPI.COMM_WORLD.rank == 0:
        Path(sys.argv[1]).write_text(json.dumps(result))
