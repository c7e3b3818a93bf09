"""A ring's models, its x–z section and its 3D film: the mesh is the closed ring, the stress-free state the flat
strip.

The mesh (``fem.mesh``) lies round the ring, and its displacement u is measured from there. The strip's own
coordinates (s, z), and y in 3D, are a field on that mesh, ``flat`` (discontinuous Q1, so s can jump from L to 0
at the joint), and its gradient J = ∂(s, [y,] z)/∂X is the inverse of the closing map's gradient G. The film's
Green–Lagrange strain from its flat state is then

    E_flat = ½ (Gᵀ Fᵀ F G − I) = Gᵀ E G + E_close,  E_close = ½ (GᵀG − I),

with F = I + ∂u/∂X and E the strain from the ring. It is exact, whatever the closing's size: the closed ring
carries the bending stress of its closing, as the real wheel does, with no eigen-curvature fitted to it. The
constitutive law is the flat strip's (its director, plies and eigenstrain in the strip's frame), pulled back to
the ring by ``ClosedRingLaw``, and every integral is over the flat strip's volume, dV_flat = det J dA (the
measure's weight), so mass, weight and energies are the strip's own. The forms of ``fem.forms`` and the terms
are unchanged: they see a law and a measure.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import ufl

from ..plan.ring import RingMap
from .kinematics import Section, Solid


class ClosedRing:
    """What a ring's two models share: the map between the flat strip (reference points (s, y, z)) and the mesh
    round the ring (``plan.ring.RingMap``), the closing bound to a mesh once (``bind``), the law and gradients
    pulled back to it, and the reference state. Mesh coordinates: (X, Z) on the section, (X, Y, Z) in 3D."""

    settles = True  # the closed ring is not in equilibrium until solved: its fibres find their radii

    def _xz(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (x[:, 0], x[:, 1]) if self.gdim == 2 else (x[:, 0], x[:, 2])

    # --- points: flat strip ↔ ring
    def mesh_points(self, points: np.ndarray) -> np.ndarray:
        """Flat reference points (s, y, z) → mesh coordinates round the ring (padded to 3 columns)."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        xz = self.ring.to_ring(p[:, 0], p[:, 2])
        if self.gdim == 2:
            return np.column_stack([xz, np.zeros(len(p))])
        return np.column_stack([xz[:, 0], p[:, 1], xz[:, 1]])

    def reference_points(self, x: np.ndarray) -> np.ndarray:
        """Mesh coordinates → the flat strip's (s, y, z), s in [0, L) (a point at the joint: s = 0)."""
        x = np.asarray(x, dtype=float)
        sz = self.ring.to_strip(*self._xz(x))
        y = np.zeros(len(x)) if self.gdim == 2 else x[:, 1]
        return np.column_stack([sz[:, 0], y, sz[:, 1]])

    def spatial_points(self, x: np.ndarray) -> np.ndarray:
        """Mesh coordinates → where they are in space, (X, Y, Z): the closed ring."""
        x = np.asarray(x, dtype=float)
        return np.column_stack([x[:, 0], np.zeros(len(x)), x[:, 1]]) if self.gdim == 2 else x

    def displaced(self, evaluator, u, reference: np.ndarray) -> np.ndarray:
        """The displacement from the flat strip: the closing's, to the ring, and the model's, from it."""
        ring = self.spatial_points(self.mesh_points(reference))
        return ring - np.asarray(reference, dtype=float) + self.displacements(evaluator(u))

    def thickness(self, thickness):
        """The joint's step as the mesh has it: a ramp over the first cell (``plan.ring.JointThickness``)."""
        return self.ring.thickness(thickness)

    # --- the closing map on a mesh
    def bind(self, mesh) -> dict:
        """J = ∂(s, [y,] z)/∂X as 3×3 (the section's y untouched), G = J⁻¹ and det J on ``mesh``, made once."""
        key = id(mesh)
        if key not in self._bound:
            flat = flat_coordinates(mesh, self)
            grad = ufl.grad(flat)
            if self.gdim == 2:
                J = ufl.as_matrix([[grad[0, 0], 0.0, grad[0, 1]], [0.0, 1.0, 0.0], [grad[1, 0], 0.0, grad[1, 1]]])
                det = grad[0, 0] * grad[1, 1] - grad[0, 1] * grad[1, 0]
                G = ufl.as_matrix([[grad[1, 1] / det, 0.0, -grad[0, 1] / det], [0.0, 1.0, 0.0],
                                   [-grad[1, 0] / det, 0.0, grad[0, 0] / det]])
            else:
                J, det = grad, ufl.det(grad)
                G = ufl.inv(grad)
            self._bound[key] = {"flat": flat, "J": J, "G": G, "det": det}
        return self._bound[key]

    def weight(self, mesh):
        """The flat strip's volume per the ring's, det J: every integral is over the strip as it was made."""
        return self.bind(mesh)["det"]

    def pulled_back(self, law, mesh):
        return ClosedRingLaw(law, self.bind(mesh))

    def material_gradient(self, A, mesh):
        """A gradient over the ring (3×3) as one over the flat strip: A G."""
        return A * self.bind(mesh)["G"]

    def reference_state(self, u) -> None:
        """The mesh's straight-sided cells round the circle: u takes each point to the circle of its height above
        the strip's local mid-thickness, radius R_n + h(s)/2 − z (a taper's mid-thickness then keeps its length
        everywhere), interpolated; the settling solve does the rest. The lowest point sits a little into the plane
        z = 0 (``plan.ring.RingMap.rest_depth``), so that a plate there holds the ring from the first
        iteration."""
        from .. import _compat

        mesh = u.function_space.mesh
        flat = self.bind(mesh)["flat"]
        s, z = flat[0], flat[self.gdim - 1]
        a = (s - self.ring.bottom) / self.ring.neutral_radius
        ring = self.ring
        r = ring.neutral_radius + 0.5 * ring.local_thickness(s) - z
        x = ufl.SpatialCoordinate(mesh)
        X, Z = (x[0], x[1]) if self.gdim == 2 else (x[0], x[2])
        lowest = ring.neutral_radius + 0.5 * float(np.max(ring.local_thickness(np.array([ring.bottom]))))
        centre = lowest - ring.rest_depth(self.contact_degree)
        dx, dz = self.ring.bottom + r * ufl.sin(a) - X, centre - r * ufl.cos(a) - Z
        circle = ufl.as_vector([dx, dz] if self.gdim == 2 else [dx, 0.0, dz])
        _compat.interpolate_expression(u, _compat.compile_expression(circle, u.function_space))

    def rigid_targets(self, width: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The points that hold a free ring's rigid motions, on its outer face: the point on the plate, the one
        across the ring from it, and one a quarter of the width from the first across it."""
        bottom = self.ring.bottom
        top = (bottom + 0.5 * self.ring.length) % self.ring.length
        return (np.array([bottom, 0.0, 0.0]), np.array([top, 0.0, 0.0]), np.array([bottom, 0.25 * width, 0.0]))


@dataclass(frozen=True)
class RingSection(ClosedRing, Section):
    """The section of a ring: mesh coordinates (X, Z) round the ring, its integrals per unit width."""

    ring: RingMap | None = None
    contact_degree: int = 6  # the contact's quadrature degree (where its points are: reference_state)
    _bound: dict = field(default_factory=dict, compare=False, hash=False, repr=False)

    def energy_factor(self, geometry) -> float:
        return geometry.width

    def rigid_constraints(self, bottom, top, across, in_plane_only: bool):
        """Components (x, z) at the point on the plate, x across from it (the rotation); on a plate, which holds
        z, x at both."""
        return [(bottom, (0,)), (top, (0,))] if in_plane_only else [(bottom, (0, 1)), (top, (0,))]


@dataclass(frozen=True)
class RingSolid(ClosedRing, Solid):
    """The 3D ring: mesh coordinates (X, Y, Z), the ring round y, its width along y."""

    ring: RingMap | None = None
    contact_degree: int = 6
    _bound: dict = field(default_factory=dict, compare=False, hash=False, repr=False)

    def rigid_constraints(self, bottom, top, across, in_plane_only: bool):
        """All three at the point on the plate, x and y across the ring from it (the rolling, the tilt about x),
        x at the point beside the first (the turn about z); on a plate, which holds z and the tilt, the rest."""
        if in_plane_only:
            return [(bottom, (0, 1)), (top, (0,)), (across, (0,))]
        return [(bottom, (0, 1, 2)), (top, (0, 1)), (across, (0,))]


def flat_coordinates(mesh, kin: ClosedRing):
    """The flat strip's (s, z), or (s, y, z), as a discontinuous Q1 field on the ring's mesh, each cell on its own
    side of the joint (its midpoint's s)."""
    import dolfinx.fem
    import dolfinx.mesh

    from .. import _compat

    V = _compat.vector_space(mesh, "DG", 1)
    flat = dolfinx.fem.Function(V, name="flat_strip")
    x = V.tabulate_dof_coordinates()
    tdim = mesh.topology.dim
    imap = mesh.topology.index_map(tdim)
    count = imap.size_local + imap.num_ghosts
    middles = dolfinx.mesh.compute_midpoints(mesh, tdim, np.arange(count, dtype=np.int32))
    near = kin.ring.to_strip(*kin._xz(middles))[:, 0]
    values = flat.x.array.reshape(-1, kin.gdim)
    for cell in range(count):
        dofs = V.dofmap.cell_dofs(cell)
        sz = kin.ring.to_strip(*kin._xz(x[dofs]), near_s=near[cell])
        values[dofs] = sz if kin.gdim == 2 else np.column_stack([sz[:, 0], x[dofs, 1], sz[:, 1]])
    return flat


class ClosedRingLaw:
    """The flat strip's constitutive law (``fem.constitutive.ConstitutiveModel``) seen from the ring: a strain e on
    the ring is Gᵀ e G on the strip, a stress S on the strip G S Gᵀ on the ring, so that S : δE is the strip's own
    (and ½ S : e its energy). The closing's strain E_close enters with the eigenstrain."""

    rates_written_out = False  # the flat law's ∂S/∂T, pulled back: UFL's derivative along the rates

    def __init__(self, law, bound: dict):
        self.flat_law, self.J, self.G = law, bound["J"], bound["G"]
        G = self.G
        self.closing = 0.5 * (G.T * G - ufl.Identity(3))
        self.fields, self.N, self.across = law.fields, law.N, law.across
        self.coefficients, self.rates = law.coefficients, law.rates
        self.eigenstrain = self._to_ring(law.eigenstrain - self.closing)
        self.eigenstrain_stress = self._to_ring(law.eigenstrain_stress - self.closing)
        self.eigenstrain_rate = self._to_ring(law.eigenstrain_rate)

    def _to_ring(self, e):
        return self.J.T * e * self.J

    def _to_strip(self, e):
        return self.G.T * e * self.G

    def complete(self, e):
        return self._to_ring(self.flat_law.complete(self._to_strip(e)))

    def stress(self, e):
        return self.G * self.flat_law.stress(self._to_strip(e)) * self.G.T

    def completed_stress(self, e):
        return self.stress(self.complete(e))
