"""The 2-cycle breaker (``lcfilm.solvers.cycles``) on one regularised-friction point, in a PETSc SNES.

The point sits on a spring k pulling it to a and on regularised Coulomb friction:
g(s) = k (s − a) + μ p s / √(s² + v²). From s far from zero the friction's tangent vanishes, and Newton alternates
between a − μ p / k and a + μ p / k for ever. When a is within v of zero (a point that barely needs friction), the
midpoint of the two is a, and Newton converges from there.
"""

from __future__ import annotations

import math

import pytest
from petsc4py import PETSc

from lcfilm.solvers.cycles import CycleBreaker

K, MU_P, V = 1.0, 1.0, 1e-3


def _force(s: float, a: float) -> float:
    return K * (s - a) + MU_P * s / math.sqrt(s * s + V * V)


def _stiffness(s: float) -> float:
    return K + MU_P * V * V / (s * s + V * V) ** 1.5


def _solve(a: float, start: float, breaker: bool) -> tuple[int, int, float, int]:
    """(SNES converged reason, iterations, root, cycles broken)."""
    snes = PETSc.SNES().create(PETSc.COMM_SELF)
    f, x = PETSc.Vec().createSeq(1), PETSc.Vec().createSeq(1)
    J = PETSc.Mat().createAIJ([1, 1], nnz=1, comm=PETSc.COMM_SELF)

    def residual(snes, x, f):
        f.setValue(0, _force(x.getValue(0), a))
        f.assemble()

    def jacobian(snes, x, A, P):
        P.setValue(0, 0, _stiffness(x.getValue(0)))
        P.assemble()

    snes.setFunction(residual, f)
    snes.setJacobian(jacobian, J)
    snes.setType("newtonls")
    options = PETSc.Options()
    for key, value in {"cyc_snes_linesearch_type": "basic", "cyc_ksp_type": "preonly", "cyc_pc_type": "lu",
                       "cyc_snes_max_it": 30, "cyc_snes_rtol": 1e-12, "cyc_snes_atol": 1e-14,
                       "cyc_snes_stol": 0.0}.items():
        options[key] = value
    snes.setOptionsPrefix("cyc_")
    snes.setFromOptions()
    cycles = CycleBreaker(x, residual)
    if breaker:
        cycles.attach(snes)
    x.setValue(0, start)
    x.assemble()
    snes.solve(None, x)
    result = snes.getConvergedReason(), snes.getIterationNumber(), x.getValue(0), cycles.broken
    cycles.destroy()
    for obj in (snes, f, x, J):
        obj.destroy()
    for key in ("snes_linesearch_type", "ksp_type", "pc_type", "snes_max_it", "snes_rtol", "snes_atol", "snes_stol"):
        options.delValue("cyc_" + key)
    return result


def test_plain_newton_cycles_on_a_point_that_barely_needs_friction():
    reason, iterations, s, _ = _solve(a=2e-4, start=1.0, breaker=False)
    assert reason < 0 and iterations == 30
    # On the cycle, to within what the friction's slope left at |s| ≈ 1 moves it (measured 2.5e-6).
    assert min(abs(s - (2e-4 - MU_P / K)), abs(s - (2e-4 + MU_P / K))) < 1e-5


@pytest.mark.parametrize("a", [2e-4, -5e-4])
def test_the_breaker_moves_it_to_the_midpoint_and_newton_converges(a):
    reason, iterations, s, broken = _solve(a=a, start=1.0, breaker=True)
    assert reason > 0 and iterations < 15, (reason, iterations)
    assert broken == 1
    assert abs(_force(s, a)) < 1e-12


def test_a_converging_newton_is_left_alone():
    """The spring alone beyond the friction's reach (a = 5: sliding): Newton converges without a break."""
    reason, iterations, s, broken = _solve(a=5.0, start=1.0, breaker=True)
    assert reason > 0 and broken == 0
    assert s == pytest.approx(5.0 - MU_P / K, abs=1e-6)
