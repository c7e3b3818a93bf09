"""Optional physics terms: each adds its own residual, Jacobian and energy to the film's problem.

A scene switches a term on by having its section (``[gravity]``, ``[contact]``); a scene without it
never builds it, so its forms hold no zero terms. ``FilmProblem`` sums the elastic forms and the
terms' pieces once; the static and the dynamic problems share the one list (inertia is its last term).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import ufl


@dataclass
class Context:
    """What a term's forms are written on (all UFL, on the problem's mesh)."""

    scene: Any  # lcfilm.scene.Scene
    kin: Any  # kinematics.Solid or kinematics.Section
    u: Any  # displacement Function
    v: Any  # test function
    du: Any  # trial function
    dx: ufl.Measure
    ds: ufl.Measure  # the film's real surface (the half model's mirror plane excluded)
    energy_factor: float  # what one model's integral is of the whole film (section: × width; half: × 2)
    density: Any  # tonne/mm³ per ply, a DG0 Function (the shell: its mass per area, tonne/mm², on its face)
    load_factor: Any  # dolfinx Constant in [0, 1]: loads ramped on in a static solve
    reference_thickness: float  # the thinnest local thickness, mm
    stiffness: float  # the smallest modulus at the start temperature, MPa
    stress: Any = None  # strain ↦ second Piola–Kirchhoff stress of the film's material (linear: SVK)
    grad: Any = None  # field ↦ its 3×3 reference gradient (the section's ∂/∂y column is zero)
    # The shell (no 3D stress): (u_n, αf) ↦ its elastic residual's energy-momentum correction (fem.shell).
    energy_momentum: Any = None
    # Dynamics: the last converged displacement u_n and the time integrator's αf (the Newton unknown u is
    # then the generalized mid-point (1 − αf) u_{n+1} + αf u_n); statics: None and 0.
    u_previous: Any = None
    alpha_f: float = 0.0
    time_step: Any = None  # dolfinx Constant, s (dynamics; set by the time stepper)
    dynamic_contact: bool = False  # a static solve with the time steps' contact law (the start of a dynamic run)

    @property
    def u_end(self):
        """The displacement at the end of the step, u_{n+1} (statics: u itself)."""
        if self.u_previous is None:
            return self.u
        return (self.u - self.alpha_f * self.u_previous) / (1.0 - self.alpha_f)

    @property
    def end_scale(self) -> float:
        """d u_{n+1} / d u."""
        return 1.0 / (1.0 - self.alpha_f)

    def vector(self, w):
        """A displacement-like field as a 3-vector (the section's has no y component)."""
        return self.kin.vector(w)

    @property
    def reference_position(self):
        """Reference position X as a 3-vector (the section's y is 0)."""
        return self.kin.vector(ufl.SpatialCoordinate(self.u.function_space.mesh))

    @property
    def position(self):
        """Deformed position X + u_{n+1} as a 3-vector (statics: X + u)."""
        return self.reference_position + self.kin.vector(self.u_end)


class Term(Protocol):
    """One physics term. ``jacobian`` None: the Gâteaux derivative of ``residual``."""

    name: str

    def residual(self) -> ufl.Form: ...

    def jacobian(self) -> ufl.Form | None: ...

    def energies(self) -> dict[str, ufl.Form]: ...  # history columns: potential energies of the whole film

    def quantities(self) -> dict[str, ufl.Form]: ...  # history columns: integrals (forces, areas)


# Scene section → term, in the order they are summed (inertia last: the static forms are the others' sum).
SECTIONS = (("gravity", "gravity"), ("contact", "contact"), ("dynamics", "inertia"))


def term_names(scene) -> list[str]:
    """The terms a scene's model holds (``lcfilm check``): elasticity and what its sections switch on."""
    return ["elastic"] + [name for key, name in SECTIONS if getattr(scene, key) is not None]


def build_terms(scene, context: Context) -> list[Term]:
    """The terms the scene asks for, in the registry's order."""
    from .contact import PlateContact
    from .gravity import GravityLoad
    from .inertia import Inertia

    makers: dict[str, Callable[[Any, Context], Term]] = {"gravity": GravityLoad, "contact": PlateContact,
                                                         "dynamics": Inertia}
    return [makers[key](getattr(scene, key), context) for key, _ in SECTIONS if getattr(scene, key) is not None]
