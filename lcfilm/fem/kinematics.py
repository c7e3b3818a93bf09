"""Large-rotation kinematics in pure UFL, for the 3D film, its mirror half and its x–z section.

Every measure is written on the 3×3 displacement gradient H = ∂u/∂X, so the
models share one set of formulas. A model's kinematics is an object the problem
is given: it turns the mesh's displacement (3 components on a 3D mesh, 2 on the
section's x–z mesh) into a 3-vector and its gradient into the 3×3 H (the
section's ∂/∂Y column is zero: nothing varies across the width), and it says
what the model is of the whole film (``energy_factor``), whether its strain is
completed by plane stress, whether it has a mirror plane, and which point
constraints remove its rigid motions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ufl

# Point constraints: (where, displacement components held there) — see ``rigid_constraints``.
Constraints = list[tuple[np.ndarray, tuple[int, ...]]]


class PointDisplacements:
    """How a model's displacement reads at reference points: its values there (``fem.shell`` adds the
    fibre's turn at each point's height, ``fem.ring`` the closing's displacement). A model whose mesh is not
    the flat film (the ring's) also says where its mesh lies in space, and pulls the flat film's law and
    gradients back to its mesh; here the mesh is the flat film."""

    settles = False  # whether the model's reference state needs an equilibrium solve before the programme

    def reference_state(self, u) -> None:
        """Set u to the model's reference state: the flat film, zero (it is a Function's start)."""

    def thickness(self, thickness):
        """The film's thickness h(x, y) as the model meshes it: the scene's."""
        return thickness

    def displaced(self, evaluator, u, reference: np.ndarray) -> np.ndarray:
        """The displacement (n, 3) of the reference points (n, 3) that ``evaluator`` holds."""
        return self.displacements(evaluator(u))

    def spatial_points(self, x: np.ndarray) -> np.ndarray:
        """Mesh coordinates → where they are in space before the model's displacement."""
        return self.reference_points(x)

    def pulled_back(self, law, mesh):
        """The constitutive law as the mesh sees it."""
        return law

    def material_gradient(self, A, mesh):
        """A gradient over the mesh as one over the flat film."""
        return A


@dataclass(frozen=True)
class Solid(PointDisplacements):
    """The 3D film: mesh coordinates (X, Y, Z), displacement (u_x, u_y, u_z). ``mirror``: the half model,
    y ≥ 0 of a film mirror-symmetric about y = 0, whose mirror plane holds u_y = 0."""

    name: str = "3d"
    gdim: int = 3
    mirror: bool = False
    across: str | None = None  # every strain component comes from the displacement

    def energy_factor(self, geometry) -> float:
        """What one model's integral is of the whole film: the half is one of two mirror images."""
        return 2.0 if self.mirror else 1.0

    def rigid_constraints(self, bottom, along_x, across, in_plane_only: bool) -> Constraints:
        """Statically determinate point constraints: 3-2-1 on the film; on the half, whose mirror plane holds
        y, translations in x and z and the rotation about y. ``in_plane_only`` (a film on a plate, which
        holds it out of plane): the in-plane translations and the rotation about z."""
        if self.mirror:
            return [(bottom, (0,))] if in_plane_only else [(bottom, (0, 2)), (along_x, (2,))]
        if in_plane_only:
            return [(bottom, (0, 1)), (along_x, (1,))]
        return [(bottom, (0, 1, 2)), (along_x, (1, 2)), (across, (2,))]

    def vector(self, w):
        return w

    def grad(self, w):
        return ufl.grad(w)

    def mesh_points(self, points: np.ndarray) -> np.ndarray:
        """Reference points (x, y, z) → mesh coordinates (padded to 3 columns, as dolfinx wants)."""
        return np.asarray(points, dtype=float)

    def reference_points(self, x: np.ndarray) -> np.ndarray:
        """Mesh coordinates (n, 3) → reference points (x, y, z)."""
        return np.asarray(x, dtype=float)

    def displacements(self, values: np.ndarray) -> np.ndarray:
        """Displacement values (n, gdim) → (n, 3)."""
        return np.asarray(values, dtype=float)


@dataclass(frozen=True)
class Section(PointDisplacements):
    """The film's x–z section: mesh coordinates (X, Z), displacement (u_x, u_z); u_y = 0 at y = 0.

    ``across``: the strain across the width, "plane stress" (a narrow strip: S_yy = 0 fixes it) or "plane
    strain" (a wide one: its cut stays straight, the elastic strain across it is zero; ``plan.section``).
    ``strip``: the film's width w(x) (``plan.section.SectionStrip``); None for a uniform width, the scene's."""

    name: str = "section"
    gdim: int = 2
    mirror: bool = False
    across: str = "plane stress"
    strip: object = None

    def energy_factor(self, geometry) -> float:
        """The section's integrals are per unit width, weighted by w(x) / width (``weight``) where it varies."""
        return self.strip.width if self.strip is not None else geometry.width

    def weight(self, mesh):
        """w(x) / width, discontinuous bilinear per cell (exact: the mesh has the outline's vertices among its
        nodes, so w is linear in each cell), or None where the width is uniform."""
        if self.strip is None or self.strip.uniform:
            return None
        import dolfinx.fem

        from .. import _compat

        Q = _compat.scalar_space(mesh, "DG", 1)
        weight = dolfinx.fem.Function(Q, name="section_width")
        x = Q.tabulate_dof_coordinates()[:, 0]
        tdim = mesh.topology.dim
        count = mesh.topology.index_map(tdim).size_local + mesh.topology.index_map(tdim).num_ghosts
        for cell in range(count):  # each cell's nodes nudged inside it: a jump of w (a vertical edge) is taken
            dofs = Q.dofmap.cell_dofs(cell)  # from the cell's own side
            centre = x[dofs].mean()
            weight.x.array[dofs] = self.strip.chord(x[dofs] + 1e-9 * (centre - x[dofs])) / self.strip.width
        return weight

    def rigid_constraints(self, bottom, along_x, across, in_plane_only: bool) -> Constraints:
        """Components (x, z): both at one point and z at another; on a plate, x alone."""
        return [(bottom, (0,))] if in_plane_only else [(bottom, (0, 1)), (along_x, (1,))]

    def vector(self, w):
        return ufl.as_vector([w[0], 0.0, w[1]]) if ufl.shape(w) == (2,) else w

    def grad(self, w):
        """Gradient of a 3-vector expression over (X, Z), as the 3×3 matrix over (X, Y, Z)."""
        G = ufl.grad(w)
        return ufl.as_matrix([[G[i, 0], 0.0, G[i, 1]] for i in range(ufl.shape(w)[0])])

    def mesh_points(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float)
        return np.column_stack([p[:, 0], p[:, 2], np.zeros(len(p))])

    def reference_points(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.column_stack([x[:, 0], np.zeros(len(x)), x[:, 1]])

    def displacements(self, values: np.ndarray) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        return np.column_stack([v[:, 0], np.zeros(len(v)), v[:, 1]])


KINEMATICS = {"3d": Solid(), "half": Solid(name="half", mirror=True), "section": Section()}


def kinematics(name: str, disc=None, geometry=None):
    """The kinematics of a model kind ("3d", "half" or "section"); the section's as its discretisation
    (``plan.fidelity.Discretisation``) and the outline say, a ring's round the ring (``fem.ring``)."""
    if disc is not None and geometry.shape == "ring":
        from ..plan.ring import RingMap
        from .ring import RingSection, RingSolid

        ring = RingMap.of(geometry, disc.size)
        if name == "section":
            return RingSection(across=disc.section_state or "plane stress", ring=ring,
                               contact_degree=disc.quadrature_degree)
        return RingSolid(ring=ring, contact_degree=disc.quadrature_degree)
    if name != "section" or disc is None:
        return KINEMATICS[name]
    from ..plan.section import section_strip

    across = disc.section_state or "plane stress"
    strip = section_strip(geometry) if geometry.shape != "rectangle" else None
    return Section(across=across, strip=strip)


def displacement_gradient(kin, u):
    """H = ∂u/∂X as a 3×3 matrix."""
    return kin.grad(kin.vector(u))


def deformation_gradient(H):
    return ufl.Identity(3) + H


def green_lagrange(H):
    """E = ½ (FᵀF − I)."""
    F = deformation_gradient(H)
    return 0.5 * (F.T * F - ufl.Identity(3))


def green_lagrange_variation(H, Hv):
    """First variation of E at H in the direction Hv: sym(Fᵀ Hv)."""
    return ufl.sym(deformation_gradient(H).T * Hv)


def green_lagrange_second_variation(Hdu, Hv):
    """Second variation of E: sym(Hduᵀ Hv) (independent of u)."""
    return ufl.sym(Hdu.T * Hv)


def linearised_green_lagrange(H_base, H):
    """E(H_base) + dE(H_base)[H − H_base]: the strain the mixed Newton step predicts."""
    return green_lagrange(H_base) + green_lagrange_variation(H_base, H - H_base)


def lamina_curvatures(kin, u):
    """Principal curvatures of the deformed lamina Z = const through each point (1/mm, spatial).

    The lamina's tangents are a_α = F e_α, its normal n = cof(F) e_z / |cof(F) e_z|; with the second
    fundamental form b_αβ = −∂n/∂X_α · a_β (positive when the lamina curves towards +n, i.e. towards
    +z while it is still flat, the sign of ``turns``) and the metric g_αβ = a_α · a_β, the shape
    operator g⁻¹b has mean curvature H = ½ tr and Gaussian curvature K = det b / det g. Returns
    (κ, H, K) with κ = H ± √(H² − K) the principal curvature of larger magnitude: 1/r_c of a roll.
    """
    mesh = u.function_space.mesh
    F = kin.material_gradient(deformation_gradient(displacement_gradient(kin, u)), mesh)
    cofactor_z = ufl.as_vector([F[1, 0] * F[2, 1] - F[2, 0] * F[1, 1],
                                F[2, 0] * F[0, 1] - F[0, 0] * F[2, 1],
                                F[0, 0] * F[1, 1] - F[1, 0] * F[0, 1]])  # a_1 × a_2
    n = cofactor_z / ufl.sqrt(ufl.dot(cofactor_z, cofactor_z))
    dn = kin.material_gradient(kin.grad(n), mesh)
    a = [ufl.as_vector([F[i, alpha] for i in range(3)]) for alpha in range(2)]
    b = [[-0.5 * (ufl.dot(dn[:, alpha], a[beta]) + ufl.dot(dn[:, beta], a[alpha])) for beta in range(2)]
         for alpha in range(2)]
    g = [[ufl.dot(a[alpha], a[beta]) for beta in range(2)] for alpha in range(2)]
    return principal_curvatures(g, b)


def principal_curvatures(g, b):
    """(κ, H, K) of a surface with metric g and second fundamental form b (2×2, nested lists or UFL): the
    mean curvature H = ½ tr g⁻¹b, the Gaussian K = det b / det g, and κ = H ± √(H² − K), the principal
    curvature of larger magnitude."""
    det_g = g[0][0] * g[1][1] - g[0][1] * g[1][0]
    mean = 0.5 * (g[1][1] * b[0][0] - 2.0 * g[0][1] * b[0][1] + g[0][0] * b[1][1]) / det_g
    gauss = (b[0][0] * b[1][1] - b[0][1] * b[1][0]) / det_g
    side = ufl.conditional(ufl.ge(mean, 0.0), 1.0, -1.0)
    dominant = mean + side * ufl.sqrt(ufl.max_value(mean * mean - gauss, 0.0))
    return dominant, mean, gauss


def rotation_matrix(axis, angle: float):
    """Rodrigues' rotation (numpy), used by invariance tests and rigid-motion checks."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
