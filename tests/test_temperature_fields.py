"""Temperature fields (issue 9): a gradient and a Python callable, per cell, in static and dynamic runs."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lcfilm.api import solve
from lcfilm.models import choose
from lcfilm.scene import Director, Geometry, Ply, Scene, SceneError, Temperature, Thickness
from lcfilm.scene_loads import Dynamics

BILAYER = Scene(name="bilayer", geometry=Geometry(length=10.0, width=1.0, thickness=Thickness(value=0.05)),
                layers=(Ply(fraction=0.5, tilt=90.0), Ply(fraction=0.5, tilt=0.0, index=1)),
                director=Director(profile="layers"), temperature=Temperature(start=20.0, end=25.0))
GRADIENT = Temperature(kind="gradient", from_point=(0.0, 0.0), to_point=(10.0, 0.0), start=20.0, end=30.0)


def test_a_linear_temperature_rolls_the_strip_as_its_mean_does():
    # Curvature is linear in the local ΔT (constant α, equal moduli): the turns of T rising linearly
    # from 20 to 30 °C along the strip equal those of the uniform mean, 25 °C.
    uniform = solve(BILAYER)
    field = solve(replace(BILAYER, temperature=GRADIENT))
    assert uniform.completed and field.completed, field.message
    assert field.discretisation["kind"] == "section"
    assert field.final["turns"] == pytest.approx(uniform.final["turns"], rel=2e-3)
    assert field.final["temperature_min"] == pytest.approx(20.0, abs=0.5)  # cell midpoints
    assert field.final["temperature_max"] == pytest.approx(30.0, abs=0.5)
    # The curvature follows the temperature: the hot end curls more (the cell values, not the mean).
    problem = field.problem
    kappa = problem.curvature_fields()["curvature"].x.array[problem.cell_dofs_scalar]
    rise = problem.temperature_cells - 20.0  # above the reference temperature, per cell
    x = problem.midpoints[:, 0]
    hot, cold = x > 7.0, x < 3.0
    assert kappa[hot].mean() / kappa[cold].mean() == pytest.approx(rise[hot].mean() / rise[cold].mean(), rel=0.05)


def test_a_callable_field_equals_the_same_gradient():
    function = Temperature(kind="function", function=lambda x, y, z, t: 20.0 + x, start=20.0, end=30.0)
    scene = replace(BILAYER, temperature=function)
    assert choose(scene).model == "3d"  # a callable may vary across the width: no section, no half
    gradient = solve(replace(BILAYER, temperature=GRADIENT, model=replace(BILAYER.model, kind="3d",
                                                                        fidelity="fast")))
    called = solve(replace(scene, model=replace(scene.model, fidelity="fast")))
    assert called.final["turns"] == pytest.approx(gradient.final["turns"], rel=1e-9)


def test_a_field_acts_from_the_first_instant_of_a_dynamic_run():
    scene = replace(BILAYER, temperature=GRADIENT, dynamics=Dynamics(end_time=2e-3, time_step=1e-4))
    result = solve(scene)
    assert result.completed, result.message
    assert result.steps[0]["temperature_max"] == pytest.approx(30.0, abs=0.5)
    assert result.final["tip"][2] > result.steps[0]["tip"][2]  # it has started to curl up


def test_field_kinds_are_checked():
    with pytest.raises(SceneError, match="temperature.from"):
        Temperature(kind="gradient", to_point=(1.0, 0.0))
    with pytest.raises(SceneError, match="temperature.function"):
        Temperature(kind="function")
    with pytest.raises(SceneError, match="temperature.function"):
        Temperature(function=lambda x, y, z, t: x)
    with pytest.raises(SceneError, match="temperature.function"):
        solve(replace(BILAYER, temperature=Temperature(kind="function", function=lambda x, y, z, t: np.nan * x)))
    assert np.allclose(GRADIENT.field(np.array([[-5.0, 0, 0], [5.0, 3.0, 0], [20.0, 0, 0]]), 0.0), [20, 25, 30])
