"""The film's finite-element problem, composed: spaces → fields → constitutive model → forms → terms →
supports. Each stage is a module of its own (``fields``, ``thermal``, ``constitutive``, ``forms``,
``terms/``, ``supports``); this class only joins them for one scene on one mesh."""

from __future__ import annotations

import logging

import dolfinx.fem
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from .. import _compat
from ..plan.fidelity import Discretisation
from ..scene import Scene
from .constitutive import ConstitutiveModel
from .fields import CellData, MaterialFields
from .forms import WeightedMeasure, add_terms, elastic_forms, surface_measure
from .kinematics import displacement_gradient, kinematics
from .mesh import FilmMesh
from .nodes import FilmNodes
from .quantities import FilmQuantities
from .supports import supports
from .terms import Context, build_terms
from .terms.inertia import alpha_parameters
from .thermal import ThermalState

logger = logging.getLogger(__name__)


class SceneProblem:
    """What the film's models (this 3D / section / half / ring problem, ``fem.shell_problem``'s shell) share:
    the optional terms a scene switches on, and the programme's temperature and ramp as the steppers set them.
    A model sets ``scene``, ``mesh``, ``kin``, ``u``, ``V``, ``forms`` and ``thermal``, then adds its terms."""

    # Whether the model's time steps take solvers.newton's Newton–Krylov on a lagged LU under auto (above its DOF
    # threshold), and PETSc's own LU when small and serial (below its own): both measured on the solid models.
    krylov_time_steps = True
    small_lu_time_steps = True

    def add_optional_terms(self, v, du, dynamic_contact: bool, **measures_and_material) -> None:
        """Build the terms (``fem.terms``) on the model's measures and material (``dx``, ``ds``, ``density``,
        ``energy_factor``, and ``stress``, ``grad`` or ``energy_momentum`` for inertia) and add them to its forms.
        Static loads start off (the flat, unloaded reference is step 0) and are ramped on by the run; a dynamic
        run has them from its first instant."""
        scene = self.scene
        ramped = scene.gravity is not None and scene.dynamics is None
        self.load_factor = dolfinx.fem.Constant(self.mesh, PETSc.ScalarType(0.0 if ramped else 1.0))
        T0 = scene.temperature.start
        stiffness = min(min(scene.ply_material(i).moduli(T0)) for i in range(len(scene.plies)))
        context = Context(scene=scene, kin=self.kin, u=self.u, v=v, du=du, load_factor=self.load_factor,
                          reference_thickness=scene.geometry.thickness.minimum(), stiffness=stiffness,
                          dynamic_contact=dynamic_contact, **measures_and_material)
        if scene.dynamics is not None:
            context.u_previous = dolfinx.fem.Function(self.V, name="displacement_previous")
            context.alpha_f = alpha_parameters(scene.dynamics.rho_infinity)["alpha_f"]
            context.time_step = dolfinx.fem.Constant(self.mesh, PETSc.ScalarType(scene.dynamics.time_step))
        self.terms = build_terms(scene, context)
        self.inertia = next((term for term in self.terms if term.name == "inertia"), None)
        add_terms(self.forms, self.terms, self.u, du)

    # The temperature, as the steppers set and read it (``thermal`` has the rest).
    @property
    def temperature(self) -> float:
        """The temperature set (°C): the mean over the film of a temperature field."""
        return self.thermal.temperature

    def set_temperature(self, T) -> None:
        self.thermal.set(T)

    @property
    def needs_ramp(self) -> bool:
        """A static solve has loads or a temperature field to ramp on (or, a ring, its closing to settle)."""
        static = self.scene.dynamics is None
        return static and (self.scene.gravity is not None or self.scene.temperature.is_field or self.kin.settles)

    def apply_ramp(self, share: float) -> None:
        """``share`` of the static loads and of the temperature field."""
        if self.scene.gravity is not None:
            self.load_factor.value = share
        if self.scene.temperature.is_field:
            self.thermal.set(self.thermal.at(0.0, ramp=share))

    def num_dofs(self) -> int:
        imap = self.V.dofmap.index_map
        return imap.size_global * self.V.dofmap.index_map_bs


class FilmProblem(SceneProblem):
    """Fields and forms for one scene on one mesh. ``kin``: the model's kinematics (by default the one its
    discretisation names: ``fem.kinematics``). ``dynamic_contact``: a static problem with the time steps'
    contact law (``run.settle``: the start of a dynamic run)."""

    def __init__(self, scene: Scene, film: FilmMesh, disc: Discretisation, kin=None, dynamic_contact: bool = False):
        self.scene, self.film, self.disc = scene, film, disc
        self.kin = kin if kin is not None else kinematics(disc.model, disc, scene.geometry)
        self.mesh = film.mesh
        self.comm: MPI.Comm = self.mesh.comm
        self.energy_factor = self.kin.energy_factor(scene.geometry)  # what one model's integral is of the film
        self.time = 0.0  # s: a dynamic run's clock (solvers.timestepper)

        # Spaces and unknowns.
        self.V = _compat.vector_space(self.mesh, "Lagrange", disc.degree)
        self.u = dolfinx.fem.Function(self.V, name="displacement")
        self.u_base = dolfinx.fem.Function(self.V, name="mixed_newton_base")
        self.thickness = self.kin.thickness(scene.geometry.thickness)  # h(x, y) as the mesh has it
        self.nodes = FilmNodes(self.V, self.u, self.kin, self.thickness)
        self.kin.reference_state(self.u)

        # Per-cell fields and the temperature that sets them.
        self.cells = CellData(scene, film, self.kin)
        self.material = MaterialFields(scene, self.mesh, self.cells)
        self.thermal = ThermalState(scene, self.cells, self.material, self.nodes)

        # Constitutive model and forms.
        self.law = self.kin.pulled_back(ConstitutiveModel(self.material, across=self.kin.across), self.mesh)
        # A section of varying width: every integral weighted by w(x) / width (fem.forms.WeightedMeasure).
        self.width_weight = self.kin.weight(self.mesh) if hasattr(self.kin, "weight") else None
        self.dx = WeightedMeasure.of(ufl.Measure("dx", domain=self.mesh,
                                                 metadata={"quadrature_degree": disc.quadrature_degree}),
                                     self.width_weight)
        v, du = ufl.TestFunction(self.V), ufl.TrialFunction(self.V)
        self.forms = elastic_forms(self.law, self.kin, self.u, self.u_base, v, du, self.dx, self.energy_factor)

        # The optional physics the scene asks for, then the supports.
        lobatto = scene.contact is not None and scene.contact.points == "lobatto"
        ds = WeightedMeasure.of(surface_measure(self.mesh, self.kin, disc.quadrature_degree, lobatto=lobatto),
                                self.width_weight)
        self.add_optional_terms(v, du, dynamic_contact, dx=self.dx, ds=ds, energy_factor=self.energy_factor,
                                density=self.material.density, stress=self.law.completed_stress,
                                grad=lambda w: displacement_gradient(self.kin, w))
        self.bcs = supports(scene, self.V, self.kin)
        self.quantities = FilmQuantities(self)
