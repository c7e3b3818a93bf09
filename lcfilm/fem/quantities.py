"""What a step's record reads off the problem: the elastic energy, the terms' energies and integrals, the
film's weight, the plate's centre of pressure and penetration, the deformed film's curvature fields."""

from __future__ import annotations

import dolfinx.fem
import numpy as np
from mpi4py import MPI

from .. import _compat
from .kinematics import lamina_curvatures


class FilmQuantities:
    """Scalars and fields of one problem's current state; each form is compiled on first use."""

    def __init__(self, problem):
        self.problem = problem
        self.comm: MPI.Comm = problem.comm
        self._energy = None
        self._term_forms = None
        self._curvatures = None

    def _sum(self, form) -> float:
        return self.comm.allreduce(dolfinx.fem.assemble_scalar(form), op=MPI.SUM)

    def energy(self) -> float:
        """The film's elastic energy (N mm)."""
        if self._energy is None:
            self._energy = dolfinx.fem.form(self.problem.forms.energy)  # compiled once, assembled every step
        return self._sum(self._energy)

    def weight(self) -> float:
        """|ρ g| integrated over the whole film (N): the force scale of a scene under gravity (0 without)."""
        problem = self.problem
        if problem.scene.gravity is None:
            return 0.0
        g = float(np.linalg.norm(problem.scene.gravity.g))
        return problem.energy_factor * g * self._sum(dolfinx.fem.form(problem.material.density * problem.dx))

    def term_values(self) -> dict[str, float]:
        """The terms' energies and integrals (gravity_energy, weight, contact_force, contact_area, …)."""
        problem = self.problem
        if self._term_forms is None:
            forms = {}
            for term in problem.terms:
                forms.update(term.energies())
                forms.update(term.quantities())
            self._term_forms = {name: dolfinx.fem.form(form) for name, form in forms.items()}
        values = {name: self._sum(form) for name, form in self._term_forms.items()}
        if problem.scene.contact is not None:
            values["penetration_ratio"] = problem.nodes.penetration_ratio(problem.scene.contact.plane)
            values["contact_center"] = self.contact_center(values.pop("contact_moment_x"),
                                                           values.pop("contact_moment_y"), values["contact_force"])
        return values

    def contact_center(self, moment_x: float, moment_y: float, force: float) -> list[float] | None:
        """The centre of pressure (x, y), mm in the reference plane: where on the film the plate's push acts
        (``None`` off the plate). It lies under the centre of mass of a film at rest; a film rocking from
        one end to the other carries it along. The half model's lies on its mirror plane, y = 0."""
        if force <= 0.0:
            return None
        return [moment_x / force, 0.0 if self.problem.kin.mirror else moment_y / force]

    def curvature_fields(self) -> dict:
        """Per-cell curvatures of the deformed film (1/mm, at cell midpoints, positive towards +z):
        ``curvature`` the principal curvature of larger magnitude (1/r_c) and ``gaussian_curvature``."""
        if self._curvatures is None:
            Q = self.problem.material.space
            dominant, _, gauss = lamina_curvatures(self.problem.kin, self.problem.u)
            self._curvatures = {name: (dolfinx.fem.Function(Q, name=name), _compat.compile_expression(expr, Q))
                                for name, expr in (("curvature", dominant), ("gaussian_curvature", gauss))}
        for function, expr in self._curvatures.values():
            _compat.interpolate_expression(function, expr)
        return {name: function for name, (function, _) in self._curvatures.items()}
