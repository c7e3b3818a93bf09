"""The film's variational problem: fields, energy, residual, Jacobian, supports.

The Jacobian is that of a mixed-integration-point Newton (Magisano,
Leonetti & Garcea 2017): the residual is the displacement residual, but the
geometric stiffness uses a stress treated as independent at the quadrature
points, S(E(u_p) + dE(u_p)[u − u_p] − ε*_s). ``u_p`` is the previous
iterate, so the stress follows the *linearised* strain of the last step and
a large rotation step produces no spurious membrane stress. Setting
``u_p = u`` and ε*_s = ε* gives the ordinary consistent Jacobian.
"""

from __future__ import annotations

import functools
import logging

import dolfinx
import dolfinx.fem
import dolfinx.mesh
import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from .. import _compat
from ..plan.director import cell_directors
from ..plan.fidelity import Discretisation
from ..plan.heat_exchange import HeatExchange, LaggedRule
from .kinematics import (
    displacement_gradient,
    green_lagrange,
    green_lagrange_second_variation,
    green_lagrange_variation,
    kinematics,
    lamina_curvatures,
    linearised_green_lagrange,
)
from ..plan.material import eigenstrain, material_values, plane_stress_completion, stress
from .mesh import FilmMesh, ply_index_per_cell
from .terms import Context, build_terms
from .terms.inertia import alpha_parameters
from ..scene import Scene

logger = logging.getLogger(__name__)


MATERIAL_FIELDS = ("lam", "mu_T", "mu_L", "a", "b", "eps_par", "eps_perp")
RATES = tuple(f"{name}_rate" for name in MATERIAL_FIELDS)


class FilmProblem:
    """Fields and forms for one scene on one mesh."""

    def __init__(self, scene: Scene, film: FilmMesh, disc: Discretisation):
        self.scene = scene
        self.film = film
        self.disc = disc
        # The model's kinematics (3D solid, or the strip's x–z section) and what one model's energy is of
        # the whole film: the section is per unit width, the half is one of two mirror images.
        self.kin = kinematics(disc.model)
        self.energy_factor = {"section": scene.geometry.width, "half": 2.0}.get(disc.model, 1.0)
        mesh = film.mesh
        self.mesh = mesh
        self.comm: MPI.Comm = mesh.comm
        tdim = mesh.topology.dim

        self.V = _compat.vector_space(mesh, "Lagrange", disc.degree)
        self.u = dolfinx.fem.Function(self.V, name="displacement")
        self.u_base = dolfinx.fem.Function(self.V, name="mixed_newton_base")

        # Per-cell data: ply index, director tensor, material coefficients and eigenstrains.
        self.ply_index = ply_index_per_cell(film)
        imap = mesh.topology.index_map(tdim)
        num_cells = imap.size_local + imap.num_ghosts
        cells = np.arange(num_cells, dtype=np.int32)
        self.midpoints = self.kin.reference_points(dolfinx.mesh.compute_midpoints(mesh, tdim, cells))
        h = scene.geometry.thickness.evaluate(self.midpoints[:, 0], self.midpoints[:, 1])
        self.zeta = np.clip(self.midpoints[:, 2] / h, 0.0, 1.0)
        self.directors = cell_directors(scene.director, scene.plies, self.ply_index, self.midpoints, self.zeta)

        Q = _compat.scalar_space(mesh, "DG", 0)
        T = _compat.tensor_space(mesh, "DG", 0, (3, 3))
        self.cell_dofs_scalar = _dg0_cell_dofs(Q, num_cells)
        cell_dofs_tensor = _dg0_cell_dofs(T, num_cells)
        self.N = dolfinx.fem.Function(T, name="director_tensor")
        nn = np.einsum("ci,cj->cij", self.directors, self.directors).reshape(num_cells, 9)
        self.N.x.array.reshape(-1, 9)[cell_dofs_tensor] = nn
        self.N.x.scatter_forward()

        names = MATERIAL_FIELDS + ("eps_par_s", "eps_perp_s") + RATES
        self.fields = {name: dolfinx.fem.Function(Q, name=name) for name in names}
        self.ply_id = dolfinx.fem.Function(Q, name="ply")
        self.ply_id.x.array[self.cell_dofs_scalar] = self.ply_index.astype(float)

        self.owned_cells = imap.size_local
        self.temperature_cells = None  # a temperature field: one value per local cell
        self.time = 0.0  # s: a dynamic run's clock (dynamics.TimeStepper)
        # A static solve ramps a temperature field on from the material's reference temperature.
        self.ramp_origin = scene.material.reference_temperature
        self.heat = None  # temperatures that lag (the heat exchange, a hot-plate rule with a lag), per local cell
        # hot-plate: each local cell's distance from the last contact region that was not empty (None before
        # the film has touched): a film that hops off the plate for a step keeps its temperatures.
        self.contact_region: np.ndarray | None = None
        if scene.temperature.kind == "heat-exchange":
            densities = np.array([scene.ply_material(i).density for i in range(len(scene.plies))])[self.ply_index]
            self.heat = HeatExchange(scene.temperature, densities, h)
        elif scene.temperature.kind == "hot-plate" and scene.temperature.lag is not None:
            self.heat = LaggedRule(scene.temperature.lag, np.full(len(self.ply_index), self.ramp_origin))
        self.set_temperature(self.temperature_at(0.0, ramp=0.0 if scene.dynamics is None else 1.0))
        self.set_stress_temperature(self.temperature_state)

        f = self.fields
        C = (f["lam"], f["mu_T"], f["mu_L"], f["a"], f["b"])
        eps_star = eigenstrain(self.N, f["eps_par"], f["eps_perp"])
        eps_star_s = eigenstrain(self.N, f["eps_par_s"], f["eps_perp_s"])

        # The section is a narrow strip's: S_yy = 0 fixes the strain across it (plane stress). The 3D
        # model has every strain component from the displacement.
        if self.kin.name == "section":
            def complete(e):
                return plane_stress_completion(e, self.N, *C)
        else:
            def complete(e):
                return e

        self.dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": disc.quadrature_degree})
        grad = lambda w: displacement_gradient(self.kin, w)  # noqa: E731
        v = ufl.TestFunction(self.V)
        du = ufl.TrialFunction(self.V)
        u = self.u
        H, Hv, Hdu = grad(u), grad(v), grad(du)
        elastic_strain = complete(green_lagrange(H) - eps_star)
        S = stress(elastic_strain, self.N, *C)
        self.energy_form = 0.5 * self.energy_factor * ufl.inner(S, elastic_strain) * self.dx
        self._energy = None  # its compiled form, made on first use
        self._curvatures = None  # DG0 fields and their compiled expressions, made on first use
        self.residual_form = ufl.inner(S, green_lagrange_variation(H, Hv)) * self.dx
        S_mixed = stress(complete(linearised_green_lagrange(grad(self.u_base), H) - eps_star_s), self.N, *C)
        # ∂R/∂T in the current configuration, for arc-length continuation: the residual's derivative
        # along the moduli's and eigenstrains' temperature rates (per ply, from the material's tables)
        # at fixed u. The stress is linear in the moduli and in ε*, so for the solid it is written out;
        # through the section's plane-stress completion UFL takes the derivative.
        if self.kin.name == "section":
            self.temperature_derivative_form = sum(
                ufl.derivative(self.residual_form, f[name], f[f"{name}_rate"]) for name in MATERIAL_FIELDS)
        else:
            C_rate = tuple(f[f"{name}_rate"] for name in ("lam", "mu_T", "mu_L", "a", "b"))
            eps_rate = eigenstrain(self.N, f["eps_par_rate"], f["eps_perp_rate"])
            self.temperature_derivative_form = ufl.inner(
                stress(elastic_strain, self.N, *C_rate) - stress(eps_rate, self.N, *C),
                green_lagrange_variation(H, Hv)) * self.dx
        self.jacobian_form = (
            ufl.inner(stress(complete(green_lagrange_variation(H, Hdu)), self.N, *C), green_lagrange_variation(H, Hv))
            + ufl.inner(S_mixed, green_lagrange_second_variation(Hdu, Hv))
        ) * self.dx
        self._add_terms(v, du, lambda e: stress(complete(e), self.N, *C), grad)
        self.bcs = self._supports()

    def _add_terms(self, v, du, stress_of, grad) -> None:
        """The optional physics the scene asks for (physics/): gravity, contact; their residual and
        Jacobian pieces are added to the elastic ones, their energies and integrals kept for the history."""
        scene = self.scene
        Q = self.ply_id.function_space
        self.density = dolfinx.fem.Function(Q, name="density")
        self.density.x.array[self.cell_dofs_scalar] = np.array(
            [scene.ply_material(i).density for i in range(len(scene.plies))])[self.ply_index]
        self.density.x.scatter_forward()
        # Static loads start off (the flat, unloaded reference is step 0) and are ramped on by the run; a
        # dynamic run has them from its first instant.
        ramped = scene.gravity is not None and scene.dynamics is None
        self.load_factor = dolfinx.fem.Constant(self.mesh, PETSc.ScalarType(0.0 if ramped else 1.0))
        T0 = scene.temperature.start
        stiffness = min(min(scene.ply_material(i).moduli(T0)) for i in range(len(scene.plies)))
        context = Context(scene=scene, kin=self.kin, u=self.u, v=v, du=du, dx=self.dx, ds=self._surface_measure(),
                          energy_factor=self.energy_factor, density=self.density, load_factor=self.load_factor,
                          reference_thickness=scene.geometry.thickness.minimum(), stiffness=stiffness,
                          stress=stress_of, grad=grad)
        if scene.dynamics is not None:
            context.u_previous = dolfinx.fem.Function(self.V, name="displacement_previous")
            context.alpha_f = alpha_parameters(scene.dynamics.rho_infinity)["alpha_f"]
            context.time_step = dolfinx.fem.Constant(self.mesh, PETSc.ScalarType(scene.dynamics.time_step))
        self.terms = build_terms(scene, context)
        self.inertia = None
        for term in self.terms:
            if term.name == "inertia":
                self.inertia = term
                self.static_residual_form = self.residual_form  # without inertia: the initial acceleration
            residual = term.residual()
            jacobian = term.jacobian()
            self.residual_form = self.residual_form + residual
            self.jacobian_form = self.jacobian_form + (jacobian if jacobian is not None
                                                       else ufl.derivative(residual, self.u, du))
        self._term_forms = None  # compiled on first use

    def _surface_measure(self) -> ufl.Measure:
        """ds over the film's own surface: every boundary facet but the half model's mirror plane (the contact's
        measure: on Gauss–Lobatto points, the facets' corners among them, with ``contact.points = "lobatto"``)."""
        metadata = {"quadrature_degree": self.disc.quadrature_degree}
        if self.scene.contact is not None and self.scene.contact.points == "lobatto":
            metadata["quadrature_rule"] = "GLL"
        if self.disc.model != "half":
            return ufl.Measure("ds", domain=self.mesh, metadata=metadata)
        fdim = self.mesh.topology.dim - 1
        self.mesh.topology.create_connectivity(fdim, fdim + 1)
        boundary = dolfinx.mesh.exterior_facet_indices(self.mesh.topology)
        mirror = dolfinx.mesh.locate_entities_boundary(self.mesh, fdim, lambda p: np.abs(p[1]) < 1e-9)
        surface = np.setdiff1d(boundary, mirror).astype(np.int32)
        tags = dolfinx.mesh.meshtags(self.mesh, fdim, surface, np.ones(len(surface), dtype=np.int32))
        return ufl.Measure("ds", domain=self.mesh, subdomain_data=tags, metadata=metadata)(1)

    def weight(self) -> float:
        """|ρ g| integrated over the whole film (N): the force scale of a scene under gravity (0 without)."""
        if self.scene.gravity is None:
            return 0.0
        g = float(np.linalg.norm(self.scene.gravity.g))
        local = dolfinx.fem.assemble_scalar(dolfinx.fem.form(self.density * self.dx))
        return self.energy_factor * g * self.comm.allreduce(local, op=MPI.SUM)

    def term_values(self) -> dict[str, float]:
        """The terms' energies and integrals (gravity_energy, weight, contact_force, contact_area, …)."""
        if self._term_forms is None:
            forms = {}
            for term in self.terms:
                forms.update(term.energies())
                forms.update(term.quantities())
            self._term_forms = {name: dolfinx.fem.form(form) for name, form in forms.items()}
        values = {name: self.comm.allreduce(dolfinx.fem.assemble_scalar(form), op=MPI.SUM)
                  for name, form in self._term_forms.items()}
        if self.scene.contact is not None:
            values["penetration_ratio"] = self.penetration_ratio()
            values["contact_center"] = self._contact_center(values.pop("contact_moment_x"),
                                                            values.pop("contact_moment_y"), values["contact_force"])
        return values

    def _contact_center(self, moment_x: float, moment_y: float, force: float) -> list[float] | None:
        """The centre of pressure (x, y), mm in the reference plane: where on the film the plate's push acts
        (``None`` off the plate). It lies under the centre of mass of a film at rest; a film rocking from
        one end to the other carries it along. The half model's lies on its mirror plane, y = 0."""
        if force <= 0.0:
            return None
        return [moment_x / force, 0.0 if self.disc.model == "half" else moment_y / force]

    def penetration_ratio(self) -> float:
        """The largest penetration of the plate over the displacement's nodes, per local thickness (the at-rest
        bound is 1 %); 0 where nothing penetrates."""
        _, height = self._owned_heights()
        depth = (self.scene.contact.plane - height) / self._owned_thickness
        local = float(depth.max()) if len(depth) else -np.inf
        return max(self.comm.allreduce(local, op=MPI.MAX), 0.0)

    # ------------------------------------------------------------------ temperature
    def _values(self, T) -> np.ndarray:
        """(λ, μT, μL, a, b, ε∥, ε⊥) per local cell at T: one temperature, or one per local cell."""
        plies = len(self.scene.plies)
        if np.ndim(T) == 0:
            table = np.vstack([material_values(self.scene.ply_material(i), T) for i in range(plies)])
            return table[self.ply_index]
        T = np.asarray(T, dtype=float)
        values = np.empty((len(T), len(MATERIAL_FIELDS)))
        for i in range(plies):
            cells = self.ply_index == i
            values[cells] = material_values(self.scene.ply_material(i), T[cells])
        return values

    def _fill(self, per_cell: np.ndarray, names: tuple[str, ...]) -> None:
        for k, name in enumerate(names):
            func = self.fields[name]
            func.x.array[self.cell_dofs_scalar] = per_cell[:, k]
            func.x.scatter_forward()

    def set_temperature(self, T) -> None:
        """Moduli and eigenstrains at temperature T, and their temperature rates: T one number (uniform) or
        one per local cell (a temperature field; ``temperature`` is then its mean over the film)."""
        if np.ndim(T) == 0:
            self.temperature_cells = None
            self.temperature = float(T)
        else:
            self.temperature_cells = np.asarray(T, dtype=float).copy()
            owned = self.temperature_cells[: self.owned_cells]
            self.temperature = self.comm.allreduce(owned.sum(), op=MPI.SUM) / self.comm.allreduce(len(owned),
                                                                                                 op=MPI.SUM)
        self._fill(self._values(T), MATERIAL_FIELDS)
        # Central differences: exact for constant α and inside the linear pieces of a table.
        h = 1e-4
        self._fill((self._values(np.add(T, h)) - self._values(np.subtract(T, h))) / (2 * h), RATES)

    def temperature_at(self, time: float, ramp: float = 1.0):
        """The scene's temperature at a time: a number, or per local cell for a field (``ramp`` of the way
        from the ramp origin to it, for a static solve)."""
        programme = self.scene.temperature
        if not programme.is_field:
            return programme.at(time)
        if self.heat is not None:  # the cells' own state, advanced by the time stepper
            return self.heat.values.copy()
        if programme.kind == "hot-plate":  # from the current state's contact set (no ramp: dynamics only)
            return programme.hot_plate(self._contact_distances(programme.contact_gap), time, self.ramp_origin)
        values = programme.field(self.midpoints, time)
        return self.ramp_origin + ramp * (values - self.ramp_origin)

    @functools.cached_property
    def _node_reference(self) -> np.ndarray:
        """Reference positions (n, 3) of the displacement's nodes on this rank, owned then ghosts."""
        return self.kin.reference_points(self.V.tabulate_dof_coordinates())

    @functools.cached_property
    def _owned_thickness(self) -> np.ndarray:
        """The film's thickness at the owned nodes' reference positions (every step's penetration divides by it)."""
        nodes = self._node_reference[: self.V.dofmap.index_map.size_local]
        return self.scene.geometry.thickness.evaluate(nodes[:, 0], nodes[:, 1])

    def _owned_heights(self) -> tuple[np.ndarray, np.ndarray]:
        """The owned nodes' reference positions and their deformed heights z + u_z (z is the last component)."""
        block = self.kin.gdim
        owned = self.V.dofmap.index_map.size_local
        return self._node_reference[:owned], (self._node_reference[:owned, 2]
                                              + self.u.x.array[: owned * block].reshape(-1, block)[:, -1])

    def cell_gaps(self) -> np.ndarray:
        """Each local cell's gap (mm) between the film's lower face and the plate, in the current state: at
        the cell's in-plane position, the lower of the bottom and top faces' nearest nodes (either face may
        be down), less the plane; 0 where it touches or penetrates. The faces' nodes are gathered from every
        rank (a column of cells may span ranks)."""
        from scipy.spatial import cKDTree

        nodes, height = self._owned_heights()
        thickness = self.scene.geometry.thickness.evaluate(nodes[:, 0], nodes[:, 1])
        lowest = np.full(len(self.midpoints), np.inf)
        for face in (np.abs(nodes[:, 2]) <= 1e-9 * thickness, np.abs(nodes[:, 2] - thickness) <= 1e-9 * thickness):
            xy = np.vstack(self.comm.allgather(nodes[face, :2]))
            z = np.concatenate(self.comm.allgather(height[face]))
            _, nearest = cKDTree(xy).query(self.midpoints[:, :2])
            lowest = np.minimum(lowest, z[nearest])
        return np.maximum(lowest - self.scene.contact.plane, 0.0)

    def advance_heat(self, dt: float, time: float) -> None:
        """The lagging temperatures over a time step ending at ``time``, from the current (converged) state:
        its gaps (the heat exchange) or its contact set (the hot-plate rule with a lag)."""
        programme = self.scene.temperature
        if programme.kind == "hot-plate":
            self.heat.advance(dt, programme.hot_plate(self._contact_distances(programme.contact_gap), time,
                                                      self.ramp_origin))
        else:
            self.heat.advance(dt, self.cell_gaps())

    def _contact_distances(self, gap: float) -> np.ndarray:
        """Each local cell's in-plane reference distance (mm) from the region where the film touches the
        plate (its nodes within ``gap`` of it, or below, in the current state; inf if none does). The region
        is the touching nodes' neighbourhoods: a midpoint whose nearest node touches is at 0, others at their
        distance to the nearest touching node less that to their nearest node (a cell's half-width, about)."""
        from scipy.spatial import cKDTree

        owned, height = self._owned_heights()
        touching = np.vstack(self.comm.allgather(owned[height - self.scene.contact.plane <= gap, :2]))
        if len(touching) == 0:
            # Off the plate: the region where it last touched (measured: with none, the rocking triangle's
            # temperature flipped from 50–72 °C to 33 °C throughout and back as it hopped). Never touched: far.
            return np.full(len(self.midpoints), np.inf) if self.contact_region is None else self.contact_region
        to_region, _ = cKDTree(touching).query(self.midpoints[:, :2])
        to_nearest, _ = cKDTree(self._node_reference[:, :2]).query(self.midpoints[:, :2])
        self.contact_region = np.maximum(to_region - to_nearest, 0.0)
        return self.contact_region

    @property
    def needs_ramp(self) -> bool:
        """A static solve has loads or a temperature field to ramp on."""
        static = self.scene.dynamics is None
        return static and (self.scene.gravity is not None or self.scene.temperature.is_field)

    def apply_ramp(self, share: float) -> None:
        """``share`` of the static loads and of the temperature field."""
        if self.scene.gravity is not None:
            self.load_factor.value = share
        if self.scene.temperature.is_field:
            self.set_temperature(self.temperature_at(0.0, ramp=share))

    @property
    def temperature_state(self):
        """The temperature as set: a number, or the per-cell field."""
        return self.temperature if self.temperature_cells is None else self.temperature_cells

    def temperature_range(self) -> tuple[float, float]:
        """The lowest and highest temperature over the film."""
        if self.temperature_cells is None:
            return self.temperature, self.temperature
        owned = self.temperature_cells[: self.owned_cells]
        low = owned.min() if len(owned) else np.inf
        high = owned.max() if len(owned) else -np.inf
        return self.comm.allreduce(low, op=MPI.MIN), self.comm.allreduce(high, op=MPI.MAX)

    def set_stress_temperature(self, T) -> None:
        """Temperature (a number or per cell) of the eigenstrain in the mixed-Newton stress."""
        self._fill(self._values(T)[:, -2:], ("eps_par_s", "eps_perp_s"))

    # ------------------------------------------------------------------ supports
    def _supports(self) -> list:
        mesh = self.mesh
        clamp = self.scene.supports.clamp
        fdim = mesh.topology.dim - 1
        x = mesh.geometry.x
        bcs = self._symmetry_plane() if self.disc.model == "half" else []
        if clamp in ("x-min", "x-max", "x-both"):
            ends = {"x-min": ("min",), "x-max": ("max",), "x-both": ("min", "max")}[clamp]
            facets = []
            for end in ends:
                local = x[:, 0].min() if end == "min" else -x[:, 0].max()
                xc = self.comm.allreduce(local, op=MPI.MIN) * (1.0 if end == "min" else -1.0)
                tol = 1e-9 * max(1.0, abs(xc)) + 1e-12
                found = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda p, xc=xc, tol=tol:
                                                              np.abs(p[0] - xc) < tol)
                if self.comm.allreduce(len(found), op=MPI.SUM) == 0:
                    raise RuntimeError(f"supports.clamp = {clamp!r}: no boundary facets found at x = {xc}")
                facets.append(found)
            dofs = dolfinx.fem.locate_dofs_topological(self.V, fdim, np.unique(np.concatenate(facets)))
            zero = np.zeros(self.kin.gdim, dtype=PETSc.ScalarType)
            return bcs + [dolfinx.fem.dirichletbc(zero, dofs, self.V)]
        if self.scene.dynamics is not None:
            return bcs  # inertia holds the rigid motions: a point constraint would push the film about
        return bcs + self._rigid_body_constraints(in_plane_only=self.scene.contact is not None)

    def _symmetry_plane(self) -> list:
        """The half model's mirror plane y = 0: no displacement across it."""
        fdim = self.mesh.topology.dim - 1
        facets = dolfinx.mesh.locate_entities_boundary(self.mesh, fdim, lambda p: np.abs(p[1]) < 1e-9)
        sub = self.V.sub(1)
        dofs = dolfinx.fem.locate_dofs_topological(sub, fdim, facets)
        return [dolfinx.fem.dirichletbc(PETSc.ScalarType(0), dofs, sub)]

    def _rigid_body_constraints(self, in_plane_only: bool = False) -> list:
        """Point constraints that are statically determinate, so they remove rigid motion without straining:
        3-2-1 on the 3D film; on the section (x, z) at one point and z at another; on the half, whose
        mirror plane already holds y, translations in x and z and the rotation about y. ``in_plane_only``
        (a film on a plate, which holds it out of plane): the in-plane translations and the rotation about z."""
        coords = self.kin.reference_points(self.V.tabulate_dof_coordinates())
        imap = self.V.dofmap.index_map
        owned = coords[: imap.size_local]
        centre = self.comm.allreduce(owned.sum(axis=0), op=MPI.SUM) / self.comm.allreduce(len(owned), op=MPI.SUM)
        extent = self.scene.geometry.in_plane_extent()
        bottom = np.array([centre[0], 0.0 if self.disc.model == "half" else centre[1], 0.0])
        along_x = bottom + np.array([0.25 * extent, 0.0, 0.0])
        if in_plane_only:
            targets = {"3d": [(bottom, (0, 1)), (along_x, (1,))], "half": [(bottom, (0,))],
                       "section": [(bottom, (0,))]}[self.disc.model]
        elif self.disc.model == "3d":
            targets = [(bottom, (0, 1, 2)), (along_x, (1, 2)), (bottom + np.array([0.0, 0.25 * extent, 0.0]), (2,))]
        elif self.disc.model == "half":
            targets = [(bottom, (0, 2)), (along_x, (2,))]
        else:  # section components (x, z)
            targets = [(bottom, (0, 1)), (along_x, (1,))]
        bcs = []
        block = self.kin.gdim
        for target, components in targets:
            node = self._nearest_node(owned, target)
            for comp in components:
                dofs = np.array([node * block + comp], dtype=np.int32) if node is not None else np.zeros(0, np.int32)
                sub = self.V.sub(comp)
                bcs.append(dolfinx.fem.dirichletbc(PETSc.ScalarType(0), dofs, sub))
        return bcs

    def _nearest_node(self, owned: np.ndarray, target: np.ndarray) -> int | None:
        """This rank's local index (owned or ghost) of the node nearest ``target`` over all ranks; None where
        the rank does not hold it. Every rank that holds a constrained node must mark it: one that ghosts
        it unmarked assembles into its row and column, so the constraint's Jacobian is wrong (measured on
        2 ranks: Newton's first step off the serial one by 0.5 %, and the flat Modes–Warner disk never
        converged)."""
        d = np.linalg.norm(owned - target, axis=1) if len(owned) else np.array([np.inf])
        local = int(np.argmin(d))
        best = self.comm.allreduce((float(d[local]), self.comm.rank), op=MPI.MINLOC)
        imap = self.V.dofmap.index_map
        start = imap.local_range[0]
        node = self.comm.bcast(start + local if best[1] == self.comm.rank else None, root=best[1])
        if start <= node < start + imap.size_local:
            return node - start
        ghost = np.flatnonzero(np.asarray(imap.ghosts) == node)
        return int(imap.size_local + ghost[0]) if len(ghost) else None

    # ------------------------------------------------------------------ quantities
    def energy(self) -> float:
        if self._energy is None:
            self._energy = dolfinx.fem.form(self.energy_form)  # compiled once, assembled every step
        value = dolfinx.fem.assemble_scalar(self._energy)
        return self.comm.allreduce(value, op=MPI.SUM)

    def curvature_fields(self) -> dict:
        """Per-cell curvatures of the deformed film (1/mm, at cell midpoints, positive towards +z):
        ``curvature`` the principal curvature of larger magnitude (1/r_c) and ``gaussian_curvature``."""
        if self._curvatures is None:
            Q = self.ply_id.function_space
            dominant, _, gauss = lamina_curvatures(self.kin, self.u)
            self._curvatures = {name: (dolfinx.fem.Function(Q, name=name), _compat.compile_expression(expr, Q))
                                for name, expr in (("curvature", dominant), ("gaussian_curvature", gauss))}
        for function, expr in self._curvatures.values():
            _compat.interpolate_expression(function, expr)
        return {name: function for name, (function, _) in self._curvatures.items()}

    def num_dofs(self) -> int:
        imap = self.V.dofmap.index_map
        return imap.size_global * self.V.dofmap.index_map_bs


def _dg0_cell_dofs(V, num_cells: int) -> np.ndarray:
    """DG0 dof (block) index of every local cell."""
    dofs = np.array([V.dofmap.cell_dofs(c)[0] for c in range(num_cells)], dtype=np.int32)
    return dofs
