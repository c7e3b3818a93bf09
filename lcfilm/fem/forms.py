"""The film's variational forms: the elastic energy, residual and Jacobian, ∂R/∂T, and the optional terms
(``terms/``) summed onto them once.

The Jacobian is that of a mixed-integration-point Newton (Magisano,
Leonetti & Garcea 2017): the residual is the displacement residual, but the
geometric stiffness uses a stress treated as independent at the quadrature
points, S(E(u_p) + dE(u_p)[u − u_p] − ε*_s). ``u_p`` is the previous
iterate, so the stress follows the *linearised* strain of the last step and
a large rotation step produces no spurious membrane stress. Setting
``u_p = u`` and ε*_s = ε* gives the ordinary consistent Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

import dolfinx.mesh
import numpy as np
import ufl
from ufl.core.expr import Expr

from .constitutive import ConstitutiveModel, stress
from .fields import MATERIAL_FIELDS
from .kinematics import (
    displacement_gradient,
    green_lagrange,
    green_lagrange_second_variation,
    green_lagrange_variation,
    linearised_green_lagrange,
)
from .mesh import plane_tolerance


@dataclass
class Forms:
    """The problem's UFL forms. ``static_residual`` is the residual without inertia (a dynamic scene's initial
    acceleration balances it); None without inertia."""

    energy: ufl.Form
    residual: ufl.Form
    jacobian: ufl.Form
    temperature_derivative: ufl.Form
    static_residual: ufl.Form | None = None


def elastic_forms(law: ConstitutiveModel, kin, u, u_base, v, du, dx: ufl.Measure, energy_factor: float) -> Forms:
    """Energy, residual, mixed-Newton Jacobian and ∂R/∂T of the film's St Venant–Kirchhoff energy."""
    def grad(w):
        return displacement_gradient(kin, w)

    H, Hv, Hdu = grad(u), grad(v), grad(du)
    elastic_strain = law.complete(green_lagrange(H) - law.eigenstrain)
    S = law.stress(elastic_strain)
    residual = ufl.inner(S, green_lagrange_variation(H, Hv)) * dx
    S_mixed = law.stress(law.complete(linearised_green_lagrange(grad(u_base), H) - law.eigenstrain_stress))
    jacobian = (ufl.inner(law.stress(law.complete(green_lagrange_variation(H, Hdu))), green_lagrange_variation(H, Hv))
                + ufl.inner(S_mixed, green_lagrange_second_variation(Hdu, Hv))) * dx
    return Forms(energy=0.5 * energy_factor * ufl.inner(S, elastic_strain) * dx, residual=residual,
                 jacobian=jacobian, temperature_derivative=_temperature_derivative(law, residual, elastic_strain, H,
                                                                                   Hv, dx))


def _temperature_derivative(law: ConstitutiveModel, residual, elastic_strain, H, Hv, dx) -> ufl.Form:
    """∂R/∂T in the current configuration, for arc-length continuation: the residual's derivative along the
    moduli's and eigenstrains' temperature rates (per ply, from the material's tables) at fixed u. The
    stress is linear in the moduli and in ε*, so without a completion it is written out; through the
    section's completion, or a ring's pull-back (``fem.ring``), UFL takes the derivative."""
    if law.across is not None or not law.rates_written_out:
        fields = law.fields
        return sum(ufl.derivative(residual, fields[name], fields[f"{name}_rate"]) for name in MATERIAL_FIELDS)
    return ufl.inner(stress(elastic_strain, law.N, *law.rates) - law.stress(law.eigenstrain_rate),
                     green_lagrange_variation(H, Hv)) * dx


def add_terms(forms: Forms, terms: list, u, du) -> Forms:
    """The terms' residual and Jacobian pieces added to the elastic ones (a term without a Jacobian of its own
    gets the Gâteaux derivative of its residual); inertia is the last term, so the static residual is the
    sum before it."""
    for term in terms:
        if term.name == "inertia":
            forms.static_residual = forms.residual
        residual = term.residual()
        jacobian = term.jacobian()
        forms.residual = forms.residual + residual
        forms.jacobian = forms.jacobian + (jacobian if jacobian is not None else ufl.derivative(residual, u, du))
    return forms


class WeightedMeasure(ufl.Measure):
    """A measure whose integrals carry a weight: ``f * dx`` is ``(weight f) * dx``. The section of a film of
    varying width integrates with w(x) / width, so every term written on ``dx`` and ``ds`` (the elastic energy,
    gravity, contact, friction, inertia, damping, and what is reported of them) is of the whole film without
    knowing it; ``dx(...)`` keeps the weight."""

    def __init__(self, *args, weight=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.weight = weight

    @classmethod
    def of(cls, measure: ufl.Measure, weight) -> ufl.Measure:
        """``measure`` with ``weight`` (``measure`` itself when the weight is None)."""
        if weight is None:
            return measure
        return cls(measure.integral_type(), domain=measure.ufl_domain(), subdomain_id=measure.subdomain_id(),
                   metadata=measure.metadata(), subdomain_data=measure.subdomain_data(), weight=weight)

    def reconstruct(self, *args, **kwargs):
        return WeightedMeasure.of(super().reconstruct(*args, **kwargs), self.weight)

    def _plain(self) -> ufl.Measure:
        return ufl.Measure(self.integral_type(), domain=self.ufl_domain(), subdomain_id=self.subdomain_id(),
                           metadata=self.metadata(), subdomain_data=self.subdomain_data())

    def __rmul__(self, integrand):
        if isinstance(integrand, (int, float)):
            integrand = ufl.as_ufl(integrand)
        if not isinstance(integrand, Expr):
            return NotImplemented
        # The plain measure integrates (a tuple of subdomains, too): the weight enters once.
        return self._plain().__rmul__(self.weight * integrand)


def surface_measure(mesh, kin, quadrature_degree: int, lobatto: bool) -> ufl.Measure:
    """ds over the film's own surface: every boundary facet but the half model's mirror plane (the contact's
    measure: on Gauss–Lobatto points, the facets' corners among them, with ``lobatto``)."""
    metadata = {"quadrature_degree": quadrature_degree}
    if lobatto:
        metadata["quadrature_rule"] = "GLL"
    if not kin.mirror:
        return ufl.Measure("ds", domain=mesh, metadata=metadata)
    fdim = mesh.topology.dim - 1
    mesh.topology.create_connectivity(fdim, fdim + 1)
    boundary = dolfinx.mesh.exterior_facet_indices(mesh.topology)
    tol = plane_tolerance(mesh)
    mirror = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda p: np.abs(p[1]) < tol)
    surface = np.setdiff1d(boundary, mirror).astype(np.int32)
    tags = dolfinx.mesh.meshtags(mesh, fdim, surface, np.ones(len(surface), dtype=np.int32))
    return ufl.Measure("ds", domain=mesh, subdomain_data=tags, metadata=metadata)(1)
