"""Pseudo-arc-length (Riks) continuation in temperature: the path past a limit point, where temperature steps
stall."""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

import dolfinx.fem
import numpy as np

from .. import _compat
from ..fem.problem import FilmProblem
from ..scene import Solver as SolverSettings
from .newton import NewtonSolver, assemble_temperature_derivative
from .step_control import ContinuationResult, StepOutcome, StepSize, finite

logger = logging.getLogger(__name__)

MAX_STRETCH = 1.5  # converged length / requested length above which a step is refused


class ArcLengthContinuation:
    """Pseudo-arc-length (Riks) continuation in temperature, on PETSc objects.

    The unknowns are (u, T); each step adds the linear constraint
    t_u·(u − u_n)/U² + t_T (T − T_n)/Θ² = Δs along the unit tangent t of the
    path (scaled by a displacement scale U and a temperature scale Θ), and
    solves the bordered Newton system with one factorisation of the tangent
    K and two solves per iteration (K a = −R, K b = ∂R/∂T), so it needs no
    arc-length SNES (PETSc 3.18 has none). The corrector starts from the
    converged point, so its first iteration is the tangent predictor. The
    tangent of the next step is the secant of the last one, which never
    reverses along the path; a temperature that passes the end is replaced by
    a fixed-temperature Newton step landing exactly on it.
    """

    def __init__(self, problem: FilmProblem, solver: NewtonSolver, settings: SolverSettings, stability=None):
        self.problem = problem
        self.solver = solver
        self.settings = settings
        self.stability = stability  # a stability.StabilityMonitor (records, never switches), or None
        create = solver.b.duplicate
        self.rhs, self.a, self.b, self.du, self.t_u, self.u_n, self.b_T = (create() for _ in range(7))
        self.dRdT_form = dolfinx.fem.form(problem.forms.temperature_derivative)
        self.arc_length = 0.0

    def _assemble_dRdT(self) -> None:
        assemble_temperature_derivative(self.b_T, self.dRdT_form, self.problem.bcs)

    def run(self, end: float, on_step: Callable[[StepOutcome], None] | None = None,
            secant: tuple[np.ndarray, float] | None = None) -> ContinuationResult:
        """Continue to ``end``. ``secant`` (Δu array, ΔT) of a step that led to the current state sets the
        first direction, scale and length (a hand-over from temperature steps that stalled)."""
        problem, settings, solver = self.problem, self.settings, self.solver
        start = problem.temperature
        direction = 1.0 if end >= start else -1.0
        theta = abs(end - start)
        result = ContinuationResult(completed=True, message="")
        if theta <= 1e-12:
            result.message = "start and end temperatures coincide"
            return result
        u_vec = _compat.petsc_vec(problem.u)
        x = solver.x
        ksp = solver.snes.getKSP()
        converged_T = start
        u_vec.copy(self.u_n)
        # Unit tangent in the scaled norm ‖(du, dT)‖² = du·du/U² + dT²/Θ²: the first step is along T
        # alone (a plain temperature step); later ones follow the secant of the last step.
        t_T = direction * theta
        self.t_u.set(0.0)
        scale_u = None  # U, fixed at the first solve
        ds = StepSize(settings.initial_step / theta, settings.min_step / theta,
                      math.sqrt(2.0) * settings.max_step / theta, settings.target_iterations,
                      name="arc-length step", limit="solver.min_step")
        if secant is not None and secant[1] != 0.0:
            # Equal weight to u and T along the secant, as along the first tangent below.
            du, dT_last = secant
            with self.t_u.localForm() as local:
                local.array[:] = du  # owned and ghost values, the layout of the Function's array
            du_norm = self.t_u.norm()
            scale_u = theta * max(du_norm, 1e-300) / abs(dT_last)
            length = math.sqrt(du_norm**2 / scale_u**2 + dT_last**2 / theta**2)
            self.t_u.scale(1.0 / length)
            t_T = dT_last / length
            ds.size = min(length, ds.largest)
        while True:
            if abs(end - converged_T) <= 1e-12 * max(1.0, abs(end)):
                break
            tick = time.perf_counter()
            outcome = self._corrector(x, ksp, converged_T, t_T, scale_u, theta, ds.size)
            ok, iterations, T_new, scale = outcome
            if scale_u is None and scale is not None:
                scale_u = scale
            elapsed = time.perf_counter() - tick
            if ok and (T_new - end) * direction > 0:
                # Past the end: land on it with a fixed-temperature step from the last converged state.
                self.u_n.copy(u_vec)
                problem.u.x.scatter_forward()
                problem.set_temperature(end)
                report = solver.solve(converged_T)
                ok = report.converged and finite(problem.u, problem.comm)
                iterations, T_new = iterations + report.iterations, end
            if ok:
                x_new = u_vec.copy()
                x_new.axpy(-1.0, self.u_n)  # secant u part
                dT = T_new - converged_T
                step_norm = math.sqrt(x_new.dot(x_new) / scale_u**2 + dT**2 / theta**2)
                # The first step's constraint fixes ΔT alone: nothing to compare with.
                first = result.steps == [] and secant is None
                if not first and T_new != end and step_norm > MAX_STRETCH * ds.size:
                    # The corrector wandered far off the predicted arc (jumped to another branch): retry
                    # with a shorter arc instead of skipping part of the path.
                    x_new.destroy()
                    ok = False
            if ok:
                if step_norm > 0:
                    x_new.copy(self.t_u)
                    self.t_u.scale(1.0 / step_norm)
                    t_T = dT / step_norm
                x_new.destroy()
                self.arc_length += step_norm * theta
                if self.stability is not None:
                    self.stability.observe(converged_T, T_new)
                converged_T = T_new
                u_vec.copy(self.u_n)
                step = StepOutcome(temperature=T_new, newton_iterations=iterations, step=dT, wall_time_s=elapsed,
                                   arc_length=self.arc_length)
                result.steps.append(step)
                logger.debug("T = %.5g °C  arc length %.4g  %d iterations  %.1f s", T_new, self.arc_length,
                            iterations, elapsed)
                if on_step is not None:
                    on_step(step)
                ds.grow(iterations)
                continue
            self.u_n.copy(u_vec)
            problem.u.x.scatter_forward()
            problem.set_temperature(converged_T)
            ds.cut_back()
            logger.warning("arc-length step from T = %.6g °C failed; cutting back to %.3g", converged_T, ds.size)
            if ds.exhausted:
                result.completed = False
                result.message = ds.message(f"arc-length continuation did not converge beyond T = {converged_T:.6g} °C")
                return result
        result.message = f"reached T = {converged_T:.6g} °C in {len(result.steps)} arc-length steps"
        return result

    def _corrector(self, x, ksp, T_n: float, t_T: float, scale_u, theta: float, ds: float):
        """Bordered Newton from (u_n, T_n); returns (converged, iterations, T, displacement scale)."""
        tick = time.perf_counter()
        try:
            return self._bordered_newton(x, ksp, T_n, t_T, scale_u, theta, ds)
        finally:
            self.solver.timings["newton"] += time.perf_counter() - tick

    def _bordered_newton(self, x, ksp, T_n: float, t_T: float, scale_u, theta: float, ds: float):
        problem, solver, settings = self.problem, self.solver, self.settings
        self.u_n.copy(x)
        solver.begin_step(T_n)
        T = T_n
        reference = None
        for iteration in range(1, settings.max_iterations + 1):
            problem.set_temperature(T)
            solver._assemble_residual(None, x, self.rhs)
            norm = self.rhs.norm()
            if reference is not None and (norm <= settings.rtol * reference or norm <= settings.atol):
                return True, iteration - 1, T, scale_u
            if not math.isfinite(norm):
                return False, iteration, T, scale_u
            solver._assemble_jacobian(None, x, solver.A, solver.A)
            self._assemble_dRdT()
            ksp.setOperators(solver.A)
            self.rhs.scale(-1.0)
            ksp.solve(self.rhs, self.a)
            ksp.solve(self.b_T, self.b)
            if ksp.getConvergedReason() < 0:
                return False, iteration, T, scale_u
            if scale_u is None:
                # Equal weight to u and T along the first tangent: U = Θ ‖K⁻¹ ∂R/∂T‖.
                scale_u = theta * max(self.b.norm(), 1e-300)
            # Constraint g = t_u·(x − u_n)/U² + t_T (T − T_n)/Θ² − Δs, linear: its Newton update is exact.
            x.copy(self.du)
            self.du.axpy(-1.0, self.u_n)
            g = self.t_u.dot(self.du) / scale_u**2 + t_T * (T - T_n) / theta**2 - ds
            denominator = t_T / theta**2 - self.t_u.dot(self.b) / scale_u**2
            dT = (-g - self.t_u.dot(self.a) / scale_u**2) / denominator
            # du = a − b dT
            self.a.axpy(-dT, self.b)
            x.axpy(1.0, self.a)
            T += dT
            if reference is None:
                reference = max(self.b_T.norm() * abs(dT), 1e-300)
            solver._to_function(x)
            # At the residual's round-off floor: converged when the update is negligible (as SNES's stol).
            if iteration > 1 and self.a.norm() <= settings.stol * x.norm() and abs(dT) <= settings.stol * theta:
                problem.set_temperature(T)
                return True, iteration, T, scale_u
        return False, settings.max_iterations, T, scale_u
