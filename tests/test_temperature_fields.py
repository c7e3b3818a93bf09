"""Temperature fields (issue 9): a gradient and a Python callable, per cell, in static and dynamic runs."""

from __future__ import annotations

import json
import os
import subprocess
from dataclasses import replace

import numpy as np
import pytest
import tomllib
from conftest import lcfilm_command, run_cli
from test_dynamics import _wait_and_kill

from lcfilm.plan.checks import scene_warnings
from lcfilm.plan.heat_exchange import time_constants
from lcfilm.plan.models import choose
from lcfilm.run.solve import solve
from lcfilm.scene import Director, Geometry, Ply, Scene, SceneError, Temperature, Thickness, scene_from_dict
from lcfilm.scene.loads import Dynamics
from lcfilm.scene.temperature import temperature_from_dict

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
    kappa = problem.quantities.curvature_fields()["curvature"].x.array[problem.material.cell_dofs]
    rise = problem.thermal.cell_values - 20.0  # above the reference temperature, per cell
    x = problem.cells.midpoints[:, 0]
    hot, cold = x > 7.0, x < 3.0
    assert kappa[hot].mean() / kappa[cold].mean() == pytest.approx(rise[hot].mean() / rise[cold].mean(), rel=0.05)


def test_a_callable_field_equals_the_same_gradient(tmp_path):
    function = Temperature(kind="function", function=lambda x, y, z, t: 20.0 + x, start=20.0, end=30.0)
    scene = replace(BILAYER, temperature=function)
    assert choose(scene).model == "3d"  # a callable may vary across the width: no section, no half
    gradient = solve(replace(BILAYER, temperature=GRADIENT, model=replace(BILAYER.model, kind="3d",
                                                                        fidelity="fast")))
    called = solve(replace(scene, model=replace(scene.model, fidelity="fast")), out=tmp_path)
    assert called.final["turns"] == pytest.approx(gradient.final["turns"], rel=1e-9)
    # The frames carry the field cell by cell (what `lcfilm render --field temperature` colours by).
    meshio = pytest.importorskip("meshio")
    frame = meshio.read(sorted((tmp_path / "frames").glob("*.vtu"))[-1])
    cells = np.concatenate(frame.cell_data["temperature"])
    assert cells.min() == pytest.approx(called.final["temperature_min"], abs=1e-9)
    assert cells.max() == pytest.approx(called.final["temperature_max"], abs=1e-9)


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


# A strip lying just above the plate, its material unmoved by temperature (so the rule alone is tested).
HOT_PLATE = """
name = "hot-plate rule"
[geometry]
length = 10.0
width = 1.0
thickness = 0.05
[material]
alpha_parallel = 0.0
alpha_perpendicular = 0.0
[temperature]
kind = "hot-plate"
plate = 70.0
far = 33.0
distance = 5.0
gap = 1e-3
[supports]
clamp = "none"
[gravity]
[contact]
plane = {plane}
[dynamics]
end_time = 4e-4
time_step = 2e-4
[model]
fidelity = "fast"
"""


def _hot_plate(plane: float):
    return solve(scene_from_dict(tomllib.loads(HOT_PLATE.format(plane=plane))))


@pytest.mark.parametrize("height, expected", [(0.5e-3, 70.0), (2e-3, 33.0)])
def test_hot_plate_counts_a_film_within_its_gap_as_touching(height, expected):
    """1 µm is the stated gap: a strip 0.5 µm above the plate has the plate's temperature throughout; one
    2 µm above touches nowhere and is at ``far`` (it falls 0.2 µm in a step: still out of reach)."""
    result = _hot_plate(-height)
    assert result.completed, result.message
    for step in result.steps:
        assert step["temperature_min"] == pytest.approx(expected, abs=1e-12)
        assert step["temperature_max"] == pytest.approx(expected, abs=1e-12)


def test_hot_plate_switched_on_over_its_rise_time():
    """With rise_time the rule's temperatures are reached linearly in time from the material's reference
    temperature (20 °C): a strip lying within the gap is at 20 + (70 − 20) t / 0.3 ms, then at 70."""
    data = tomllib.loads(HOT_PLATE.format(plane=-0.5e-3))
    data["temperature"]["rise_time"] = 3e-4
    data["dynamics"]["end_time"] = 6e-4
    data["dynamics"]["max_step"] = 1e-4
    data["dynamics"]["time_step"] = 1e-4
    result = solve(scene_from_dict(data))
    assert result.completed, result.message
    for step in result.steps:
        expected = 20.0 + 50.0 * min(step["time"] / 3e-4, 1.0)
        assert step["temperature_min"] == pytest.approx(expected, abs=1e-9)
        assert step["temperature_max"] == pytest.approx(expected, abs=1e-9)
    assert result.steps[-1]["temperature_max"] == 70.0


def test_hot_plate_falls_linearly_with_the_distance_from_the_contact_region():
    """The strip tilted rigidly (its end at x = 10 raised by 5 µm): it touches where 5e-4 x ≤ 1 µm, x ≤ 2 mm,
    and each cell is at 70 − 37 min((x − 2)/5, 1) °C, within the rule's discretisation of the contact region
    (half a cell: the distance is measured to the touching nodes)."""
    result = _hot_plate(0.0)
    problem = result.problem
    block = problem.kin.gdim
    x = problem.kin.reference_points(problem.V.tabulate_dof_coordinates())[:, 0]
    problem.u.x.array[:] = 0.0
    problem.u.x.array[block - 1::block] = 5e-4 * x
    T = problem.thermal.at(0.0)
    midpoint_x = problem.cells.midpoints[:, 0]
    expected = 70.0 - 37.0 * np.clip((midpoint_x - 2.0) / 5.0, 0.0, 1.0)
    cell = problem.disc.size
    assert np.abs(T - expected).max() <= 37.0 * 0.5 * cell / 5.0 + 1e-9
    assert T.max() == 70.0 and T.min() == pytest.approx(33.0)


def test_hot_plate_keeps_the_last_contact_region_while_the_film_is_off_the_plate():
    """The tilted strip of the test above, then lifted 1 mm clear of the plate (a hop): no point is within
    the gap, and each cell keeps the temperature of the region it last touched with, rather than dropping
    to ``far`` (a film that has never touched is at ``far``: the parametrised test above)."""
    problem = _hot_plate(0.0).problem
    block = problem.kin.gdim
    x = problem.kin.reference_points(problem.V.tabulate_dof_coordinates())[:, 0]
    problem.u.x.array[:] = 0.0
    problem.u.x.array[block - 1::block] = 5e-4 * x
    touching = problem.thermal.at(0.0)
    problem.u.x.array[block - 1::block] += 1.0
    assert np.array_equal(problem.thermal.at(0.0), touching)
    assert touching.min() == pytest.approx(33.0) and touching.max() == 70.0


@pytest.mark.parametrize("height, rule", [(0.5e-3, 70.0), (5e-3, 33.0)])
def test_hot_plate_with_a_lag_approaches_the_rule_exponentially(height, rule, tmp_path):
    """With ``lag`` τ every cell starts at the material's reference temperature (20 °C) and follows the
    rule's temperature, here constant (the strip touching throughout, or nowhere: 5 µm above the plate, it
    falls 3.1 µm in 0.8 ms): T = T_r + (20 − T_r) exp(−t/τ) at every step, exactly (the step is the exact
    solution, whatever its size). Resumed from its checkpoint with a later end time, the run goes on along
    the same curve: the lagging temperatures are part of the checkpoint."""
    data = tomllib.loads(HOT_PLATE.format(plane=-height))
    data["temperature"]["lag"] = 2e-4
    data["dynamics"].update(end_time=4e-4, time_step=1e-4, max_step=1e-4)
    data["output"] = {"checkpoint_every": 1}
    scene = scene_from_dict(data)
    first = solve(scene, out=tmp_path)
    assert first.completed, first.message
    extended = solve(replace(scene, dynamics=replace(scene.dynamics, end_time=8e-4)), out=tmp_path, resume=True)
    assert extended.completed, extended.message
    assert extended.resumed["time"] == pytest.approx(4e-4)
    steps = json.loads((tmp_path / "summary.json").read_text())["steps"]
    assert steps[-1]["time"] == pytest.approx(8e-4)
    for step in steps:
        expected = rule + (20.0 - rule) * np.exp(-step["time"] / 2e-4)
        assert step["temperature_min"] == pytest.approx(expected, abs=1e-9)
        assert step["temperature_max"] == pytest.approx(expected, abs=1e-9)


def test_hot_plate_is_checked():
    with pytest.raises(SceneError, match="temperature.distance"):
        Temperature(kind="hot-plate", plate=70.0, far=33.0)
    with pytest.raises(SceneError, match="temperature.gap"):
        Temperature(kind="hot-plate", plate=70.0, far=33.0, distance=5.0, gap=0.0)
    with pytest.raises(SceneError, match="temperature.rise_time"):
        Temperature(kind="hot-plate", plate=70.0, far=33.0, distance=5.0, rise_time=-1.0)
    instantaneous = scene_from_dict(tomllib.loads(HOT_PLATE.format(plane=0.0)))
    assert [w for w in scene_warnings(instantaneous) if "without a lag is instantaneous" in w
            and "37 K × its width / 5 mm" in w]
    lagged = replace(instantaneous, temperature=replace(instantaneous.temperature, lag=1e-3))
    assert scene_warnings(lagged) == []
    with pytest.raises(SceneError, match="temperature.lag"):
        Temperature(kind="hot-plate", plate=70.0, far=33.0, distance=5.0, lag=0.0)
    with pytest.raises(SceneError, match="temperature.lag: only kind = 'hot-plate'"):
        Temperature(kind="heat-exchange", plate=70.0, air=25.0, initial=25.0, lag=1.0)
    with pytest.raises(SceneError, match="temperature.rise_time: only kind = 'hot-plate'"):
        Temperature(kind="heat-exchange", plate=70.0, air=25.0, initial=25.0, rise_time=1.0)
    with pytest.raises(SceneError, match="temperature.plate"):
        Temperature(plate=70.0)
    with pytest.raises(SceneError, match="temperature.kind: 'hot-plate' follows"):
        Scene(temperature=Temperature(kind="hot-plate", plate=70.0, far=33.0, distance=5.0))
    with pytest.raises(SceneError, match="temperature.start"):
        scene_from_dict(tomllib.loads(HOT_PLATE.format(plane=0.0).replace("far = 33.0", "far = 33.0\nstart = 20.0")))


@pytest.mark.parametrize("lag", [None, 2e-4])
def test_hot_plate_follows_a_falling_strip_on_two_ranks(write_scene, tmp_path, lag):
    """Let go 1.5 µm above the plate, the strip comes within the 1 µm gap after falling 0.5 µm, at
    √(2 · 0.5 µm / g) = 0.32 ms. Each step's temperature comes from the state at its start, and the history
    shows the rule at each recorded state: far at 0.2 ms (fallen 0.2 µm), plate from 0.4 ms (fallen 0.8 µm).
    With a lag τ the cells follow that rule from 20 °C: towards 33 °C over the first step (to 0.2 ms), then
    towards 70. 2 ranks give the same sequence."""
    text = HOT_PLATE.format(plane=-1.5e-3).replace("end_time = 4e-4", "end_time = 8e-4")
    if lag is not None:
        text = text.replace("gap = 1e-3", f"gap = 1e-3\nlag = {lag}")
    serial = solve(scene_from_dict(tomllib.loads(text)))
    assert serial.completed, serial.message
    ranges = [(s["temperature_min"], s["temperature_max"]) for s in serial.steps]
    rule = [33.0, 33.0, 70.0, 70.0, 70.0]
    if lag is None:
        expected = rule
    else:  # the exact step from each state to the rule's temperature at the step's end, T_0 = 20 °C
        expected = [20.0]
        for target, (before, after) in zip(rule[1:], zip(serial.steps, serial.steps[1:])):
            expected.append(target + (expected[-1] - target) * np.exp(-(after["time"] - before["time"]) / lag))
    assert np.allclose(ranges, [(T, T) for T in expected], rtol=0, atol=1e-9)
    completed = run_cli("run", str(write_scene(text, "hot.toml")), "--out", str(tmp_path / "two"), mpi=2)
    assert completed.returncode == 0, completed.stderr[-2000:]
    steps = json.loads((tmp_path / "two" / "summary.json").read_text())["steps"]
    assert np.allclose([(s["temperature_min"], s["temperature_max"]) for s in steps], ranges, rtol=0, atol=1e-9)


# The heat balance, on a strip unmoved by temperature (α = 0): lying on the plate, or clamped flat at a gap.
HEAT_EXCHANGE = """
name = "heat exchange"
[geometry]
length = 10.0
width = 1.0
thickness = 0.02
[material]
alpha_parallel = 0.0
alpha_perpendicular = 0.0
density = 1.2e-9
[temperature]
kind = "heat-exchange"
plate = 70.0
air = 25.0
initial = 25.0
specific_heat = 1500.0
air_conductivity = 0.026
air_film_coefficient = 10.0
air_gap = 5e-6
[supports]
clamp = "{clamp}"
{gravity}
[contact]
plane = {plane}
[dynamics]
end_time = {end}
time_step = 1e-3
[model]
fidelity = "fast"
"""


def _exchange_closed_form(gap_mm: float, t: np.ndarray) -> np.ndarray:
    """T(t) at a fixed gap, from the balance's own closed form (SI): T_eq + (T0 − T_eq) exp(−t/τ)."""
    H = 0.026 / (gap_mm * 1e-3 + 5e-6)
    capacity = 1200.0 * 1500.0 * 20e-6  # ρ c h, J/(m² K)
    equilibrium = (H * 70.0 + 10.0 * 25.0) / (H + 10.0)
    return equilibrium + (25.0 - equilibrium) * np.exp(-t * (H + 10.0) / capacity)


def test_heat_exchange_of_a_film_lying_on_the_plate_approaches_it_exponentially():
    """Touching (g = 0): τ = ρ c h / (k_air/g0 + h_air) = 6.9 ms, T_eq = 69.91 °C; exact at every step."""
    text = HEAT_EXCHANGE.format(clamp="none", gravity="[gravity]", plane=0.0, end=0.05)
    result = solve(scene_from_dict(tomllib.loads(text)))
    assert result.completed, result.message
    t = np.array([s["time"] for s in result.steps])
    expected = _exchange_closed_form(0.0, t)
    for key in ("temperature_min", "temperature_max"):
        assert np.allclose([s[key] for s in result.steps], expected, rtol=0, atol=1e-9)
    assert result.steps[-1]["temperature_min"] > 69.8  # 7 τ
    # Its time constants, and the warning that 0.05 s is far shorter than a lifted film's cooling in the air.
    touching, in_air = time_constants(result.scene.temperature, 1.2e-9, 0.02)
    assert touching == pytest.approx(1200.0 * 1500.0 * 20e-6 / (0.026 / 5e-6 + 10.0), rel=1e-12)
    assert in_air == pytest.approx(1200.0 * 1500.0 * 20e-6 / 10.0, rel=1e-12)  # 3.6 s
    assert [w for w in result.warnings if "cooling time in the air, ρ c h / h_air = 3.6 s" in w
            and "at most 1.4 %" in w]  # 1 − exp(−0.05/3.6)


def test_heat_exchange_of_a_film_held_at_a_gap_settles_on_its_steady_profile(write_scene, tmp_path):
    """Clamped flat 0.2 mm above the plate (H = 0.127 kW/m²/K, τ = 262 ms): the same closed form, and
    after 5 s (19 τ) the steady T_eq(g) = (H T_plate + h_air T_air)/(H + h_air) = 66.70 °C."""
    text = HEAT_EXCHANGE.format(clamp="x-min", gravity="", plane=-0.2, end=5.0).replace(
        "time_step = 1e-3", "time_step = 0.05\nmax_step = 0.05")
    result = solve(scene_from_dict(tomllib.loads(text)))
    assert result.completed, result.message
    t = np.array([s["time"] for s in result.steps])
    assert np.allclose([s["temperature_max"] for s in result.steps], _exchange_closed_form(0.2, t), rtol=0,
                       atol=1e-9)
    H = 0.026 / (0.2e-3 + 5e-6)
    assert result.steps[-1]["temperature_min"] == pytest.approx((H * 70.0 + 250.0) / (H + 10.0), abs=1e-4)
    assert not [w for w in result.warnings if "cooling time" in w]  # 5 s: longer than the 3.6 s
    # Two ranks (the faces' nodes gathered from both): the same temperatures.
    completed = run_cli("run", str(write_scene(text, "gap.toml")), "--out", str(tmp_path / "two"), mpi=2)
    assert completed.returncode == 0, completed.stderr[-2000:]
    steps = json.loads((tmp_path / "two" / "summary.json").read_text())["steps"]
    assert np.allclose([s["temperature_max"] for s in steps], [s["temperature_max"] for s in result.steps],
                       rtol=0, atol=1e-9)


def _exchange_ramped(gap_mm: float, t: np.ndarray, times, plates) -> np.ndarray:
    """T(t) at a fixed gap under a plate that follows a piecewise linear table, from 25 °C: on each piece
    T_eq(t) is linear at rate c and T = T_eq − c τ + (T_a − T_eq(a) + c τ) exp(−(t − a)/τ)."""
    H = 0.026 / (gap_mm * 1e-3 + 5e-6)
    tau = 1200.0 * 1500.0 * 20e-6 / (H + 10.0)
    knots = np.array([*times, np.inf])
    plate_values = np.array([*plates, plates[-1]])
    out, T_a = np.empty_like(t), 25.0
    for a, b, p_a, p_b in zip(knots[:-1], knots[1:], plate_values[:-1], plate_values[1:]):
        rate = 0.0 if np.isinf(b) else (p_b - p_a) / (b - a) * H / (H + 10.0)
        eq_a = (H * p_a + 250.0) / (H + 10.0)
        piece = (t >= a) & (t <= b)
        s = t[piece] - a
        out[piece] = eq_a + rate * s - rate * tau + (T_a - eq_a + rate * tau) * np.exp(-s / tau)
        if np.isfinite(b):
            T_a = eq_a + rate * (b - a) - rate * tau + (T_a - eq_a + rate * tau) * np.exp(-(b - a) / tau)
    return out


def test_heat_exchange_follows_a_plate_raised_during_the_run():
    """The plate held at 70 °C, raised to 90 °C between 0.5 and 1 s, then held (the seed's plate raised past
    T_g): clamped 0.2 mm above it (τ = 262 ms). Each step is the scheme's own exact update with the plate
    held at the step's end, T_{n+1} = T_eq(t_{n+1}) + (T_n − T_eq(t_{n+1})) exp(−Δt/τ), to round-off; and
    that is within its first-order lag of the balance's exact solution for a ramped plate: on a steady ramp
    of T_eq at rate c = 40 K/s × H/(H + h_air) = 37.1 K/s it lags by c (τ − Δt/(exp(Δt/τ) − 1)) ≈ c Δt/2 =
    0.37 K at Δt = 20 ms (measured 0.31 K). It settles on T_eq(90 °C) = 85.27 °C; a plate that was not
    raised would leave it at 66.70 °C."""
    text = HEAT_EXCHANGE.format(clamp="x-min", gravity="", plane=-0.2, end=4.0).replace(
        "time_step = 1e-3", "time_step = 0.02\nmax_step = 0.02").replace(
        "plate = 70.0", "plate = { time = [0.0, 0.5, 1.0], value = [70.0, 70.0, 90.0] }")
    scene = scene_from_dict(tomllib.loads(text))
    assert scene.temperature.plate == 70.0 and scene.temperature.end == 90.0
    assert scene.temperature.plate_at(0.75) == pytest.approx(80.0)
    result = solve(scene)
    assert result.completed, result.message
    t = np.array([s["time"] for s in result.steps])
    got = np.array([s["temperature_max"] for s in result.steps])
    H = 0.026 / (0.2e-3 + 5e-6)
    tau = 1200.0 * 1500.0 * 20e-6 / (H + 10.0)
    equilibrium = (H * np.interp(t, (0.0, 0.5, 1.0), (70.0, 70.0, 90.0)) + 250.0) / (H + 10.0)
    scheme = [25.0]
    for dt, target in zip(np.diff(t), equilibrium[1:]):
        scheme.append(target + (scheme[-1] - target) * np.exp(-dt / tau))
    assert np.allclose(got, scheme, rtol=0, atol=1e-9)
    expected = _exchange_ramped(0.2, t, (0.0, 0.5, 1.0), (70.0, 70.0, 90.0))
    rate = 40.0 * H / (H + 10.0)
    assert np.max(np.abs(got - expected)) < rate * 0.02 / 2
    assert np.max(np.abs(got - expected)[t > 3.0]) < 0.01
    assert got[-1] == pytest.approx((H * 90.0 + 250.0) / (H + 10.0), abs=0.01)


def test_a_plate_temperature_table_is_checked():
    base = dict(kind="heat-exchange", air=25.0, initial=25.0)
    with pytest.raises(SceneError, match="temperature.plate.time"):
        Temperature(**base, plate_time=(0.0, 1.0), plate_value=(70.0,))
    with pytest.raises(SceneError, match=r"temperature.plate.time\[0\]"):
        Temperature(**base, plate_time=(0.5,), plate_value=(70.0,))
    with pytest.raises(SceneError, match="temperature.plate"):
        Temperature(kind="uniform", plate_time=(0.0,), plate_value=(70.0,))
    with pytest.raises(SceneError, match="not both"):
        Temperature(**base, plate=80.0, plate_time=(0.0,), plate_value=(70.0,))
    data = {"kind": "heat-exchange", "air": 25.0, "initial": 25.0, "plate": {"time": [0.0], "values": [70.0]}}
    with pytest.raises(SceneError, match="temperature.plate"):
        temperature_from_dict(data)
    data["plate"] = {"time": [0.0, 1.0], "value": [70.0, "hot"]}
    with pytest.raises(SceneError, match="temperature.plate.value"):
        temperature_from_dict(data)
    data["plate"] = [70.0, 80.0]
    with pytest.raises(SceneError, match=r"temperature\.plate: expected a number or a table"):
        temperature_from_dict(data)


def test_heat_exchange_is_checked():
    with pytest.raises(SceneError, match="temperature.initial"):
        Temperature(kind="heat-exchange", plate=70.0, air=25.0)
    with pytest.raises(SceneError, match="temperature.air_gap"):
        Temperature(kind="heat-exchange", plate=70.0, air=25.0, initial=25.0, air_gap=0.0)
    with pytest.raises(SceneError, match="temperature.far"):
        Temperature(kind="heat-exchange", plate=70.0, air=25.0, initial=25.0, far=30.0)
    with pytest.raises(SceneError, match="temperature.air"):
        Temperature(air=25.0)


def test_a_killed_heat_exchange_run_resumes_to_the_same_temperatures(write_scene, tmp_path):
    """The cells' temperatures are state: they go into the checkpoint, and a resumed run repeats the
    uninterrupted one bit for bit."""
    text = HEAT_EXCHANGE.format(clamp="none", gravity="[gravity]", plane=0.0, end=0.3)
    text += "[output]\ncheckpoint_every = 10\n"
    scene_file = write_scene(text, "heat.toml")
    full, part = tmp_path / "full", tmp_path / "part"
    assert run_cli("run", str(scene_file), "--out", str(full)).returncode == 0
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    process = subprocess.Popen(lcfilm_command() + ["run", str(scene_file), "--out", str(part)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    _wait_and_kill(process, part / "history.csv", rows=45)
    resumed = run_cli("run", "--resume", str(part))
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    a = json.loads((full / "summary.json").read_text())["steps"]
    b = json.loads((part / "summary.json").read_text())["steps"]
    assert [s["temperature_min"] for s in a] == [s["temperature_min"] for s in b]
    assert len(a) == len(b) > 300
