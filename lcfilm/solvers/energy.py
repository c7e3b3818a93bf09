"""A dynamic run's mechanical energy balance, step by step: what checks the integrator over long runs.

The mechanical energy E = Ψ (elastic) + K (kinetic) + V_g (gravity) + V_c (the contact penalty's) changes
by the work the thermal strains do on the film, less what damping and friction take out:

    ΔE = W_thermal − D_damping − D_friction − D_numerical.

W_thermal over a step is the change of Ψ with the temperature at fixed displacement, the way the step takes
it: its balance holds at the temperature T_s of its generalized mid-point, where the energy-momentum stress
makes the mechanical work exactly Ψ(u_{n+1}, T_s) − Ψ(u_n, T_s), so the thermal work is what is left of the
change of Ψ, [Ψ(u_n, T_s) − Ψ(u_n, T_n)] + [Ψ(u_{n+1}, T_{n+1}) − Ψ(u_{n+1}, T_s)]. The damping's and
friction's losses are their power at the step's balance point (generalized-α's mid-point velocity, the
friction's slip rate over the step) times Δt. What is left, D_numerical, is the integrator's own:
generalized-α's dissipation at ρ∞ < 1 (positive), the contact's (its force is taken at the step's end, not
at its mid-point), and the error of the losses' quadrature (of either sign). Each
step record carries the running totals, and ``summary.json`` ``dynamics.energy_balance`` the run's.
"""

from __future__ import annotations

import dolfinx.fem
import numpy as np
from mpi4py import MPI


class EnergyLedger:
    """Running totals of a dynamic run's thermal work and losses (N mm), kept by the time stepper."""

    KEYS = ("thermal_work", "damping_loss", "friction_loss")

    def __init__(self, problem):
        self.problem = problem
        self.totals = dict.fromkeys(self.KEYS, 0.0)
        self._power = None
        self._energy = None

    def _sum(self, form) -> float:
        return self.problem.comm.allreduce(dolfinx.fem.assemble_scalar(form), op=MPI.SUM)

    def losses(self, dt: float) -> None:
        """At a converged step, before its state is taken: the damping's and friction's work over it."""
        if self._power is None:
            forms = {}
            for term in self.problem.terms:
                forms.update(getattr(term, "power", dict)())
            self._power = {name: dolfinx.fem.form(form) for name, form in forms.items()}
        for name, form in self._power.items():
            self.totals[name.replace("_power", "_loss")] += dt * self._sum(form)

    def thermal_work(self, u_start: np.ndarray, T_start, T_step, T_end) -> None:
        """After the step's state is taken (u = u_{n+1} at T_{n+1} = ``T_end``): its thermal work, with ``u_start``
        the step's starting displacement (this rank's array), ``T_start`` its temperature and ``T_step`` the
        temperature its balance was solved at. Leaves u and the temperature as they were."""
        problem = self.problem
        if self._energy is None:
            self._energy = dolfinx.fem.form(problem.forms.energy)
        u = problem.u
        end = u.x.array.copy()
        work = self._sum(self._energy)  # Ψ(u_{n+1}, T_{n+1})
        problem.set_temperature(T_step)
        work -= self._sum(self._energy)  # Ψ(u_{n+1}, T_s)
        u.x.array[:] = u_start
        u.x.scatter_forward()
        work += self._sum(self._energy)  # Ψ(u_n, T_s)
        problem.set_temperature(T_start)
        work -= self._sum(self._energy)  # Ψ(u_n, T_n)
        u.x.array[:] = end
        u.x.scatter_forward()
        problem.set_temperature(T_end)
        self.totals["thermal_work"] += work

    def record(self) -> dict:
        return dict(self.totals)

    def restore(self, totals: dict | None) -> None:
        """A resumed run's totals at its checkpoint."""
        self.totals = {key: float((totals or {}).get(key, 0.0)) for key in self.KEYS}


def energy_balance(steps: list[dict]) -> dict | None:
    """``summary.json`` ``dynamics.energy_balance`` of a run's step records (None without a ledger)."""
    if len(steps) < 2 or "thermal_work" not in steps[-1]:
        return None
    first, last = steps[0], steps[-1]
    change = last["total_energy"] - first["total_energy"]
    work = last["thermal_work"] - first.get("thermal_work", 0.0)
    damping = last["damping_loss"] - first.get("damping_loss", 0.0)
    friction = last["friction_loss"] - first.get("friction_loss", 0.0)
    numerical = work - damping - friction - change
    # The scale the balance is judged against: the largest flow of energy through the run.
    scale = max(abs(work), damping, friction, max(abs(s["total_energy"] - first["total_energy"]) for s in steps))
    return {"thermal_work": work, "change_in_mechanical_energy": change, "damping_loss": damping,
            "friction_loss": friction, "numerical_dissipation": numerical,
            "numerical_dissipation_share": numerical / scale if scale > 0 else 0.0}
