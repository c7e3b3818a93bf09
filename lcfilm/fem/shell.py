"""A Kirchhoff–Love shell of the film, in pure UFL: its kinematics, its stack energy and its forms.

The shell's reference surface is the film's bottom face, the plane z = 0 of a flat 2D mesh (a tapered film
has no flat mid-surface; the bottom face is the one that meets a plate). The unknown is that face's
displacement u (3 components on the 2D mesh), so φ = X + u is the deformed face, a_α = ∂φ/∂X_α its
tangents and n = a₁ × a₂ / |a₁ × a₂| its normal. A point at height z above it goes to φ + z n, whose
in-plane Green–Lagrange strain is ε − z b to first order in z, with

    ε_αβ = ½ (a_α · a_β − δ_αβ),   b_αβ = n · ∂²φ/∂X_α∂X_β,

exact for any rotation (the film's strain is small, its rotation is not). Through the thickness the film is
the laminate of ``plan.laminate`` (plane stress in each ply, the plies' stiffness and eigenstrain integrated
from the bottom face), so its energy per area is quadratic in (ε, b):

    W = ½ εᵀ A ε − εᵀ B b + ½ bᵀ D b − εᵀ N* + bᵀ M*      (Voigt: xx, yy, 2 xy).

The displacement is continuous (Lagrange) but its slope is not: the bending term is completed by a
symmetric interior penalty on the jump of the slope across each interior facet (C⁰ interior penalty, as
Engel et al. 2002 for plates, here on the exact normals), and a clamped edge holds its slope by the same
terms (Nitsche). The energy is the functional; residual and Jacobian are its derivatives, the Jacobian
with the mixed-integration-point stress of ``fem.forms`` (the stress resultants the last iterate's
linearised strains predict), which keeps Newton's large-rotation steps from predicting spurious membrane
forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import dolfinx.fem
import dolfinx.mesh
import numpy as np
import ufl
from ufl.algorithms import expand_derivatives

from .. import _compat
from ..plan.laminate import areal_density, stack_stiffness
from .kinematics import PointDisplacements, Solid, principal_curvatures

# Interior-penalty factor on D over (cell area / facet length), i.e. 20 D over the cell's height normal to the
# facet; resolved degrees 2 and 3 (docs/notes/shell.md). D is about the bottom face: for a homogeneous film 4
# times its bending stiffness about the mid-plane, so the penalty is that much firmer than the usual one.
PENALTY = 10.0


@dataclass(frozen=True)
class Stack:
    """The laminate's stiffness and eigenstrain resultants about the bottom face, as UFL operands (constants or
    fields): A, B, D 3×3 (Voigt xx, yy, 2xy), N*, M* 3-vectors, ``bending`` the scale of D the penalty takes (a
    scalar), and W* = ½ ∫ ε*ᵀ Q ε* dz (a scalar: the energy's constant, so that it is the stored energy)."""

    A: ufl.core.expr.Expr
    B: ufl.core.expr.Expr
    D: ufl.core.expr.Expr
    N_star: ufl.core.expr.Expr
    M_star: ufl.core.expr.Expr
    bending: ufl.core.expr.Expr
    W_star: ufl.core.expr.Expr


def voigt(t):
    """(t_xx, t_yy, 2 t_xy) of a symmetric 2×2 tensor: the engineering shear."""
    return ufl.as_vector([t[0, 0], t[1, 1], 2.0 * t[0, 1]])


def tensor(v):
    """The symmetric 2×2 tensor of a stress-like Voigt vector (v_xx, v_yy, v_xy)."""
    return ufl.as_matrix([[v[0], v[2]], [v[2], v[1]]])


def unit_normal(F):
    """n = a₁ × a₂ / |a₁ × a₂| of a 3×2 tangent matrix F."""
    c = ufl.cross(F[:, 0], F[:, 1])
    return c / ufl.sqrt(ufl.dot(c, c))


def tangents(X, u):
    """F = ∂φ/∂X (3×2) of the deformed face φ = X + u, X the 2D mesh's coordinates."""
    return ufl.grad(ufl.as_vector([X[0], X[1], 0.0]) + u)


def surface_strains(X, u):
    """Membrane strain ε and bending strain b (Voigt) of the displacement u."""
    F = tangents(X, u)
    n = unit_normal(F)
    G = ufl.grad(F)
    b = ufl.as_matrix([[ufl.dot(n, G[:, i, j]) for j in range(2)] for i in range(2)])
    return voigt(0.5 * (F.T * F - ufl.Identity(2))), voigt(b)


def linearised_surface_strains(X, u_base, w):
    """ε and b at u_base plus their first variation along w: what the mixed Newton's stress is of."""
    F = tangents(X, u_base)
    G = ufl.grad(F)
    dF = ufl.grad(w)
    dG = ufl.grad(dF)
    c = ufl.cross(F[:, 0], F[:, 1])
    size = ufl.sqrt(ufl.dot(c, c))
    n = c / size
    dc = ufl.cross(dF[:, 0], F[:, 1]) + ufl.cross(F[:, 0], dF[:, 1])
    dn = (dc - ufl.dot(n, dc) * n) / size
    e = 0.5 * (F.T * F - ufl.Identity(2)) + ufl.sym(F.T * dF)
    b = ufl.as_matrix([[ufl.dot(n, G[:, i, j]) + ufl.dot(dn, G[:, i, j]) + ufl.dot(n, dG[:, i, j])
                        for j in range(2)] for i in range(2)])
    return voigt(e), voigt(b)


def resultants(stack: Stack, e, b):
    """Membrane force N = ∂W/∂ε and moment M = ∂W/∂b (Voigt, per length) at strains (ε, b)."""
    return stack.A * e - stack.B * b - stack.N_star, -stack.B.T * e + stack.D * b + stack.M_star


def energy_density(stack: Stack, e, b):
    """W(ε, b) per reference area."""
    return (0.5 * ufl.dot(e, stack.A * e) - ufl.dot(e, stack.B * b) + 0.5 * ufl.dot(b, stack.D * b)
            - ufl.dot(e, stack.N_star) + ufl.dot(b, stack.M_star) + stack.W_star)


def slope_jump(F, normal):
    """The jump across an interior facet of the slope normal to it: (∂φ/∂ν⁺ − ∂φ/∂ν⁻) · n̄, n̄ the mean of the
    two sides' normals (the facet's rotation jump: zero for a C¹ surface)."""
    mean = unit_normal(F("+")) + unit_normal(F("-"))
    mean = mean / ufl.sqrt(ufl.dot(mean, mean))
    return ufl.dot(F("+") * normal("+") - F("-") * normal("+"), mean)


@dataclass
class ShellForms:
    """The shell's energy functional and its residual and (mixed-Newton) Jacobian."""

    energy: ufl.Form
    residual: ufl.Form
    jacobian: ufl.Form


def shell_forms(stack: Stack, mesh, u, u_base, v, du, quadrature_degree: int, clamped: ufl.Measure | None = None,
                placeholders: tuple | None = None) -> ShellForms:
    """The shell's energy, residual and Jacobian (u, u_base: Functions; v, du: test and trial functions).

    ``clamped``: a ds measure over the clamped edges (their slope held flat, n = e_z), or None.
    ``placeholders``: two 3-vector Functions (any space) standing for the resultants while the geometric
    stiffness is derived; they are replaced by the mixed stress's correction and never assembled. Without
    them the Jacobian is the consistent one. The mixed stress enters the cells' integrals; the facets' penalty
    terms keep their consistent Jacobian."""
    X = ufl.SpatialCoordinate(mesh)
    metadata = {"quadrature_degree": quadrature_degree}
    dx = ufl.Measure("dx", domain=mesh, metadata=metadata)
    dS = ufl.Measure("dS", domain=mesh, metadata=metadata)
    e, b = surface_strains(X, u)
    N, M = resultants(stack, e, b)
    F = tangents(X, u)
    normal = ufl.FacetNormal(mesh)
    # The penalty scales with D over (area / facet length), half the cell's height normal to the facet: on a
    # stretched cell the cell diameter would under-penalise its long facets.
    height = ufl.CellVolume(mesh) / ufl.FacetArea(mesh)
    jump = slope_jump(F, normal)
    moment = 0.5 * (ufl.dot(normal("+"), tensor(M)("+") * normal("+"))
                    + ufl.dot(normal("+"), tensor(M)("-") * normal("+")))
    penalty = PENALTY * 0.5 * (stack.bending("+") + stack.bending("-")) / (0.5 * (height("+") + height("-")))
    energy = energy_density(stack, e, b) * dx + (-moment * jump + 0.5 * penalty * jump**2) * dS
    if clamped is not None:
        edge_jump = ufl.dot(F * normal, ufl.as_vector([0.0, 0.0, 1.0]))
        edge_moment = ufl.dot(normal, tensor(M) * normal)
        energy += (-edge_moment * edge_jump + 0.5 * PENALTY * stack.bending / height * edge_jump**2) * clamped
    residual = ufl.derivative(energy, u, v)
    jacobian = ufl.derivative(residual, u, du)
    if placeholders is not None:
        # J = J(u) + G(N_mixed − N(u), M_mixed − M(u)), G the geometric stiffness of given resultants: the
        # mixed Newton of fem.forms, on the shell's resultants.
        N_c, M_c = placeholders
        geometric = expand_derivatives(ufl.derivative(ufl.derivative(
            (ufl.dot(N_c, e) + ufl.dot(M_c, b)) * dx, u, v), u, du))
        N_mixed, M_mixed = resultants(stack, *linearised_surface_strains(X, u_base, u - u_base))
        jacobian = jacobian + ufl.replace(geometric, {N_c: N_mixed - N, M_c: M_mixed - M})
    return ShellForms(energy=energy, residual=residual, jacobian=jacobian)


def membrane_energy_momentum(stack: Stack, X, w, u_n, v, alpha_f: float, dx: ufl.Measure) -> ufl.Form:
    """The shell's energy-momentum correction to a time step's elastic residual (``fem.terms.inertia``): the
    membrane force taken at the step's averaged strain (1 − αf) ε_{n+1} + αf ε_n, which is ε(w) + ½ αf (1 − αf)
    ΔFᵀΔF for the quadratic ε (ΔF the step's change of the face's tangents, w the mid-point displacement), so
    the stiff membrane modes exchange no energy through the step's nonlinearity; the bending strain is left at
    w (its modes are slow and resolved). The residual's extra piece is N(c)·δε − (Bᵀc)·δb at c the correction."""
    delta = ufl.grad(w - u_n)  # (1 − αf) ΔF
    correction = voigt(0.5 * alpha_f / (1.0 - alpha_f) * delta.T * delta)
    e, b = surface_strains(X, w)
    return (ufl.dot(stack.A * correction, ufl.derivative(e, w, v))
            - ufl.dot(stack.B.T * correction, ufl.derivative(b, w, v))) * dx


def surface_curvatures(X, u):
    """(κ, H, K) of the deformed face (``kinematics.principal_curvatures``; positive towards +z)."""
    F = tangents(X, u)
    n = unit_normal(F)
    G = ufl.grad(F)
    b = [[ufl.dot(n, G[:, i, j]) for j in range(2)] for i in range(2)]
    g = [[ufl.dot(F[:, i], F[:, j]) for j in range(2)] for i in range(2)]
    return principal_curvatures(g, b)


class FibreField:
    """The displacement u and the fibre's turn n − e_z of the shell's face, as one 6-component field (DG of the
    displacement's degree) that point evaluation reads: a point at height z above the face moves by
    u + z (n − e_z) (the Kirchhoff fibre stays normal and keeps its length: the strain is small)."""

    def __init__(self, u, degree: int):
        self.u = u
        mesh = u.function_space.mesh
        self.field = dolfinx.fem.Function(_compat.vector_space(mesh, "DG", degree, dim=6), name="fibre")
        n = unit_normal(tangents(ufl.SpatialCoordinate(mesh), u))
        self.expression = _compat.compile_expression(
            ufl.as_vector([u[0], u[1], u[2], n[0], n[1], n[2] - 1.0]), self.field.function_space)

    def update(self):
        _compat.interpolate_expression(self.field, self.expression)
        return self.field


@dataclass(frozen=True)
class ShellKinematics(PointDisplacements):
    """The shell's kinematics as the run's observers read it: the 2D mesh is the film's bottom face (mesh
    coordinates (x, y)), its displacement has 3 components, and a reference point (x, y, z) moves with the
    fibre through (x, y) (``FibreField``): markers and the centerline at mid-thickness, as in 3D."""

    fibre: FibreField
    name: str = "shell"
    gdim: int = 3  # displacement components
    mirror: bool = False

    def rigid_constraints(self, bottom, along_x, across, in_plane_only: bool):
        return Solid().rigid_constraints(bottom, along_x, across, in_plane_only)

    def vector(self, w):
        """A displacement (3 components) as it is; the mesh's coordinates (x, y) as the point (x, y, 0)."""
        return w if w.ufl_shape == (3,) else ufl.as_vector([w[0], w[1], 0.0])

    def mesh_points(self, points: np.ndarray) -> np.ndarray:
        """Reference points (x, y, z) → mesh coordinates (x, y, 0); mesh coordinates → points of the bottom face."""
        p = np.asarray(points, dtype=float)
        return np.column_stack([p[:, 0], p[:, 1], np.zeros(len(p))])

    reference_points = mesh_points  # the face is the plane z = 0 of the mesh: one map serves both ways

    def displacements(self, values: np.ndarray) -> np.ndarray:
        return np.asarray(values, dtype=float)[:, :3]

    def displaced(self, evaluator, u, reference: np.ndarray) -> np.ndarray:
        if u is not self.fibre.u:  # the fibre is the problem's displacement's: no other can be read through it
            raise ValueError("the shell's points move with its own displacement field only")
        values = evaluator(self.fibre.update())
        return values[:, :3] + reference[:, 2:3] * values[:, 3:]


class StackFields:
    """The scene's stack (``plan.laminate.stack_stiffness``) as fields on the shell's 2D mesh, refreshed at a
    temperature (one number, or one per local cell: a temperature field): the director of each cell's midpoint
    (a DG0 field, per ply, as in 3D) with the thickness at the nodes of a DG field of ``degree``, and the film's
    mass per area ∫ ρ dz (``density``) on the same nodes. A ply's A, D, B, N* and M* go as h, h³, h², h and h²
    at a fixed director, so degree 3 holds a linear taper exactly; a cell-constant thickness would not (a
    hundredfold taper's log spiral came out 13 % short on 16 cells)."""

    RATE_STEP = 1e-4  # K: the central difference of the stack's temperature rates (the solid models' step)

    def __init__(self, scene, mesh, degree: int = 3):
        self.scene = scene
        tdim = mesh.topology.dim
        imap = mesh.topology.index_map(tdim)
        count = imap.size_local + imap.num_ghosts
        self.midpoints = dolfinx.mesh.compute_midpoints(mesh, tdim, np.arange(count, dtype=np.int32))[:, :2]
        matrices = _compat.tensor_space(mesh, "DG", degree, (3, 3))
        vectors = _compat.vector_space(mesh, "DG", degree, dim=3)
        scalars = _compat.scalar_space(mesh, "DG", degree)
        self.functions = {name: dolfinx.fem.Function(matrices, name=f"stack_{name}") for name in ("A", "B", "D")}
        self.functions.update({name: dolfinx.fem.Function(vectors, name=f"stack_{name}")
                               for name in ("N_star", "M_star")})
        self.functions.update({name: dolfinx.fem.Function(scalars, name=f"stack_{name}")
                               for name in ("bending", "W_star")})
        # The spaces share one element, each cell's nodes in the same order: each space's (cell, node) dofs.
        blocks = [np.array([space.dofmap.cell_dofs(c) for c in range(count)], dtype=np.int32).ravel()
                  for space in (matrices, vectors, scalars)]
        self._dofs = {"A": blocks[0], "B": blocks[0], "D": blocks[0], "N_star": blocks[1], "M_star": blocks[1],
                      "bending": blocks[2], "W_star": blocks[2]}
        nodes = scalars.tabulate_dof_coordinates()[blocks[2], :2]
        # The director is each cell's midpoint's; the thickness each node's.
        self.nodes_per_cell = len(blocks[2]) // max(count, 1)
        self.director_points = np.repeat(self.midpoints, self.nodes_per_cell, axis=0)
        self.node_thickness = scene.geometry.thickness.evaluate(nodes[:, 0], nodes[:, 1])
        self.stack = Stack(**self.functions)
        self.density = dolfinx.fem.Function(scalars, name="areal_density")  # tonne/mm²
        self.density.x.array[blocks[2]] = areal_density(scene, self.node_thickness)
        self.density.x.scatter_forward()
        # Their temperature rates, for ∂R/∂T (arc-length continuation): filled once asked for (``with_rates``).
        self.rates = {name: dolfinx.fem.Function(f.function_space, name=f"{f.name}_rate")
                      for name, f in self.functions.items()}
        self.with_rates = False
        self.temperature = None

    def _values(self, temperature) -> dict[str, np.ndarray]:
        per_node = temperature if np.ndim(temperature) == 0 else np.repeat(temperature, self.nodes_per_cell)
        A, B, D, N_star, M_star, W_star = stack_stiffness(self.scene, self.director_points, per_node,
                                                          h=self.node_thickness, with_energy=True)
        return {"A": A, "B": B, "D": D, "N_star": N_star, "M_star": M_star, "bending": 0.5 * (D[:, 0, 0] + D[:, 1, 1]),
                "W_star": W_star}

    def _fill(self, functions: dict, values: dict) -> None:
        for name, per_node in values.items():
            function = functions[name]
            dofs = self._dofs[name]
            width = int(np.prod(function.ufl_shape))
            function.x.array.reshape(-1, width)[dofs] = per_node.reshape(len(dofs), width)
            function.x.scatter_forward()

    def set_temperature(self, temperature) -> None:
        """The stack at a temperature: a number, or one per local cell (owned, then ghosts)."""
        self._fill(self.functions, self._values(temperature))
        if self.with_rates:
            step = self.RATE_STEP
            above, below = self._values(temperature + step), self._values(temperature - step)
            self._fill(self.rates, {name: (above[name] - below[name]) / (2 * step) for name in above})
        self.temperature = temperature if np.ndim(temperature) == 0 else np.array(temperature, dtype=float)

    def temperature_derivative(self, residual: ufl.Form) -> ufl.Form:
        """∂R/∂T at fixed u: the residual's derivative along the stack's temperature rates (filled from now on)."""
        self.with_rates = True
        if self.temperature is not None:
            self.set_temperature(self.temperature)
        return sum(ufl.derivative(residual, self.functions[name], self.rates[name]) for name in self.functions
                   if name != "W_star")  # a constant of the energy: not in the residual

