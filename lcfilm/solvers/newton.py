"""PETSc SNES on the film's forms, with the mixed-integration-point Jacobian.

The SNES is Newton with a line search (``basic`` by default: measured to
be the most robust here, since a backtracking search shortens the large
rotation steps the mixed Jacobian makes possible). The linear solver is a
direct LU (MUMPS when PETSc has it): Krylov methods with algebraic
multigrid diverged on these thin, high-aspect-ratio degree-2 meshes.

Time steps of larger models (``solver.newton = "krylov"``, the default from
``KRYLOV_MIN_DOFS`` DOFs on) use Newton–Krylov instead: GMRES on finite-difference products of the exact
Jacobian (``snes_mf_operator``: one residual each), preconditioned by the
LU of the assembled Jacobian, which is kept while GMRES converges in at
most ``KRYLOV_REFRESH`` iterations and refreshed at the next Newton
iteration when it does not. A residual costs about 1/100 of a Jacobian
assembly and factorisation (the triangle on the plate: 0.005 s against
0.5 s), so a Newton iteration on an LU several steps old is much cheaper.
Any PETSc option can be passed on (scene ``[solver.petsc_options]`` or
``lcfilm run --petsc-option``).

A time step's Newton breaks 2-cycles (``cycles.CycleBreaker``: regularised friction at a point that barely needs
it).
"""

from __future__ import annotations

import itertools
import logging
import time
from dataclasses import dataclass

import dolfinx.fem
import dolfinx.fem.petsc
from mpi4py import MPI
from petsc4py import PETSc

from .. import _compat
from ..fem.problem import FilmProblem
from ..scene import SceneError
from ..scene import Solver as SolverSettings
from .cycles import CycleBreaker

logger = logging.getLogger(__name__)

# Newton–Krylov: GMRES iterations beyond which the preconditioner's LU is refreshed at the next Newton iteration.
# Measured on the triangle on the plate (1 rank, a shared 2-core machine), its first 3 ms with GMRES to 1e-4:
# 10 → 41.7 s, 20 → 38.6 s, 40 → 58.4 s, against 71.2 s with a new Jacobian at every Newton iteration; its first
# 20 ms with GMRES to 1e-7: 10 → 248 s (187 LUs), 20 → 243 s (114 LUs).
KRYLOV_REFRESH = 20
# solver.newton = "auto" takes Newton–Krylov for time steps of at least this many DOFs. Measured (the benchmark,
# benchmarks/dynamics.py): the cantilever's section, 518 and 686 DOFs, 1.7× and 1.3× slower than a new LU at
# every iteration (an LU that small is cheap); the triangle on the plate, 7410 DOFs, 1.36× faster.
KRYLOV_MIN_DOFS = 3000


# Below this many DOFs a serial time step factorises with PETSc's own LU: MUMPS's set-up per factorisation
# dominates there. Measured on the hot-plate triangle's section (740 DOFs, 10 s of film time, 1 rank): 13.8 ms
# a step against 18.7 ms with MUMPS, the same steps and Newton counts. Quasi-static paths keep MUMPS, whose
# null-pivot detection the tangents near a fold or a bifurcation need. A model can decline both choices
# (fem.problem.SceneProblem.krylov_time_steps, small_lu_time_steps): the shell does.
SMALL_DIRECT_DOFS = 3000


def direct_solver_package(ranks: int = 2, dofs: int | None = None, dynamic: bool = False) -> str:
    """The LU package of lcfilm's direct solves: PETSc's own for a small serial time step, else MUMPS (or
    another parallel one PETSc has)."""
    if dynamic and ranks == 1 and dofs is not None and dofs < SMALL_DIRECT_DOFS:
        return "petsc"
    for package in ("mumps", "superlu_dist", "superlu"):
        if PETSc.Sys.hasExternalPackage(package):
            return package
    return "petsc"


def assemble_temperature_derivative(vec: PETSc.Vec, form, bcs) -> None:
    """∂R/∂T at the current (u, T) into ``vec``, zero on the supports (arc length, stability)."""
    with vec.localForm() as local:
        local.set(0.0)
    dolfinx.fem.petsc.assemble_vector(vec, form)
    vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    _compat.set_bc(vec, bcs, None, 0.0)


_PREFIXES = itertools.count()


def _apply_options(snes: PETSc.SNES) -> None:
    snes.setFromOptions()
    snes.getKSP().setFromOptions()
    snes.getKSP().getPC().setFromOptions()


def _refused(options: dict, error: PETSc.Error) -> SceneError:
    given = ", ".join(f"{key}={value}" for key, value in options.items()) or "(none given)"
    return SceneError("--petsc-option", f"PETSc refused the solver options {given} (PETSc error code "
                      f"{error.ierr}): expected option names and values that PETSc's SNES, KSP and PC accept")


def check_petsc_options(options: dict) -> None:
    """Refuse PETSc options that PETSc cannot apply, before any file is written: they are set on a small SNES of
    this process's own, whose linear solver is then set up on a 2 × 2 matrix (which tries the factorisation
    package, for one); what is printed or viewed is left out of the trial."""
    if not options:
        return
    prefix = "lcfilm_check_"
    database = PETSc.Options()
    # On lcfilm's own defaults (a direct solve), as the real solver would be.
    trial = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": direct_solver_package()}
    trial.update({key.lstrip("-"): value for key, value in options.items()
                  if "monitor" not in key and "view" not in key})
    for key, value in trial.items():
        database[prefix + key] = value
    snes, A = PETSc.SNES().create(PETSc.COMM_SELF), None
    try:
        A = PETSc.Mat().createAIJ([2, 2], nnz=1, comm=PETSc.COMM_SELF)
        for i in range(2):
            A.setValue(i, i, 2.0)
        A.assemble()
        snes.setOptionsPrefix(prefix)
        _apply_options(snes)
        ksp = snes.getKSP()
        ksp.setOperators(A, A)
        ksp.setUp()
    except PETSc.Error as error:
        raise _refused(options, error) from None
    finally:
        snes.destroy()
        if A is not None:
            A.destroy()
        for key in trial:
            database.delValue(prefix + key)


@dataclass
class SolveReport:
    converged: bool
    iterations: int
    reason: int
    residual_norm: float


class NewtonSolver:
    """SNES wrapper; ``solve(temperature_previous)`` runs Newton at the problem's current temperature."""

    def __init__(self, problem: FilmProblem, settings: SolverSettings, extra_options: dict | None = None):
        self.problem = problem
        self.settings = settings
        self.mixed = settings.stress_predictor == "mixed"
        index_map = problem.V.dofmap.index_map
        dofs = index_map.size_global * problem.V.dofmap.index_map_bs
        dynamic = problem.scene.dynamics is not None
        self.krylov = settings.newton == "krylov" or (settings.newton == "auto" and dynamic and dofs >= KRYLOV_MIN_DOFS
                                                      and problem.krylov_time_steps)
        self._refresh = True  # Newton–Krylov: assemble and factorise the preconditioner at the next chance
        self.residual = dolfinx.fem.form(problem.forms.residual)
        self.jacobian = dolfinx.fem.form(problem.forms.jacobian)
        self.b = dolfinx.fem.petsc.create_vector(self.residual)
        self.A = dolfinx.fem.petsc.create_matrix(self.jacobian)
        self.x = dolfinx.fem.petsc.create_vector(self.residual)
        self.x_last = dolfinx.fem.petsc.create_vector(self.residual)
        # Every support holds a zero displacement: the lifting A_{:,bc} (g − x_bc) then vanishes once the iterate
        # satisfies them, and skipping it saves most of a residual's cost (its element matrices next to the
        # supports: measured 0.046 of 0.057 s on the triangle's half model).
        self._bc_work = dolfinx.fem.petsc.create_vector(self.residual)
        self._homogeneous = self._bc_norm(None, 1.0) == 0.0
        self._first_jacobian = True
        # Where the time goes (s, this rank): residual and Jacobian assembly, and all Newton work
        # (the rest of which is the linear solves: MUMPS factorisation and triangular solves).
        self.timings = {"residual": 0.0, "jacobian": 0.0, "newton": 0.0}
        self.counts = {"jacobians": 0, "krylov_iterations": 0}

        prefix = f"lcfilm_{next(_PREFIXES)}_"  # never reused in a process (an id() can be, with stale options)
        options = PETSc.Options()
        defaults = {
            "snes_type": "newtonls",
            "snes_linesearch_type": "basic",
            "snes_max_it": settings.max_iterations,
            "snes_rtol": settings.rtol,
            "snes_atol": settings.atol,
            "snes_stol": settings.stol,
            # The mixed Newton's first iterates legitimately raise the residual by orders of magnitude.
            "snes_divergence_tolerance": 1e300,  # off (-1 means "default" from PETSc 3.22 on)
            "snes_max_funcs": 10 * settings.max_iterations + 10,
            "ksp_type": "preonly",
            "pc_type": "lu",
            "pc_factor_mat_solver_type": direct_solver_package(problem.comm.size, dofs,
                                                               dynamic and problem.small_lu_time_steps),
        }
        if defaults["pc_factor_mat_solver_type"] == "mumps":
            defaults["mat_mumps_icntl_14"] = 80  # workspace headroom for large 3D factorisations
            defaults["mat_mumps_icntl_24"] = 1  # detect null pivots instead of failing
        if self.krylov:
            # GMRES to 1e-7: Newton then converges as with the direct solve. Measured on the first 20 ms of the
            # triangle on the plate (1 rank, a shared machine): direct 49 steps, 492 Newton iterations, 372 s;
            # GMRES to 1e-3 101 steps, 1038 iterations, 304 s (the inexact Newton takes more iterations, and the
            # step controller smaller steps); 1e-5 66, 684, 249 s; 1e-7 54, 531, 243 s. One that does not get
            # there in 60 iterations still gives Newton a direction, and a refresh. Each GMRES iteration is a
            # residual: SNES's count of them must allow a full GMRES per Newton iteration.
            defaults.update({"snes_mf_operator": "", "ksp_type": "gmres", "ksp_rtol": 1e-7, "ksp_max_it": 60,
                             "ksp_gmres_restart": 60, "snes_max_linear_solve_fail": settings.max_iterations,
                             "snes_max_funcs": 70 * settings.max_iterations + 10})
        defaults.update(dict(settings.petsc_options))
        defaults.update(extra_options or {})
        for key, value in defaults.items():
            options[prefix + key.lstrip("-")] = value
        self._prefix = prefix
        self._option_keys = list(defaults)

        snes = PETSc.SNES().create(problem.comm)
        snes.setOptionsPrefix(prefix)
        snes.setFunction(self._assemble_residual, self.b)
        snes.setJacobian(self._assemble_jacobian, self.A)
        self.snes = snes
        try:
            _apply_options(snes)
        except PETSc.Error as error:
            self.destroy()
            raise _refused(extra_options or dict(settings.petsc_options), error) from None
        if self.krylov:
            snes.setMonitor(self._watch_krylov)
        self.cycles = CycleBreaker(self.x, self._assemble_residual) if dynamic else None
        if self.cycles is not None:
            self.cycles.attach(snes)
        self.update_tolerance = 0.0  # see hold_updates_to
        self._first_norm, self._last_update = 0.0, None

    # ------------------------------------------------------------------ callbacks
    def _to_function(self, x: PETSc.Vec) -> None:
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        x.copy(_compat.petsc_vec(self.problem.u))
        self.problem.u.x.scatter_forward()

    def _assemble_residual(self, snes, x: PETSc.Vec, b: PETSc.Vec) -> None:
        tick = time.perf_counter()
        self._to_function(x)
        with b.localForm() as b_local:
            b_local.set(0.0)
        dolfinx.fem.petsc.assemble_vector(b, self.residual)
        if not (self._homogeneous and self._bc_norm(x, -1.0) == 0.0):
            _compat.apply_lifting(b, self.jacobian, self.problem.bcs, x, -1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        _compat.set_bc(b, self.problem.bcs, x, -1.0)
        self.timings["residual"] += time.perf_counter() - tick

    def _bc_norm(self, x: PETSc.Vec | None, scale: float) -> float:
        """max |scale (g − x)| over the supports' DOFs, all ranks (g alone without ``x``)."""
        work = self._bc_work
        with work.localForm() as local:
            local.set(0.0)
        _compat.set_bc(work, self.problem.bcs, x, scale)
        return work.norm(PETSc.NormType.NORM_INFINITY)

    def hold_updates_to(self, tolerance: float) -> None:
        """Newton also converges at an iteration that moves no DOF by more than ``tolerance`` (mm) and by at
        most a quarter of what the iteration before it moved (contracting at that rate, what is left is at most
        a third of the update): for time steps, whose own error is far larger than the residual test's. The
        residual, step and function-count tests are kept as PETSc's default has them."""
        self.update_tolerance = float(tolerance)
        if self.update_tolerance > 0.0:
            self.snes.setConvergenceTest(self._converged)
        else:
            self.snes.setConvergenceTest("default")

    def _converged(self, snes, iteration: int, norms) -> int:
        xnorm, step_norm, fnorm = norms
        reason = PETSc.SNES.ConvergedReason
        rtol, atol, stol, _ = snes.getTolerances()
        if fnorm != fnorm:
            return reason.DIVERGED_FNORM_NAN
        if iteration == 0:
            self._first_norm, self._last_update = fnorm, None
            return reason.CONVERGED_FNORM_ABS if fnorm <= atol else reason.ITERATING
        if fnorm <= atol:
            return reason.CONVERGED_FNORM_ABS
        if fnorm <= rtol * self._first_norm:
            return reason.CONVERGED_FNORM_RELATIVE
        if step_norm <= stol * xnorm:
            return reason.CONVERGED_SNORM_RELATIVE
        update = snes.getSolutionUpdate().norm(PETSc.NormType.NORM_INFINITY)
        previous, self._last_update = self._last_update, update
        if previous is not None and update <= self.update_tolerance and update <= 0.25 * previous:
            return reason.CONVERGED_SNORM_RELATIVE
        if 0 <= snes.getMaxFunctionEvaluations() <= snes.getFunctionEvaluations():
            return reason.DIVERGED_FUNCTION_COUNT
        return reason.ITERATING

    def refresh_preconditioner(self) -> None:
        """Newton–Krylov: assemble and factorise the preconditioner at the next Newton iteration."""
        self._refresh = True

    def _watch_krylov(self, snes, iteration: int, norm: float) -> None:
        """After each Newton iteration: refresh the preconditioner if GMRES needed many iterations or failed."""
        if iteration == 0:
            return
        ksp = snes.getKSP()
        used = ksp.getIterationNumber()
        self.counts["krylov_iterations"] += used
        if used > KRYLOV_REFRESH or ksp.getConvergedReason() < 0:
            self.refresh_preconditioner()

    def _assemble_jacobian(self, snes, x: PETSc.Vec, A: PETSc.Mat, P: PETSc.Mat) -> None:
        if self.krylov and not self._refresh:
            # The matrix-free operator moves to x; P and its factorisation are kept. The mixed predictor's
            # previous iterate follows along, for when P is next assembled.
            x.copy(self.x_last)
            self._first_jacobian = False
            A.assemble()
            return
        self._refresh = False
        self.counts["jacobians"] += 1
        tick = time.perf_counter()
        self._to_function(x)
        problem = self.problem
        base = _compat.petsc_vec(problem.u_base)
        if not self.mixed:
            x.copy(base)  # consistent Jacobian: the stress of the current iterate
        elif self._first_jacobian:
            # First iteration: the converged stress of the step's start (u_base and ε*_s set by solve).
            self._first_jacobian = False
        else:
            # Later iterations: the stress the previous iterate's linearised strain predicts, at the
            # iterate's temperature (which moves during arc-length continuation).
            problem.material.set_stress_temperature(problem.thermal.state)
            self.x_last.copy(base)
        problem.u_base.x.scatter_forward()
        x.copy(self.x_last)
        P.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(P, self.jacobian, bcs=problem.bcs)
        P.assemble()
        if A.handle != P.handle:
            A.assemble()
        self.timings["jacobian"] += time.perf_counter() - tick

    # ------------------------------------------------------------------ solve
    def solve(self, start_temperature, base=None) -> SolveReport:
        """Newton from the current ``u`` (the last converged state) at the problem's temperature.

        ``start_temperature`` is the temperature of that converged state: the mixed Newton's first
        stress is the converged stress there. ``base``: that converged state when ``u`` starts from a
        prediction instead (a Function; the time steps' constant-velocity predictor).
        """
        problem = self.problem
        _compat.petsc_vec(problem.u).copy(self.x)
        self.begin_step(start_temperature, base)
        tick = time.perf_counter()
        self.snes.solve(None, self.x)
        self.timings["newton"] += time.perf_counter() - tick
        reason = self.snes.getConvergedReason()
        iterations = self.snes.getIterationNumber()
        if reason <= 0:
            self.refresh_preconditioner()  # the step is retried smaller: not on the LU that may be why it failed
        norm = self.snes.getFunctionNorm()
        self._to_function(self.x)
        if self.mixed:
            problem.material.set_stress_temperature(problem.thermal.state)
        return SolveReport(converged=reason > 0, iterations=iterations, reason=reason, residual_norm=norm)

    def residual_norm(self, state) -> float:
        """|R| at ``state`` (a Function), at the problem's temperature and time step."""
        _compat.petsc_vec(state).copy(self.x)
        self._assemble_residual(self.snes, self.x, self.b)
        return self.b.norm()

    def begin_step(self, start_temperature, base=None) -> None:
        """Start a continuation step from the converged ``u`` (or ``base``) at ``start_temperature``."""
        problem = self.problem
        _compat.petsc_vec(problem.u if base is None else base).copy(_compat.petsc_vec(problem.u_base))
        problem.u_base.x.scatter_forward()
        if self.mixed:
            problem.material.set_stress_temperature(start_temperature)
        self._first_jacobian = True

    def time_split(self) -> dict:
        """Seconds (slowest rank) in residual and Jacobian assembly and in the linear solves."""
        comm = self.problem.comm
        t = {k: comm.allreduce(v, op=MPI.MAX) for k, v in self.timings.items()}
        cycles = {"cycles_broken": self.cycles.broken} if self.cycles is not None else {}
        return {"residual_assembly_s": t["residual"], "jacobian_assembly_s": t["jacobian"],
                "linear_solves_s": max(t["newton"] - t["residual"] - t["jacobian"], 0.0), **self.counts, **cycles,
                "newton": "krylov" if self.krylov else "direct"}

    def destroy(self) -> None:
        self.snes.destroy()
        self.A.destroy()
        self.b.destroy()
        self.x.destroy()
        self.x_last.destroy()
        self._bc_work.destroy()
        if self.cycles is not None:
            self.cycles.destroy()
        options = PETSc.Options()
        for key in self._option_keys:
            options.delValue(self._prefix + key.lstrip("-"))
