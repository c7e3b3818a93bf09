"""The film as a Kirchhoff–Love shell of its bottom face (``fem.shell``), composed for one scene on the outline's
triangles: the same interface as ``fem.problem.FilmProblem`` (spaces, forms, supports, temperature, the
quantities a step records), so Newton, the continuation and the run's observers serve both.

The shell holds what ``plan.models.shell_eligibility`` lets through: a film clamped or free (a static one's
rigid motions held by the solid's point constraints), at a temperature uniform or one per cell, under gravity,
on the plate and moving, as the solid models are.
"""

from __future__ import annotations

from dataclasses import replace

import dolfinx.fem
import dolfinx.mesh
import numpy as np
import ufl
from mpi4py import MPI

from .. import _compat
from ..plan.checks import slenderness
from ..plan.fidelity import Discretisation
from ..plan.laminate import through_thickness_mean
from ..plan.models import directors_at
from ..scene import Scene
from .fields import dg0_cell_dofs
from .mesh import FilmMesh
from .nodes import FilmNodes
from .problem import SceneProblem
from .quantities import FilmQuantities
from .shell import FibreField, ShellKinematics, StackFields, membrane_energy_momentum, shell_forms, surface_curvatures
from .supports import CLAMPED_ENDS, clamped_facets, supports
from .thermal import ThermalState

RADIANS_PER_STEP = 0.1  # the film's bending over its span in a first temperature step


def bending_steps(scene: Scene, disc: Discretisation):
    """The scene's continuation settings with its temperature steps (in K) scaled to the film: a slender film
    turns by radians per kelvin, and Newton converges on a step that bends the span by about a tenth of a
    radian (measured: a 2 µm bilayer strip 20 mm long rolls 5 rad per K; the default 10 K first step, and
    every cut-back to the 0.1 K at which arc-length takes over, diverged). A step setting the scene gives (one
    that differs from its default) is kept, and the scaled ones are fitted around it (min ≤ initial ≤ max)."""
    settings, defaults = scene.solver, type(scene.solver)()
    span = abs(scene.temperature.end - scene.temperature.start)
    bending = disc.curvature_estimate * slenderness(scene, "shell") * scene.geometry.thickness.minimum()
    if span == 0 or bending == 0:
        return settings
    kelvin = RADIANS_PER_STEP * span / bending  # per step of RADIANS_PER_STEP
    steps = {name: getattr(settings, name) if getattr(settings, name) != getattr(defaults, name)
             else min(getattr(defaults, name), factor * kelvin)
             for name, factor in (("initial_step", 1.0), ("max_step", 10.0), ("switch_step", 1e-2),
                                  ("min_step", 1e-4))}
    given = {name for name in steps if getattr(settings, name) != getattr(defaults, name)}
    if "initial_step" not in given:
        steps["initial_step"] = min(max(steps["initial_step"], steps["min_step"]), steps["max_step"])
    steps["max_step"] = max(steps["max_step"], steps["initial_step"])
    steps["min_step"] = min(steps["min_step"], steps["initial_step"])
    return replace(settings, **steps)


class ShellProblemForms:
    """The shell's energy, residual and mixed-Newton Jacobian; ∂R/∂T is derived (and the stack's rates kept
    from then on) only when a continuation asks for it."""

    static_residual = None

    def __init__(self, forms, fields: StackFields):
        self.energy, self.residual, self.jacobian = forms.energy, forms.residual, forms.jacobian
        self._fields = fields
        self._temperature_derivative = None

    @property
    def temperature_derivative(self) -> ufl.Form:
        if self._temperature_derivative is None:
            self._temperature_derivative = self._fields.temperature_derivative(self.residual)
        return self._temperature_derivative


class ShellCells:
    """Each local cell of the shell (owned, then ghosts) as the thermal state and the results writer read it:
    its midpoint at mid-thickness, thickness, director at mid-thickness and the ply there, the DG0 space; and,
    under the name ``material``, the stack's fields, which a temperature (one, or one per cell) refreshes."""

    def __init__(self, scene: Scene, mesh, stack: StackFields):
        self.scene, self.stack = scene, stack
        imap = mesh.topology.index_map(mesh.topology.dim)
        self.count, self.owned = imap.size_local + imap.num_ghosts, imap.size_local
        midpoints = stack.midpoints
        self.thickness = scene.geometry.thickness.evaluate(midpoints[:, 0], midpoints[:, 1])
        self.midpoints = np.column_stack([midpoints, 0.5 * self.thickness])
        self.space = _compat.scalar_space(mesh, "DG", 0)
        self.cell_dofs = dg0_cell_dofs(self.space, self.count)
        h = self.thickness
        if scene.director.profile == "layers":
            fractions = np.asarray(scene.ply_fractions_at(h), dtype=float)
            fractions = fractions if fractions.ndim == 2 else np.repeat(fractions[:, None], len(h), axis=1)
            middle = np.sum(np.cumsum(fractions, axis=0) < 0.5, axis=0)  # the ply holding ζ = ½
            plies = directors_at(scene, midpoints)
            self.directors = plies[middle, np.arange(len(h))]
        else:
            middle = np.zeros(len(h), dtype=int)
            self.directors = directors_at(scene, midpoints, zeta_samples=3)[1]
        self.ply_id = dolfinx.fem.Function(self.space, name="ply")
        self.ply_id.x.array[self.cell_dofs] = middle
        self.density = stack.density  # mass per area: what gravity and inertia integrate over the face

    def per_ply(self, values) -> np.ndarray:
        """One value per ply → each cell's mean through its thickness (a cell holds the whole stack)."""
        return through_thickness_mean(self.scene, self.thickness, values)

    def set_temperature(self, T) -> None:
        self.stack.set_temperature(T)

    def set_stress_temperature(self, T) -> None:
        """The mixed Newton's stress follows the stack's current temperature: nothing to set apart."""


class ShellQuantities(FilmQuantities):
    """What a step's record reads off the shell: the solid models' (its energy with the interior penalty's, the
    terms' energies and integrals, its weight), and the curvatures of its face."""

    def curvature_fields(self) -> dict:
        """Per-cell curvatures of the deformed face (1/mm, at cell midpoints, positive towards +z)."""
        if self._curvatures is None:
            Q = self.problem.material.space
            dominant, _, gauss = surface_curvatures(ufl.SpatialCoordinate(self.problem.mesh), self.problem.u)
            self._curvatures = {name: (dolfinx.fem.Function(Q, name=name), _compat.compile_expression(expr, Q))
                                for name, expr in (("curvature", dominant), ("gaussian_curvature", gauss))}
        for function, expr in self._curvatures.values():
            _compat.interpolate_expression(function, expr)
        return {name: function for name, (function, _) in self._curvatures.items()}


class ShellProblem(SceneProblem):
    """Fields and forms of the shell for one scene on the outline's triangles. Gravity, the plate and inertia
    are the solid models' terms (``fem.terms``) on the face: the mass per area ∫ ρ dz on the bottom face, which
    the plate touches (a fibre's offset of the centre of mass, h/2 of a film's lever arm, is left out: relative
    h/(2L)), and the membrane's energy-momentum correction in the time steps."""

    # The hot-plate triangle (2838 DOFs, degree-3 triangles: a wider band than the sections'): Newton–Krylov on a
    # lagged LU took 19 GMRES iterations per Newton iteration, 1.9× the direct solve's time, and PETSc's own LU
    # factorised in 73 ms against MUMPS's 26 (docs/notes/shell.md).
    krylov_time_steps = False
    small_lu_time_steps = False

    def __init__(self, scene: Scene, film: FilmMesh, disc: Discretisation, dynamic_contact: bool = False):
        self.scene, self.film, self.disc = scene, film, disc
        self.thickness = scene.geometry.thickness  # h(x, y) as the mesh has it (the outline's own)
        self.mesh = film.mesh
        self.comm: MPI.Comm = self.mesh.comm
        self.energy_factor = 1.0
        self.time = 0.0
        self.V = _compat.vector_space(self.mesh, "Lagrange", disc.degree, dim=3)
        self.u = dolfinx.fem.Function(self.V, name="displacement")
        self.u_base = dolfinx.fem.Function(self.V, name="mixed_newton_base")
        self.kin = ShellKinematics(fibre=FibreField(self.u, disc.degree))
        self.nodes = FilmNodes(self.V, self.u, self.kin, self.thickness)
        self.stack = StackFields(scene, self.mesh)
        self.material = self.cells = ShellCells(scene, self.mesh, self.stack)
        self.thermal = ThermalState(scene, self.cells, self.material, self.nodes)
        self.dx = ufl.Measure("dx", domain=self.mesh, metadata={"quadrature_degree": disc.quadrature_degree})
        v, du = ufl.TestFunction(self.V), ufl.TrialFunction(self.V)
        vectors = _compat.vector_space(self.mesh, "DG", 0, dim=3)
        forms = shell_forms(self.stack.stack, self.mesh, self.u, self.u_base, v, du, disc.quadrature_degree,
                            clamped=self._clamped_measure(),
                            placeholders=(dolfinx.fem.Function(vectors), dolfinx.fem.Function(vectors)))
        self.forms = ShellProblemForms(forms, self.stack)
        X = ufl.SpatialCoordinate(self.mesh)
        self.add_optional_terms(v, du, dynamic_contact, dx=self.dx, ds=self.dx, energy_factor=self.energy_factor,
                                density=self.stack.density,
                                energy_momentum=lambda u_n, alpha_f: membrane_energy_momentum(
                                    self.stack.stack, X, self.u, u_n, v, alpha_f, self.dx))
        self.bcs = supports(scene, self.V, self.kin)
        self.quantities = ShellQuantities(self)
        self.continuation_settings = bending_steps(scene, disc)
        # Each temperature step starts from the last one's secant: a constant increment of curvature is nearly
        # one of displacement (docs/notes/shell.md: from the previous state narrow strips diverged mid-roll).
        self.secant_predictor = True

    def _clamped_measure(self) -> ufl.Measure | None:
        """ds over the clamped edges, where Nitsche's terms hold the slope flat (u = 0 holds their position)."""
        clamp = self.scene.supports.clamp
        if clamp not in CLAMPED_ENDS:
            return None
        facets = clamped_facets(self.mesh, clamp)
        fdim = self.mesh.topology.dim - 1
        tags = dolfinx.mesh.meshtags(self.mesh, fdim, facets, np.ones(len(facets), dtype=np.int32))
        return ufl.Measure("ds", domain=self.mesh, subdomain_data=tags,
                           metadata={"quadrature_degree": self.disc.quadrature_degree})(1)
