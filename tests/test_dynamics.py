"""Inertia against known answers (issue 9): a cantilever's free vibration and its energy, a strip dropped
onto the plate, restart from a checkpoint, two ranks."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time

import numpy as np
import pytest
import tomllib
from conftest import lcfilm_command, mpirun, run_cli

from lcfilm.fem.terms.contact import SMOOTHING
from lcfilm.fem.terms.inertia import alpha_parameters
from lcfilm.post.records import read_steps
from lcfilm.run.checkpoint import CheckpointError
from lcfilm.run.solve import solve
from lcfilm.scene import Scene, SceneError, Solver, Temperature, scene_from_dict
from lcfilm.scene.loads import Contact, Dynamics

L, H, E, RHO = 10.0, 0.05, 1000.0, 1.2e-9
# Euler–Bernoulli: ω1 = λ1² √(EI / (ρA L⁴)) per unit width, λ1 = 1.8751 (clamped–free).
PERIOD = 2.0 * np.pi / (1.87510407**2 * np.sqrt((E * H**3 / 12.0) / (RHO * H * L**4)))

# A bilayer cantilever (equal moduli) whose temperature rises by 0.1 K in 0.1 ms (a 135th of its
# first period): it then swings about its new, slightly curled equilibrium (amplitude 0.5 % of L).
VIBRATING = f"""
name = "vibrating cantilever"
[geometry]
length = {L}
width = 1.0
thickness = {H}
[[layers]]
fraction = 0.5
tilt = 90.0
[[layers]]
fraction = 0.5
tilt = 0.0
[temperature]
kind = "table"
time = [0.0, 1.0e-4, 1.0]
value = [20.0, 20.1, 20.1]
[dynamics]
end_time = {10.25 * PERIOD}
time_step = 1.0e-5
max_step = {PERIOD / 40}
rho_infinity = 1.0
[model]
fidelity = "balanced"
"""

# A flat strip 0.5 mm above the plate, let go.
DROPPED = """
name = "dropped strip"
[geometry]
length = 10.0
width = 1.0
thickness = 0.05
[material]
alpha_parallel = 0.0
alpha_perpendicular = 0.0
[temperature]
start = 20.0
end = 20.0
[supports]
clamp = "none"
[gravity]
[contact]
plane = -0.5
[dynamics]
end_time = {end_time}
time_step = 2e-4
max_step = 4e-4
[model]
fidelity = "fast"
[output]
checkpoint_every = 10
markers = [[5.0, 0.0]]
"""


def _scene(text: str) -> Scene:
    return scene_from_dict(tomllib.loads(text))


@pytest.fixture(scope="module")
def vibration():
    return solve(_scene(VIBRATING))


def _upward_crossings(t: np.ndarray, z: np.ndarray) -> np.ndarray:
    return np.array([t[i] - z[i] * (t[i + 1] - t[i]) / (z[i + 1] - z[i])
                     for i in range(len(z) - 1) if z[i] < 0.0 <= z[i + 1]])


def test_cantilever_swings_at_its_euler_bernoulli_period(vibration):
    assert vibration.completed, vibration.message
    steps = vibration.steps
    t = np.array([s["time"] for s in steps])
    z = np.array([s["tip"][2] for s in steps])
    swinging = t > 0.5 * PERIOD
    centre = 0.5 * (z[swinging].max() + z[swinging].min())
    crossings = _upward_crossings(t[swinging], z[swinging] - centre)
    assert len(crossings) >= 9
    period = np.diff(crossings).mean()
    assert period == pytest.approx(PERIOD, rel=0.01)
    assert 1e-3 * L < np.ptp(z[swinging]) / 2 < 1e-2 * L  # small: the linear answer holds


def _damped_cantilever(max_step: float, time_step: float = 1e-5, step_error: float | None = None):
    """The vibrating cantilever at ρ∞ = 0.8 (its unresolved modes damped: the step error estimate counts), fast,
    3.25 periods; its first period from the tip's upward crossings."""
    text = (VIBRATING.replace("rho_infinity = 1.0", "rho_infinity = 0.8").replace('"balanced"', '"fast"')
            .replace(f"end_time = {10.25 * PERIOD}", f"end_time = {3.25 * PERIOD}")
            .replace("time_step = 1.0e-5", f"time_step = {time_step}")
            .replace(f"max_step = {PERIOD / 40}", f"max_step = {max_step}"
                     + ("" if step_error is None else f"\nstep_error = {step_error}")))
    result = solve(_scene(text))
    assert result.completed, result.message
    t = np.array([s["time"] for s in result.steps])
    z = np.array([s["tip"][2] for s in result.steps])
    swinging = t > 0.5 * PERIOD
    crossings = _upward_crossings(t[swinging], z[swinging] - 0.5 * (z[swinging].max() + z[swinging].min()))
    assert len(crossings) >= 2, f"the tip crossed its mean upwards {len(crossings)} time(s) in 3.25 periods"
    return result, np.diff(crossings).mean()


def test_adaptive_steps_resolve_the_motion_by_their_error_estimate():
    """Steps allowed to grow to a quarter period: the Newton-count controller alone grows them (4–6 Newton
    iterations a step, a 10th to a 4th of a period) and the period comes out 18 % long; held to the default error
    estimate (10⁻³ of √area a step) they stay near a 24th of a period, and the period is Euler–Bernoulli's to
    2 %: what fixed steps of a 40th to a 160th give (0.2–1.4 % from it, the spread of a period measured over
    three swings at `fast`)."""
    controlled, period = _damped_cantilever(PERIOD / 4)
    record = controlled.dynamics
    assert record["step_error_controlled"] and record["adaptive_steps"]
    assert period == pytest.approx(PERIOD, rel=0.02)
    # Not rejected for its estimate, a step may exceed the tolerance: measured 2.1× (6.8e-3 against 3.2e-3 mm).
    assert record["largest_step_error_mm"] <= 1.5**3 * record["step_error_tolerance_mm"]
    _, uncontrolled = _damped_cantilever(PERIOD / 4, step_error=1.0)
    assert uncontrolled > 1.1 * PERIOD
    # Fixed quarter-period steps are taken as asked, and the run says they do not resolve the motion.
    fixed, _ = _damped_cantilever(PERIOD / 4, time_step=PERIOD / 4)
    assert len(fixed.steps) - 1 == 13 and fixed.dynamics["step_error_controlled"] is False
    assert any("not resolved in time" in w for w in fixed.warnings)


def test_energy_is_conserved_without_dissipation(vibration):
    steps = [s for s in vibration.steps if s["time"] > 2e-4]  # after the temperature has settled
    total = np.array([s["total_energy"] for s in steps])
    kinetic = max(s["kinetic_energy"] for s in steps)
    # Drift over ten periods relative to the energy that swings between kinetic and elastic.
    assert np.abs(total - total[0]).max() < 5e-3 * kinetic
    assert vibration.dynamics["energy_growth"] < 1e-3
    # The energy balance over the run, the 0.1 K ramp included: the thermal strains' work is the mechanical
    # energy's change (measured: 1e-6 of it over three periods; the energy-momentum step is exact at ρ∞ = 1).
    balance = vibration.dynamics["energy_balance"]
    assert balance["thermal_work"] > 0 and balance["damping_loss"] == 0.0
    assert abs(balance["numerical_dissipation_share"]) < 1e-4
    # At ρ∞ = 1 the step error estimate is reported, not used (the undamped membrane modes would rule it).
    assert vibration.dynamics["step_error_controlled"] is False and vibration.dynamics["largest_step_error_mm"] > 0


@pytest.mark.parametrize("rho_infinity", [1.0, 0.8])
def test_the_energy_balance_books_the_damping(rho_infinity):
    """Mass and stiffness damping: the thermal work is the mechanical energy's change plus the damping's loss, to
    1e-6 at ρ∞ = 1 (measured: 5e-9); at ρ∞ = 0.8 generalized-α dissipates as well, and the balance says how
    much (positive, and small for a motion its steps resolve)."""
    text = (VIBRATING.replace("rho_infinity = 1.0", f"rho_infinity = {rho_infinity}\ndamping = {{ mass = 30.0, "
                              "stiffness = 1.0e-5 }").replace('"balanced"', '"fast"')
            .replace(f"end_time = {10.25 * PERIOD}", f"end_time = {2 * PERIOD}"))
    result = solve(_scene(text))
    assert result.completed, result.message
    balance = result.dynamics["energy_balance"]
    assert balance["damping_loss"] > 0.3 * balance["thermal_work"] > 0
    if rho_infinity == 1.0:
        assert abs(balance["numerical_dissipation_share"]) < 1e-6
    else:
        assert 0.0 < balance["numerical_dissipation_share"] < 0.1


def test_a_film_at_rest_sinks_into_the_contact_ramp_by_its_width_over_root_2():
    """A flat strip lying on the plate in a time step carries its weight ρ g h on the contact law's soft first
    slope k_s, k_s ε = 8 ρ g h, deep in its quadratic start k_s p²/(4 ε): p = ε/√2, once its bounce in the ramp
    has died out (it starts on the plate, not in it: p within 0.1 % at 20 ms)."""
    result = solve(_scene(DROPPED.format(end_time=0.02).replace("plane = -0.5", "plane = 0.0")))
    assert result.completed, result.message
    final = result.final
    assert final["penetration_ratio"] == pytest.approx(SMOOTHING / math.sqrt(2.0), rel=1e-2)
    assert final["contact_force"] == pytest.approx(final["weight"], rel=5e-3)  # measured: 1.8e-3 still bouncing
    assert not result.warnings


def test_where_newton_starts_changes_its_cost_not_the_answer():
    """``dynamics.predictor``: the strip dropped onto the plate at fixed steps, Newton to its residual tolerance,
    from the last converged state, from its constant-velocity extrapolation, and from the one of the two with
    the smaller residual. The same heights at every step; auto takes no more iterations than the worse start."""
    fixed = DROPPED.format(end_time=0.03).replace("max_step = 4e-4", "max_step = 2e-4")
    runs = {}
    for predictor in ("previous", "velocity", "auto"):
        result = solve(_scene(fixed.replace("[model]", f'predictor = "{predictor}"\n[model]')))
        assert result.completed, result.message
        assert result.scene.dynamics.predictor == predictor
        runs[predictor] = result
    heights = {k: np.array([s["tip"][2] for s in r.steps]) for k, r in runs.items()}
    iterations = {k: sum(s.get("newton_iterations", 0) for s in r.steps) for k, r in runs.items()}
    assert len(heights["previous"]) == len(heights["velocity"]) == len(heights["auto"]) == 151
    assert np.abs(heights["velocity"] - heights["previous"]).max() < 1e-6  # mm: Newton's tolerance, of a 0.5 mm fall
    assert np.abs(heights["auto"] - heights["previous"]).max() < 1e-6
    assert iterations["auto"] <= max(iterations["previous"], iterations["velocity"])
    with pytest.raises(SceneError, match="dynamics.predictor"):
        Dynamics(predictor="linear")


def test_dropped_strip_never_passes_through_the_plate_nor_gains_energy():
    result = solve(_scene(DROPPED.format(end_time=0.03)))
    assert result.completed, result.message
    steps = result.steps
    h, gap = 0.05, 0.5
    fall = np.sqrt(2.0 * gap / 9810.0)
    assert steps[-1]["time"] > 2 * fall  # it has hit the plate
    assert max(s["penetration_ratio"] for s in steps) < 0.01
    z_bottom = np.array([s["tip"][2] - h / 2 for s in steps])
    assert z_bottom.min() > -gap - 0.01 * h
    total = np.array([s["total_energy"] for s in steps])
    weight = steps[-1]["weight"]
    assert total.max() <= total[0] + 1e-9 * weight * gap
    assert total[-1] < total[0] - 0.01 * weight * gap  # the impact lost energy (numerically: its restitution < 1)
    assert result.dynamics["energy_growth"] < 1e-8  # round-off


def test_newton_stops_once_its_updates_are_far_below_the_step_error(monkeypatch):
    """Error-controlled steps end Newton at an update below 10⁻³ of the step's error tolerance (and contracting)
    instead of at a residual 10⁻⁸ of its first: fewer iterations, and an answer that moves by less than that
    update tolerance. Measured here: 309 Newton iterations against 318, the tips 5e-9 mm apart (the update
    tolerance on u_{n+1}: 3.2e-6 mm); on the triangle on the plate 23 % fewer (benchmarks/results/dynamics.md)."""
    import lcfilm.solvers.timestepper

    early, period = _damped_cantilever(PERIOD / 4)
    tolerance = lcfilm.solvers.timestepper.NEWTON_UPDATE * early.dynamics["step_error_tolerance_mm"]  # on u_{n+1}, mm
    monkeypatch.setattr(lcfilm.solvers.timestepper, "NEWTON_UPDATE", 0.0)  # the residual test alone
    full, full_period = _damped_cantilever(PERIOD / 4)
    iterations = [sum(s["newton_iterations"] for s in r.steps) for r in (early, full)]
    assert iterations[0] < iterations[1]
    assert len(early.steps) == len(full.steps)
    assert np.allclose(early.steps[-1]["tip"], full.steps[-1]["tip"], rtol=0, atol=tolerance)
    assert period == pytest.approx(full_period, rel=1e-6)


def test_error_controlled_steps_shrink_for_newton_only_beyond_a_multiple_of_its_target():
    """With the error estimate in control a step that took 15 Newton iterations (target 10) and left a small
    error still grows; the Newton-count controller alone shrinks it. Beyond the multiple it shrinks, and a large
    error estimate shortens it by 0.9 (tolerance / e)^{1/3} whatever Newton did."""

    from lcfilm.solvers.step_control import GROWTH, SHRINK, StepSize
    from lcfilm.solvers.timestepper import NEWTON_TARGET_FACTOR, TimeStepper

    stepper = TimeStepper.__new__(TimeStepper)  # the controller alone, without a model
    stepper.step_size = StepSize(1e-3, smallest=1e-9, largest=1.0, target=10, name="time step", unit=" s")
    stepper.error_tolerance = 1.0
    for controlled, factor in ((True, GROWTH), (False, SHRINK)):
        stepper.error_controlled = controlled
        assert stepper._next_step(1e-3, 15, 10, 1e-6) == pytest.approx(factor * 1e-3, rel=1e-12)
    stepper.error_controlled = True
    assert stepper._next_step(1e-3, 10 * NEWTON_TARGET_FACTOR + 1, 10, 1e-6) == pytest.approx(SHRINK * 1e-3)
    assert stepper._next_step(1e-3, 5, 10, 8.0) == pytest.approx(0.45e-3, rel=1e-12)


def test_newton_krylov_steps_give_the_direct_answer():
    """Time steps on Newton–Krylov (the default for larger models) and on a new LU at every Newton iteration:
    the dropped strip through its impact, on the same fixed steps, to what Newton's tolerances leave; the
    Krylov run factorises fewer Jacobians than it takes Newton iterations (the LU is reused)."""
    text = RESUMED.replace("end_time = 0.04", "end_time = 0.016")
    krylov = solve(_scene(text + '[solver]\nnewton = "krylov"\n'))
    direct = solve(_scene(text))  # auto: 296 DOFs, direct
    assert (krylov.time_split["newton"], direct.time_split["newton"]) == ("krylov", "direct")
    assert krylov.completed and direct.completed, (krylov.message, direct.message)
    assert [s["time"] for s in krylov.steps] == pytest.approx([s["time"] for s in direct.steps], abs=1e-15)
    assert min(s["contact_force"] for s in krylov.steps[-10:]) > 0  # it has hit the plate
    # Newton stops on either solver once its update is below stol (1e-9 of the displacement), so over 81 steps
    # through an impact the two trajectories differ by what their last iterates leave: measured 6e-12 mm
    # (PETSc 3.18) and 8.6e-9 mm (PETSc 3.22), against a fall of 0.5 mm. Held to 1e-6 of the thickness.
    for a, b in zip(krylov.steps, direct.steps):
        assert np.allclose(a["tip"], b["tip"], rtol=0, atol=1e-6 * H)
    newton = sum(s["newton_iterations"] for s in krylov.steps)
    assert direct.time_split["jacobians"] == sum(s["newton_iterations"] for s in direct.steps)
    assert krylov.time_split["jacobians"] < 0.5 * newton
    assert krylov.time_split["krylov_iterations"] > newton and direct.time_split["krylov_iterations"] == 0


def test_generalized_alpha_parameters():
    p = alpha_parameters(1.0)
    assert (p["alpha_m"], p["alpha_f"], p["gamma"], p["beta"]) == pytest.approx((0.5, 0.5, 0.5, 0.25))
    p = alpha_parameters(0.0)  # asymptotic annihilation
    assert (p["alpha_m"], p["alpha_f"], p["gamma"], p["beta"]) == pytest.approx((-1.0, 0.0, 1.5, 1.0))


# A strip lying on a plate tilted by θ (gravity turned instead), tan θ = 0.5: with μ = 0.3 it slides down at
# g (sin θ − μ cos θ); with μ = 0.6 it sticks (creeping at about the regularisation's slip speed).
TILT = math.atan(0.5)
ON_THE_INCLINE = f"""
name = "strip on an incline"
[geometry]
length = 10.0
width = 1.0
thickness = 0.05
[material]
alpha_parallel = 0.0
alpha_perpendicular = 0.0
[temperature]
start = 20.0
end = 20.0
[supports]
clamp = "none"
[gravity]
g = [{9810.0 * math.sin(TILT)}, 0.0, {-9810.0 * math.cos(TILT)}]
[contact]
plane = 0.0
friction = {{mu}}
[dynamics]
end_time = 0.02
time_step = 5e-4
damping = {{{{ mass = 0.0, stiffness = 0.0 }}}}
[model]
fidelity = "fast"
[output]
markers = [[5.0, 0.0]]
"""


def test_friction_slides_or_sticks_as_coulomb_says(write_scene, tmp_path):
    """Sliding (μ = 0.3, and 0): x(t) = ½ g (sin θ − μ cos θ) t², fitted over the second half of the run, after
    the plate's penalty has taken up the weight (measured: 1e-5). Sticking (μ = 0.6): the regularised law's
    creep, slip rate v_ε r/√(1 − r²) with r = tan θ / μ, where the traction μ p ṡ/√(ṡ² + v_ε²) balances the
    weight's pull (measured: −0.3 %)."""
    motion, balances = {}, {}
    for mu in (0.0, 0.3, 0.6):
        result = solve(scene_from_dict(tomllib.loads(ON_THE_INCLINE.format(mu=mu))))
        assert result.completed, result.message
        balances[mu] = result.dynamics["energy_balance"]
        t = np.array([s["time"] for s in result.steps])
        motion[mu] = t, np.array([s["markers"][0][0] - 5.0 for s in result.steps])
    for mu in (0.0, 0.3):
        t, x = motion[mu]
        late = t >= 0.5 * t[-1]
        if mu > 0:  # the weight's work goes to the film's motion and to friction (the contact's own ledger: 1e-2)
            balance = balances[mu]
            assert balance["friction_loss"] > 0.1 * abs(balance["change_in_mechanical_energy"])
            assert abs(balance["numerical_dissipation_share"]) < 1e-2
        acceleration = 2.0 * np.polyfit(t[late], x[late], 2)[0]
        assert acceleration == pytest.approx(9810.0 * (math.sin(TILT) - mu * math.cos(TILT)), rel=5e-3)
    t, x = motion[0.6]
    r = math.tan(TILT) / 0.6
    creep = Contact().slip_speed * r / math.sqrt(1.0 - r**2)
    assert x[-1] / t[-1] == pytest.approx(creep, rel=0.05)
    # Two ranks: the same slide (to the 2-rank spread of test_killed_run_resumes_to_the_same_answer).
    completed = run_cli("run", str(write_scene(ON_THE_INCLINE.format(mu=0.3), "incline.toml")), "--out",
                        str(tmp_path / "two"), mpi=2)
    assert completed.returncode == 0, completed.stderr[-2000:]
    steps = json.loads((tmp_path / "two" / "summary.json").read_text())["steps"]
    assert steps[-1]["markers"][0][0] - 5.0 == pytest.approx(motion[0.3][1][-1], abs=1e-5)


def test_a_finished_run_resumed_with_a_later_end_time_goes_on_to_it(tmp_path):
    # Fixed steps of 0.2 ms: the first run ends on its 100th step, where it checkpointed, and its extension
    # to 0.04 s takes the steps an uninterrupted run to 0.04 s takes, to the same answer.
    assert "max_step = 2e-4" in RESUMED and "end_time = 0.04" in RESUMED
    full = solve(_scene(RESUMED))
    out = tmp_path / "extended"
    short = solve(_scene(RESUMED.replace("end_time = 0.04", "end_time = 0.02")), out=out)
    assert short.completed and short.final["time"] == pytest.approx(0.02, rel=1e-12)
    with pytest.raises(CheckpointError, match="set a later end_time"):  # nothing left to do at the same end
        solve(short.scene, out=out, resume=True)
    extended = solve(_scene(RESUMED), out=out, resume=True)
    assert extended.completed, extended.message
    # Its cost is the whole run's: the first run's to its last checkpoint (its 100th step), and the extension's.
    resumed = extended.summary()["resumed"]
    assert resumed["step"] == 100 and resumed["time"] == pytest.approx(0.02, rel=1e-12)
    assert 0.0 < resumed["wall_time_s"] <= short.wall_time_s < extended.wall_time_s
    assert extended.wall_time_s > resumed["wall_time_s"] + sum(s["step_wall_time_s"] for s in extended.steps[101:])
    assert short.summary()["resumed"] is None
    # A directory that solve() wrote (no run.json) is classified with the thresholds its summary records.
    classified = run_cli("classify", str(out), "--json")
    assert classified.returncode == 0, classified.stderr[-2000:]
    assert json.loads(classified.stdout) == json.loads((out / "summary.json").read_text())["motion"]
    (tmp_path / "older").mkdir()
    (tmp_path / "older" / "summary.json").write_text(json.dumps({"steps": [], "status": "completed"}))
    refused = run_cli("classify", str(tmp_path / "older"))
    assert refused.returncode != 0 and "motion_inputs" in refused.stderr
    assert [s["time"] for s in extended.steps] == pytest.approx([s["time"] for s in full.steps], rel=0, abs=1e-12)
    assert np.allclose([s["markers"] for s in extended.steps], [s["markers"] for s in full.steps], rtol=0, atol=1e-8)
    with pytest.raises(CheckpointError, match="another scene"):  # anything but the end time must match
        solve(_scene(RESUMED.replace("end_time = 0.04", "end_time = 0.06").replace("plane = -0.5", "plane = -0.4")),
              out=out, resume=True)


def _kill_session(session: int) -> None:
    """SIGKILL every process of a session. Open MPI 5 (Debian 13) starts each rank in a process group of its
    own, so killing mpirun's group left a rank running, busy-waiting on its lost peer, through the rest of
    the suite (and on, in a reused chroot)."""
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                if os.getsid(int(entry)) == session:
                    os.kill(int(entry), signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass


def _wait_and_kill(process: subprocess.Popen, history, rows: int, timeout: float = 300.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        if history.exists() and len(history.read_text().splitlines()) > rows:
            _kill_session(process.pid)
            process.wait()
            return
        time.sleep(0.02)
    raise AssertionError("the run finished (or stalled) before it could be killed")


# Fixed steps (max_step = time_step): the resume is tested, not the step controller, which turns a
# round-off flip of one step's Newton count on 2 ranks into another step sequence (seen in CI).
RESUMED = DROPPED.format(end_time=0.04).replace("max_step = 4e-4", "max_step = 2e-4")


@pytest.mark.parametrize("ranks", [1, 2])
def test_killed_run_resumes_to_the_same_answer(ranks, write_scene, tmp_path):
    assert "max_step = 2e-4" in RESUMED
    scene_file = write_scene(RESUMED, f"drop{ranks}.toml")
    full, part = tmp_path / "full", tmp_path / "part"
    completed = run_cli("run", str(scene_file), "--out", str(full), mpi=ranks if ranks > 1 else 0)
    assert completed.returncode == 0, completed.stderr[-2000:]
    command = (mpirun(ranks) if ranks > 1 else []) + lcfilm_command() + ["run", str(scene_file), "--out", str(part)]
    env = dict(os.environ, PYTHONUNBUFFERED="1")  # as run_cli: without it mpirun exited at once, silently
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                               start_new_session=True)
    _wait_and_kill(process, part / "history.csv", rows=45)
    killed = json.loads((part / "summary.json").read_text())
    assert killed["status"] == "running" and killed["message"].startswith("running: reached")
    checkpointed = json.loads((part / "checkpoint" / "checkpoint.json").read_text())["index"]
    assert 40 <= checkpointed < 300
    # The summary is written at the start and at checkpoints; every step's record is appended as it goes.
    appended = read_steps(part, killed)
    assert [r["step"] for r in appended] == list(range(len(appended))) and len(appended) > checkpointed
    assert len(killed["steps"]) <= checkpointed + 1
    if ranks == 1:  # a killed run is classified as far as it got: still moving, no final state
        classified = run_cli("classify", str(part), "--json")
        assert classified.returncode == 0, classified.stderr[-2000:]
        motion = json.loads(classified.stdout)
        assert motion["classification"] == "unresolved" and "did not complete" in motion["reason"]
        assert motion["duration_s"] == pytest.approx(appended[-1]["time"], rel=1e-12)
    resumed = run_cli("run", "--resume", str(part), mpi=ranks if ranks > 1 else 0)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    a = json.loads((full / "summary.json").read_text())
    b = json.loads((part / "summary.json").read_text())
    assert b["resumed"]["step"] == checkpointed and f"resumed from step {checkpointed}" in resumed.stdout
    assert len(a["steps"]) == len(b["steps"])
    if ranks == 1:  # a finished run: what its summary says; the step error estimate carried by the checkpoint
        classified = run_cli("classify", str(full), "--json")
        assert json.loads(classified.stdout) == a["motion"]
        assert b["dynamics"] == a["dynamics"] and a["dynamics"]["largest_step_error_mm"] > 0
    # Serial runs repeat bit for bit. Two uninterrupted runs on two ranks do not: the parallel solves differ
    # by ~1e-13 mm from run to run (MUMPS and SuperLU_DIST alike), and now and then that tips one step's
    # Newton count (3 against 2), which moves the answer by what Newton's tolerances leave. With the contact
    # law's soft first slope (a resting strip is held by k_s ε = 8 ρgh) that reached 1.03e-5 mm in CI. So
    # there the resumed run is held to 1e-4 mm (2e-3 of the thickness) and to the same step sequence.
    tolerance = 1e-8 if ranks == 1 else 1e-4
    for x, y in zip(a["steps"], b["steps"]):
        assert x["time"] == pytest.approx(y["time"], rel=0, abs=1e-12)
        assert np.allclose(x["tip"], y["tip"], rtol=0, atol=tolerance)
        assert np.allclose(x["markers"], y["markers"], rtol=0, atol=tolerance)
    if ranks == 1:  # the whole history: every column to 1e-9, or to 1e-10 of its scale where it is round-off
        # about zero (the strip's elastic energy, 1e-19 J of 3e-6 J swinging: Newton–Krylov's last iterates on a
        # refreshed LU differ from the uninterrupted run's in the last bits); energies share one scale
        header = (full / "history.csv").read_text().splitlines()[0].split(",")
        a_rows, b_rows = (np.loadtxt(d / "history.csv", delimiter=",", skiprows=1) for d in (full, part))
        assert a_rows.shape == b_rows.shape
        scale = np.abs(a_rows).max(axis=0)
        energies = [i for i, name in enumerate(header) if name.endswith("_energy")]
        scale[energies] = scale[energies].max()
        assert np.all(np.abs(a_rows - b_rows) <= 1e-9 * np.abs(a_rows) + 1e-10 * scale)
    if ranks == 2:  # the same answers as the serial run, to what Newton's tolerances leave (as above: the
        # serial and 2-rank runs' Newton iteration counts differ at a few steps, 1 against 2 or 2 against 3)
        serial = solve(_scene(RESUMED)).final
        assert np.allclose(b["final"]["tip"], serial["tip"], rtol=0, atol=tolerance)
        assert b["final"]["total_energy"] == pytest.approx(serial["total_energy"], rel=1e-6)


def test_resume_refuses_what_it_cannot_continue(tmp_path, write_scene):
    scene = _scene(DROPPED.format(end_time=0.002))
    with pytest.raises(CheckpointError, match="no checkpoint"):
        solve(scene, out=tmp_path / "empty", resume=True)
    solve(scene, out=tmp_path / "done")
    with pytest.raises(CheckpointError, match="another scene"):  # a later end time alone would extend it
        solve(_scene(DROPPED.format(end_time=0.004).replace("time_step = 2e-4", "time_step = 1e-4")),
              out=tmp_path / "done", resume=True)
    completed = run_cli("run", "--resume", str(tmp_path / "nothing"))
    assert completed.returncode == 2 and "run.json" in completed.stderr


def test_dynamic_sections_are_checked():
    with pytest.raises(SceneError, match="dynamics.rho_infinity"):
        Dynamics(rho_infinity=1.5)
    with pytest.raises(SceneError, match="dynamics.time_step"):
        Dynamics(end_time=1e-3, time_step=1e-2)
    with pytest.raises(SceneError, match="dynamics.damping.mass"):
        Dynamics(damping_mass=-1.0)
    with pytest.raises(SceneError, match="temperature.kind"):
        Scene(temperature=Temperature(kind="table", time=(0.0, 1.0), value=(20.0, 30.0)))
    with pytest.raises(SceneError, match="^temperature:"):
        Scene(temperature=Temperature(start=20.0, end=30.0), dynamics=Dynamics())
    with pytest.raises(SceneError, match="temperature.time"):
        Temperature(kind="table", time=(0.0, 0.0), value=(20.0, 30.0))
    with pytest.raises(SceneError, match="temperature.start"):
        _scene(VIBRATING.replace('kind = "table"', 'kind = "table"\nstart = 20.0'))
    with pytest.raises(SceneError, match="solver.newton"):
        _scene(DROPPED.format(end_time=0.01) + '[solver]\nnewton = "gmres"\n')
    with pytest.raises(SceneError, match="solver.newton"):  # static solves stay on the assembled Jacobian
        Scene(solver=Solver(newton="krylov"))
    with pytest.raises(SceneError, match="dynamics.damping.viscous"):
        _scene(DROPPED.format(end_time=0.01) + "[dynamics.damping]\nviscous = 1.0\n")
