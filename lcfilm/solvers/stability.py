"""Stability of the equilibrium path, and switching onto the buckled branch at a bifurcation.

After each converged step the consistent tangent stiffness K (the mixed
Jacobian with its base state at the converged u: then it is the energy's
Hessian) is factorised by MUMPS as a symmetric LDLᵀ, whose inertia counts
K's negative eigenvalues (Sylvester's law). When the count grows, the step
crossed a critical point. Bisection on the temperature (re-solving from the
last stable state) brackets it; inverse iteration with the factorised K at
the first unstable state gives the critical mode φ (the eigenvalue closest
to zero, which has just turned negative).

- φ · ∂R/∂T ≠ 0: a **limit point** (the path turns; arc-length follows it).
- φ · ∂R/∂T = 0: a **bifurcation** (the flat disk's cone, a helicoid's
  spiral ribbon): the path the continuation is on goes on as an unstable
  branch, and a symmetric film stays on it unless pushed. The state is
  perturbed along φ, as one seeds an imperfection from a buckling analysis,
  and Newton at the same temperature settles on the buckled branch; the
  perturbation grows until the settled state is stable again.

Which side (±φ) is taken is deterministic: the side whose mean out-of-plane
displacement is towards +z (ties: the side the largest out-of-plane
component points to). Every detection goes to ``summary.json``.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass

import dolfinx.fem
import dolfinx.fem.petsc
import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

from .. import _compat
from ..fem.problem import FilmProblem
from .newton import NewtonSolver, assemble_temperature_derivative

logger = logging.getLogger(__name__)

BISECTIONS = 6  # bracket the critical temperature to 1/64 of the step that crossed it
INVERSE_ITERATIONS = 30
ORTHOGONAL = 1e-3  # |φ·∂R/∂T| / (|φ| |∂R/∂T|) below which a critical point is a bifurcation
PERTURBATION_GROWTH = 4.0
PERTURBATION_ATTEMPTS = 4
SWITCH_ROUNDS = 3


@dataclass
class StabilityEvent:
    kind: str  # bifurcation | limit point
    temperature: float  # estimated critical temperature (middle of the bracket)
    bracket: tuple[float, float]
    negative_eigenvalues: int  # at the first unstable state
    eigenvalue: float  # Rayleigh quotient of the critical mode there
    branch: str = ""  # bifurcations: which side was taken, and why
    side: float = 0.0  # +1 or −1: the sign of the critical mode that was added (0: no switch)
    amplitude: float = 0.0  # largest displacement of the perturbation that settled (mm)
    negative_after: int = 0  # negative eigenvalues of the state after the switch

    def as_dict(self) -> dict:
        return asdict(self)


def _sorted(a: float, b: float) -> tuple[float, float]:
    return (min(a, b), max(a, b))


class StabilityMonitor:
    """Inertia of the consistent tangent at converged states; branch switching at bifurcations."""

    def __init__(self, problem: FilmProblem, solver: NewtonSolver):
        self.problem = problem
        self.solver = solver
        self.K = dolfinx.fem.petsc.create_matrix(solver.jacobian)
        self.K.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        self.ksp = PETSc.KSP().create(problem.comm)
        self._prefix = f"lcfilm_stability_{id(self)}_"
        self._options = {"ksp_type": "preonly", "pc_type": "cholesky", "pc_factor_mat_solver_type": "mumps",
                         # getInertia needs null-pivot detection (ICNTL 24), and in parallel the root node
                         # factorised without ScaLAPACK (ICNTL 13) for a correct count.
                         "mat_mumps_icntl_13": 1, "mat_mumps_icntl_24": 1, "mat_mumps_icntl_14": 80}
        options = PETSc.Options()
        for key, value in self._options.items():
            options[self._prefix + key] = value
        self.ksp.setOptionsPrefix(self._prefix)
        self.ksp.setFromOptions()
        self._dRdT = None  # ∂R/∂T, compiled when a critical point is classified (the shell derives it only then)
        self.mode = solver.b.duplicate()
        self.work = solver.b.duplicate()
        self.b_T = solver.b.duplicate()
        self.negative = 0
        self.events: list[StabilityEvent] = []
        self.seconds = 0.0  # spent factorising for the inertia
        # 1 on free entries, 0 on the supports' (the tangent's constrained rows carry a unit diagonal,
        # which is no eigenvalue of the film's).
        self.free = solver.b.duplicate()
        self.free.set(1.0)
        _compat.set_bc(self.free, problem.bcs, None, 0.0)

    # ------------------------------------------------------------------ tangent and inertia
    def _factorise(self) -> None:
        """Consistent tangent at the current (u, T), factorised."""
        problem, solver = self.problem, self.solver
        u_vec = _compat.petsc_vec(problem.u)
        u_vec.copy(_compat.petsc_vec(problem.u_base))
        problem.u_base.x.scatter_forward()
        problem.material.set_stress_temperature(problem.temperature)
        self.K.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.K, solver.jacobian, bcs=problem.bcs)
        self.K.assemble()
        self.ksp.setOperators(self.K)
        self.ksp.setUp()

    def count(self) -> int:
        """Negative eigenvalues of the consistent tangent at the current state."""
        tick = time.perf_counter()
        self._factorise()
        negative, _, _ = self.ksp.getPC().getFactorMatrix().getInertia()
        self.seconds += time.perf_counter() - tick
        return int(negative)

    def critical_mode(self) -> float:
        """Inverse iteration with the factorised tangent into ``self.mode``; returns the Rayleigh quotient."""
        mode, work = self.mode, self.work
        # A deterministic start with out-of-plane and in-plane content everywhere.
        coords = self.problem.V.tabulate_dof_coordinates()
        bs = self.problem.V.dofmap.index_map_bs
        owned = self.problem.V.dofmap.index_map.size_local
        start = np.repeat(1.0 + coords[:owned, 0] ** 2 + 0.5 * coords[:owned, 1], bs)
        mode.array[:] = start
        self._zero_constrained(mode)
        mode.normalize()
        quotient = 0.0
        for _ in range(INVERSE_ITERATIONS):
            self.ksp.solve(mode, work)
            self._zero_constrained(work)
            work.normalize()
            work.copy(mode)
            self.K.mult(mode, work)
            new = mode.dot(work)
            if abs(new - quotient) <= 1e-8 * abs(new):
                quotient = new
                break
            quotient = new
        return float(quotient)

    def _zero_constrained(self, vec: PETSc.Vec) -> None:
        vec.pointwiseMult(vec, self.free)

    def _orthogonality(self) -> float:
        if self._dRdT is None:
            self._dRdT = dolfinx.fem.form(self.problem.forms.temperature_derivative)
        vec = self.b_T
        assemble_temperature_derivative(vec, self._dRdT, self.problem.bcs)
        norm = vec.norm() * self.mode.norm()
        return abs(self.mode.dot(vec)) / norm if norm > 0 else 0.0

    # ------------------------------------------------------------------ the stepper's hook
    def start(self) -> None:
        self.negative = self.count()

    def unstable_again(self) -> bool:
        """For the step after a branch switch: True when the state has more negative eigenvalues than the
        switched one had (Newton fell back onto the unbuckled path); the count of record is kept."""
        return self.count() > self.negative

    def observe(self, T_previous: float, T: float) -> None:
        """Arc-length continuation's hook: record a change of stability between its converged points
        (bracketed by its own steps; it follows its path, so no branch is switched)."""
        negative = self.count()
        if negative == self.negative:
            return
        eigenvalue = self.critical_mode()
        kind = "limit point" if self._orthogonality() > ORTHOGONAL else "bifurcation"
        bracket = _sorted(T_previous, T)
        branch = "" if kind == "limit point" else "none: arc-length continuation stays on its path"
        event = StabilityEvent(kind=kind, temperature=0.5 * (T_previous + T), bracket=bracket,
                               negative_eigenvalues=negative, eigenvalue=eigenvalue, negative_after=negative,
                               branch=branch)
        self.events.append(event)
        logger.info("%s between T = %.5g and %.5g °C: %d negative eigenvalues (were %d)", kind, T_previous, T,
                    negative, self.negative)
        self.negative = negative

    def after_step(self, T_stable: float, u_stable: np.ndarray, T: float) -> float | None:
        """Called with the state at ``T`` converged from (``u_stable``, ``T_stable``). Returns None when
        stability did not change; otherwise the temperature of the state now in ``problem.u`` (on the
        buckled branch after a bifurcation, or the bracket's unstable end at a limit point)."""
        negative = self.count()
        if negative <= self.negative:
            self.negative = negative
            return None
        problem = self.problem
        converged = problem.u.x.array.copy()
        try:
            return self._located(T_stable, u_stable, T, negative)
        except Exception:  # whatever failed, leave the step's converged state, not an intermediate one
            self._restore(converged, T)
            raise

    def _located(self, T_stable: float, u_stable: np.ndarray, T: float, negative: int) -> float:
        """Bracket the critical point between the stable and the unstable state, classify it, and at a
        bifurcation switch branches."""
        problem, solver = self.problem, self.solver
        u_unstable, T_unstable = problem.u.x.array.copy(), T
        lower = T_stable
        for _ in range(BISECTIONS):
            middle = 0.5 * (lower + T_unstable)
            self._restore(u_stable, middle)
            if not (solver.solve(lower).converged and np.all(np.isfinite(problem.u.x.array))):
                break
            count = self.count()
            if count > self.negative:
                T_unstable, u_unstable, negative = middle, problem.u.x.array.copy(), count
            else:
                lower, u_stable = middle, problem.u.x.array.copy()
        self._restore(u_unstable, T_unstable)
        self.count()
        eigenvalue = self.critical_mode()
        event = StabilityEvent(kind="limit point", temperature=0.5 * (lower + T_unstable),
                               bracket=_sorted(lower, T_unstable), negative_eigenvalues=negative,
                               eigenvalue=eigenvalue)
        self.events.append(event)
        if self._orthogonality() > ORTHOGONAL:
            logger.info("limit point at T ≈ %.5g °C (%d negative eigenvalues past it)", event.temperature, negative)
            self.negative = negative
            return T_unstable
        event.kind = "bifurcation"
        if not self._switch(event, u_unstable, T_unstable, negative):
            self._restore(u_unstable, T_unstable)
            self.negative = event.negative_after = negative
        return T_unstable

    def _switch(self, event: StabilityEvent, state: np.ndarray, T: float, negative: int) -> bool:
        """Push ``state`` along the critical mode(s) at ``T`` until Newton settles on a state with fewer
        than ``negative`` negative eigenvalues; each round removes at least one (a symmetric disk's double
        mode may need two). Fills ``event``; True when a switch happened (the state is in ``problem.u``)."""
        problem = self.problem
        switched = False
        for round_ in range(SWITCH_ROUNDS):
            if round_ > 0:  # the first round's mode is the one the caller just computed
                self._restore(state, T)
                self.count()
                # Past the first round the eigenvalue nearest zero may be a positive soft mode: no push
                # along it can remove a negative one.
                if self.critical_mode() >= 0.0:
                    break
            side, reason = self._side()
            found = self._perturb(state, T, negative, side)
            if found is None:
                break
            state, negative = problem.u.x.array.copy(), found[0]
            if not switched:
                event.side, event.branch, event.amplitude = side, reason, found[1]
            switched = True
            if negative == 0:
                break
        if switched:
            self._restore(state, T)
            self.negative = event.negative_after = negative
            logger.info("bifurcation at T ≈ %.5g °C: switched to the buckled branch (%s; perturbation %.3g mm; "
                        "%d negative eigenvalues after)", event.temperature, event.branch, event.amplitude, negative)
        else:
            event.branch = "none: no perturbation along the critical mode settled on a more stable state"
            logger.warning("bifurcation at T ≈ %.5g °C: %s", event.temperature, event.branch)
        return switched

    def _restore(self, values: np.ndarray, T: float) -> None:
        problem = self.problem
        problem.u.x.array[:] = values
        problem.u.x.scatter_forward()
        problem.set_temperature(T)

    def _perturb(self, state: np.ndarray, T: float, negative: int, side: float) -> tuple[int, float] | None:
        """Newton at T from ``state`` pushed along ±(critical mode), growing the push until the settled
        state has fewer negative eigenvalues; returns (their number, the push in mm), or None."""
        problem = self.problem
        mode = self._mode_array()
        amplitude = float(problem.scene.geometry.thickness.minimum())
        for _ in range(PERTURBATION_ATTEMPTS):
            problem.u.x.array[:] = state + side * amplitude * mode
            problem.u.x.scatter_forward()
            problem.set_temperature(T)
            if self.solver.solve(T).converged:
                after = self.count()
                if after < negative:
                    return after, amplitude
            amplitude *= PERTURBATION_GROWTH
        return None

    def _mode_array(self) -> np.ndarray:
        """The critical mode as a Function array (owned and ghosts), scaled to a largest component of 1."""
        function = dolfinx.fem.Function(self.problem.V)
        self.mode.copy(_compat.petsc_vec(function))
        function.x.scatter_forward()
        values = function.x.array
        largest = self.problem.comm.allreduce(float(np.abs(values).max()) if len(values) else 0.0, op=MPI.MAX)
        return values / largest

    def _side(self) -> tuple[float, str]:
        """+1 or −1: the side of the critical mode whose mean out-of-plane displacement is towards +z; for a
        mode with none (antisymmetric), the side that raises the film towards +z along the in-plane direction
        (0.6, 0.8) (a weighted sum, not an argmax, so round-off cannot flip it)."""
        problem = self.problem
        bs = problem.V.dofmap.index_map_bs
        owned = problem.V.dofmap.index_map.size_local
        z = self.mode.array[: owned * bs].reshape(-1, bs)[:, bs - 1]  # the last component is z (x, z on the section)
        xy = problem.kin.reference_points(problem.V.tabulate_dof_coordinates()[:owned])[:, :2]
        comm = problem.comm
        total = comm.allreduce(float(z.sum()), op=MPI.SUM)
        magnitude = comm.allreduce(float(np.abs(z).sum()), op=MPI.SUM)
        if abs(total) > 1e-6 * magnitude:
            return (1.0 if total > 0 else -1.0), "the side whose mean out-of-plane displacement is towards +z"
        centre = comm.allreduce(xy.sum(axis=0), op=MPI.SUM) / comm.allreduce(len(xy), op=MPI.SUM)
        moment = comm.allreduce(float(z @ ((xy - centre) @ np.array([0.6, 0.8]))), op=MPI.SUM)
        return (1.0 if moment >= 0 else -1.0), ("the mode has no mean out-of-plane displacement: the side that "
                                                 "raises the film towards +z along the in-plane direction (0.6, 0.8)")

    def describe(self) -> dict:
        return {"checked": True, "negative_eigenvalues": self.negative,
                "events": [event.as_dict() for event in self.events]}

    def destroy(self) -> None:
        for obj in (self.ksp, self.K, self.mode, self.work, self.b_T, self.free):
            obj.destroy()
        options = PETSc.Options()
        for key in self._options:
            options.delValue(self._prefix + key)


def stability_checked(scene, disc) -> bool:
    """``solver.stability``; under auto, wherever the film can buckle: not on the section, nor on a strip
    that bends about y alone (it rolls from the first kelvin) or a film with nothing to bend it."""
    setting = scene.solver.stability
    if scene.dynamics is not None:
        return False  # inertia carries a film over a loss of stability by itself
    if setting != "auto":
        return setting == "on"
    return disc.model != "section" and disc.resolution.get("case") not in ("cylindrical", "flat")
