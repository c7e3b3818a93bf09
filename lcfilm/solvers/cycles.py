"""Breaking a Newton 2-cycle: an iterate that undoes the one before, for ever.

Regularised Coulomb friction does it at a point of the film that barely needs friction to stay where it is
(a point resting inside a contact patch). The traction turns over within a slip rate v_ε. So the tangent of a
sliding iterate hardly sees the friction, and each update throws the point's slip to the other side of zero:
the iterates alternate between a − μ p / k and a + μ p / k about the point a where the rest of the film would put
it. Measured on the hot-plate triangle's shell, the residual alternated between 1.26e-5 and 1.36e-5 with every
update 2.1e-3 mm, for 30 iterations, and the step was then cut back twice. Without friction the same step
converged in 6 iterations.

When an update undoes the one before (their sum is under ``REVERSAL`` of the update, and the update has not
shrunk below half the one before), the iterate moves to the midpoint of the two. That is a, near the root
when the point barely needs friction, and Newton converges from there (the same step: 9 iterations). A cycle
about a point that does need friction to stick is not helped: its midpoint is on the sliding side, and the
cycle comes back (no worse than without the breaker).
"""

from __future__ import annotations

from collections.abc import Callable

from petsc4py import PETSc

# An update Δ_k with |Δ_k + Δ_{k−1}| below this fraction of |Δ_k|, and |Δ_k| at least half of |Δ_{k−1}| (not
# contracting), closes a 2-cycle.
REVERSAL = 0.25
NOT_CONTRACTING = 0.5


class CycleBreaker:
    """A SNES update hook (``attach``) that moves an iterate caught in a 2-cycle to the midpoint of its last two,
    and recomputes the residual there with ``residual(snes, x, f)``; ``broken`` counts the cycles broken."""

    def __init__(self, template: PETSc.Vec, residual: Callable[[PETSc.SNES, PETSc.Vec, PETSc.Vec], None]):
        self.residual = residual
        self._iterates = [template.duplicate() for _ in range(3)]  # the last three, the oldest first
        self._updates = [template.duplicate() for _ in range(2)]
        self._kept = 0
        self.broken = 0

    def attach(self, snes: PETSc.SNES) -> None:
        snes.setUpdate(self)

    def __call__(self, snes: PETSc.SNES, iteration: int) -> None:
        x = snes.getSolution()
        if iteration == 0:
            self._kept = 0
        oldest = self._iterates.pop(0)
        x.copy(oldest)
        self._iterates.append(oldest)
        self._kept = min(self._kept + 1, 3)
        if self._kept < 3:
            return
        older, previous, current = self._iterates
        update_before, update = self._updates
        previous.copy(update_before)
        update_before.axpy(-1.0, older)
        current.copy(update)
        update.axpy(-1.0, previous)
        size, size_before = update.norm(), update_before.norm()
        update_before.axpy(1.0, update)  # what is left of the two updates together
        if size > 0.0 and size >= NOT_CONTRACTING * size_before and update_before.norm() <= REVERSAL * size:
            x.axpy(-0.5, update)
            self.residual(snes, x, snes.getFunction()[0])
            x.copy(current)
            self._kept = 1  # the history starts again from the midpoint
            self.broken += 1

    def destroy(self) -> None:
        for vec in self._iterates + self._updates:
            vec.destroy()
