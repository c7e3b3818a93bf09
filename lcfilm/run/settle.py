"""A dynamic run of a model whose reference state is not at rest (a ring: its closing, its weight on the plate)
starts from a static solve of it, the rolling held where the scene places it: the film at rest at t = 0.

The same scene without inertia (and so without friction, which needs a slip history) is solved on the same
mesh at the dynamic run's starting temperatures, with the time steps' contact law (measured: a ring settled
under the static solve's plain penalty fell into the steps' softer law at the first step, and the impact's
unresolved spring launched it), its loads ramped on (``solvers.continuation.LoadRamp``), held
by the static model's point constraints (a ring's: the point on the plate and the one across from it, along x).
Its displacement is the dynamic run's start; released at t = 0, a ring that is not balanced where it stands
(a taper's centre of mass lies off the vertical through the contact) starts to roll.
"""

from __future__ import annotations

import logging
import time
from dataclasses import replace

from ..fem.problem import FilmProblem
from ..scene import Temperature
from ..solvers.continuation import LoadRamp
from ..solvers.newton import NewtonSolver

logger = logging.getLogger(__name__)


class SettleFailed(RuntimeError):
    """The static solve of the starting state did not converge."""


def settle(problem: FilmProblem, petsc_options: dict | None = None) -> dict:
    """Set ``problem.u`` (a dynamic problem) to its static equilibrium at t = 0; return what was settled."""
    scene = problem.scene
    # The programme's start, as the dynamic scene has it: the contact's penalty is scaled by the modulus there
    # (fem.terms.contact), and the static start must rest under the same law. The temperatures set are the
    # dynamic run's at t = 0 (below).
    start = scene.temperature.start
    # On the plate only with the weight that holds it there (a static free film needs both); otherwise the
    # closing alone settles. Krylov Newton is for time steps.
    on_plate = scene.contact is not None and scene.gravity is not None
    solver = replace(scene.solver, newton="auto") if scene.solver.newton == "krylov" else scene.solver
    static_scene = replace(scene, dynamics=None, temperature=Temperature(start=start, end=start), solver=solver,
                           gravity=scene.gravity if on_plate else None,
                           contact=replace(scene.contact, friction=0.0) if on_plate else None)
    tick = time.perf_counter()
    static = FilmProblem(static_scene, problem.film, problem.disc, kin=problem.kin, dynamic_contact=True)
    static.set_temperature(problem.thermal.state)  # a field at t = 0 as the dynamic run has it
    static.material.set_stress_temperature(problem.thermal.state)
    from .solve import force_scaled  # (solve imports this module)

    newton = NewtonSolver(static, static_scene.solver, force_scaled(static, petsc_options))
    try:
        static.u.x.array[:] = problem.u.x.array
        outcome = LoadRamp(static, newton, static_scene.solver).run()
    finally:
        newton.destroy()
    if not outcome.completed:
        raise SettleFailed(f"the film's starting state at rest did not settle: {outcome.message}")
    problem.u.x.array[:] = static.u.x.array
    problem.u.x.scatter_forward()
    values = static.quantities.term_values()
    record = {"steps": len(outcome.steps), "newton_iterations": sum(s.newton_iterations for s in outcome.steps),
              "wall_time_s": time.perf_counter() - tick, "energy": static.quantities.energy(),
              "contact_force": values.get("contact_force"), "weight": static.quantities.weight()}
    logger.info("settled at rest in %d Newton iterations (%.2g s)", record["newton_iterations"],
                record["wall_time_s"])
    return record
