"""A ring's x–z section: the mesh is the closed ring, the stress-free state the flat strip.

The section's mesh (``fem.mesh``) lies round the ring, and its displacement u is measured from there. The
strip's own coordinates (s, z) are a field on that mesh, ``flat`` (discontinuous Q1, so s can jump from L to 0
at the joint), and its gradient J = ∂(s, z)/∂X is the inverse of the closing map's gradient G. The film's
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
from .kinematics import Section


@dataclass(frozen=True)
class RingSection(Section):
    """The section of a ring (``plan.ring.RingMap``): mesh coordinates (X, Z) round the ring, reference points
    the flat strip's (s, y, z). Its closing map is bound to a mesh once (``bind``)."""

    ring: RingMap | None = None
    _bound: dict = field(default_factory=dict, compare=False, hash=False, repr=False)

    settles = True  # the closed ring is not in equilibrium until solved: its fibres find their radii

    def reference_state(self, u) -> None:
        """The mesh's straight-sided cells round the circle: u takes each point to the circle of its flat
        height (a taper's centre of mass aside, the closed ring), interpolated; the settling solve does the
        rest. The lowest point sits 10⁻⁹ h̄ into the plane z = 0, so that a plate there holds the ring from the
        first iteration (a point exactly on it may round off to either side)."""
        from .. import _compat

        flat = self.bind(u.function_space.mesh)["flat"]
        a = (flat[0] - self.ring.bottom) / self.ring.neutral_radius
        r = self.ring.outer_radius - flat[1]
        x = ufl.SpatialCoordinate(u.function_space.mesh)
        centre = self.ring.outer_radius - 1e-9 * self.ring.mean_thickness
        circle = ufl.as_vector([self.ring.bottom + r * ufl.sin(a) - x[0], centre - r * ufl.cos(a) - x[1]])
        _compat.interpolate_expression(u, _compat.compile_expression(circle, u.function_space))

    # --- points: flat strip ↔ ring
    def mesh_points(self, points: np.ndarray) -> np.ndarray:
        """Flat reference points (s, y, z) → mesh coordinates round the ring (padded to 3 columns)."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        xz = self.ring.to_ring(p[:, 0], p[:, 2])
        return np.column_stack([xz, np.zeros(len(p))])

    def reference_points(self, x: np.ndarray) -> np.ndarray:
        """Mesh coordinates → the flat strip's (s, 0, z), s in [0, L) (a point at the joint: s = 0)."""
        x = np.asarray(x, dtype=float)
        sz = self.ring.to_strip(x[:, 0], x[:, 1])
        return np.column_stack([sz[:, 0], np.zeros(len(x)), sz[:, 1]])

    def thickness(self, thickness):
        """The joint's step as the mesh has it: a ramp over the first cell (``plan.ring.JointThickness``)."""
        return self.ring.thickness(thickness)

    def spatial_points(self, x: np.ndarray) -> np.ndarray:
        """Mesh coordinates → where they are in space, (X, 0, Z): the closed ring."""
        x = np.asarray(x, dtype=float)
        return np.column_stack([x[:, 0], np.zeros(len(x)), x[:, 1]])

    def displaced(self, evaluator, u, reference: np.ndarray) -> np.ndarray:
        """The displacement from the flat strip: the closing's, to the ring, and the model's, from it."""
        ring = self.spatial_points(self.mesh_points(reference))
        return ring - np.asarray(reference, dtype=float) + self.displacements(evaluator(u))

    def energy_factor(self, geometry) -> float:
        return geometry.width

    # --- the closing map on a mesh
    def bind(self, mesh) -> dict:
        """J = ∂(s, z)/∂X, G = J⁻¹ (3×3, y untouched) and det J on ``mesh``, made once."""
        key = id(mesh)
        if key not in self._bound:
            flat = flat_coordinates(mesh, self)
            J2 = ufl.grad(flat)
            J = ufl.as_matrix([[J2[0, 0], 0.0, J2[0, 1]], [0.0, 1.0, 0.0], [J2[1, 0], 0.0, J2[1, 1]]])
            det = J2[0, 0] * J2[1, 1] - J2[0, 1] * J2[1, 0]
            G = ufl.as_matrix([[J2[1, 1] / det, 0.0, -J2[0, 1] / det], [0.0, 1.0, 0.0],
                               [-J2[1, 0] / det, 0.0, J2[0, 0] / det]])
            self._bound[key] = {"flat": flat, "J": J, "G": G, "det": det}
        return self._bound[key]

    def weight(self, mesh):
        """The flat strip's area per the ring's, det J: every integral is over the strip as it was made."""
        return self.bind(mesh)["det"]

    def pulled_back(self, law, mesh):
        return ClosedRingLaw(law, self.bind(mesh))

    def material_gradient(self, A, mesh):
        """A gradient over the ring (3×3) as one over the flat strip: A G."""
        return A * self.bind(mesh)["G"]

    def rigid_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """The points that hold a free ring's rigid motions: the point on the plate (x and z) and the one across
        the ring from it (x: the rotation), on the outer face."""
        bottom = self.ring.bottom
        top = (bottom + 0.5 * self.ring.length) % self.ring.length
        return np.array([bottom, 0.0, 0.0]), np.array([top, 0.0, 0.0])

    def rigid_constraints(self, bottom, top, across, in_plane_only: bool):
        """Components (x, z) at the point on the plate, x across from it (the rotation); on a plate, which holds
        z, x at both."""
        return [(bottom, (0,)), (top, (0,))] if in_plane_only else [(bottom, (0, 1)), (top, (0,))]


def flat_coordinates(mesh, kin: RingSection):
    """The flat strip's (s, z) as a discontinuous Q1 field on the ring's mesh, each cell on its own side of the
    joint (its midpoint's s)."""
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
    near = kin.ring.to_strip(middles[:, 0], middles[:, 1])[:, 0]
    values = flat.x.array.reshape(-1, 2)
    for cell in range(count):
        dofs = V.dofmap.cell_dofs(cell)
        values[dofs] = kin.ring.to_strip(x[dofs, 0], x[dofs, 1], near_s=near[cell])
    return flat


class ClosedRingLaw:
    """The flat strip's constitutive law (``fem.constitutive.ConstitutiveModel``) seen from the ring: a strain e on
    the ring is Gᵀ e G on the strip, a stress S on the strip G S Gᵀ on the ring, so that S : δE is the strip's own
    (and ½ S : e its energy). The closing's strain E_close enters with the eigenstrain."""

    def __init__(self, law, bound: dict):
        self.flat_law, self.J, self.G = law, bound["J"], bound["G"]
        G = self.G
        self.closing = 0.5 * (G.T * G - ufl.Identity(3))
        self.fields, self.N, self.across = law.fields, law.N, law.across
        self.coefficients, self.rates = law.coefficients, law.rates
        if law.across is None:
            raise ValueError("a ring's section completes its strain across the width: expected plane stress or "
                             "plane strain")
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
