"""The scene's optional sections for loads and motion: ``[gravity]``, ``[contact]``, ``[dynamics]``
(scene file v2).

A scene without a section has none of its physics: ``Scene.gravity``, ``Scene.contact`` and
``Scene.dynamics`` are then ``None`` and no term is built (``physics/``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import check_keys, finite, positive, require, typed


@dataclass(frozen=True)
class Gravity:
    """Body force ρ g; g in mm/s² (standard gravity is 9810 mm/s², towards −z)."""

    g: tuple[float, float, float] = (0.0, 0.0, -9810.0)

    def __post_init__(self):
        require(isinstance(self.g, (tuple, list)) and len(self.g) == 3, "gravity.g",
                f"expected [gx, gy, gz] in mm/s², got {self.g!r}")
        for i, value in enumerate(self.g):
            finite(value, f"gravity.g[{i}]")
        require(math.hypot(*self.g) > 0, "gravity.g", "expected a non-zero vector (leave [gravity] out for none)")


@dataclass(frozen=True)
class Contact:
    """A rigid plate z = ``plane`` that any part of the film's surface may touch, enforced by a penalty
    (N/mm³; "auto" scales it from the film's through-thickness stiffness, see physics.contact). ``friction``
    μ > 0 (with [dynamics]): regularised Coulomb friction, the full μ p resisting slip faster than
    ``slip_speed`` (mm/s); slower slip is resisted in proportion (a sticking film creeps at about that speed).
    ``points``: where on each surface facet the plate pushes, ``lobatto`` (Gauss–Lobatto points, which
    include the facet's edges and corners, the default) or ``gauss`` (interior points only: a ring's, and the
    shell's, whose plate acts on its bottom face's triangles, which have no Lobatto points). A corner
    outside every contact point goes through the plate, measured with gauss: the turned-over hot-plate
    triangle's apex sank 0.77 h in 15 ms (0.024 h with lobatto, for 1.23× the wall time), the triangle
    on the rule's 8.4 h, and the heat-exchange triangle whose apex came down (h_air = 30 W/m²K) 8 h. A
    contact line narrower than a cell is resolved by neither (0.38 h gauss, 0.56 h lobatto, the same
    motion)."""

    plane: float = 0.0
    friction: float = 0.0
    penalty: float | str = "auto"
    slip_speed: float = 0.1
    points: str | None = None  # None: the scene's default, "lobatto" (a ring, the shell: "gauss", see Scene)

    def __post_init__(self):
        finite(self.plane, "contact.plane")
        finite(self.friction, "contact.friction")
        require(self.friction >= 0.0, "contact.friction", f"expected μ >= 0, got {self.friction!r}")
        positive(self.slip_speed, "contact.slip_speed")
        require(self.points is None or self.points in ("gauss", "lobatto"), "contact.points",
                f"expected 'gauss' or 'lobatto', got {self.points!r}")
        if isinstance(self.penalty, str):
            require(self.penalty == "auto", "contact.penalty", f"expected 'auto' or a number (N/mm³), got "
                    f"{self.penalty!r}")
        else:
            positive(self.penalty, "contact.penalty")


PREDICTORS = ("auto", "previous", "velocity")


@dataclass(frozen=True)
class Dynamics:
    """Inertia, integrated in time by generalized-α (``dynamics.py``). Steps start at ``time_step``, grow
    up to ``max_step`` (default: ``time_step``, fixed steps) after easy Newton solves, and are halved on
    failure down to ``min_step``. Adaptive steps with ρ∞ < 1 also keep each step's local error estimate
    within ``step_error`` of the film's size (√area; ``dynamics.py``). ``rho_infinity`` is the spectral radius at
    infinite frequency (1: no numerical dissipation); ``damping_mass`` (1/s) and ``damping_stiffness`` (s)
    are Rayleigh's. ``predictor``: where a step's Newton starts, ``previous`` (the last converged state),
    ``velocity`` (its constant-velocity extrapolation, lcfilm's only start before), or ``auto`` (the default:
    whichever of the two has the smaller residual, for two residuals a step). Measured (1 rank, Newton
    iterations and steps, previous against velocity): the hot-plate triangle's shell over 30 ms 331 in 42
    against 456 in 44, its 3D film 330 in 37 against 380 in 36, its section over 0.5 s 2 940 in 552 against
    4 694 in 627. The likely reason: extrapolated, the velocity of the thin film's stiff, unresolved modes, and
    of points about to touch the plate, throws the first iterate off. Where the motion is smooth the
    extrapolation wins: the section's 10 s, most of them curled at rest, 2.35 iterations a step from the last
    state against 2.01, and 1.93 on auto (benchmarks/results/hot_plate_cost.md)."""

    end_time: float = 1.0
    time_step: float = 1.0e-3
    max_step: float | None = None
    min_step: float | None = None
    # 1: energy-conserving (with the energy-momentum stress and contact at the step's end, no impact can
    # gain energy); below 1 the α-method's overshoot made a dropped strip bounce higher than it fell.
    rho_infinity: float = 1.0
    damping_mass: float = 0.0
    damping_stiffness: float = 0.0
    step_error: float = 1.0e-3
    predictor: str = "auto"  # Newton's start in a step: "previous" (u_n), "velocity" (u_n + Δt v_n), or "auto"

    def __post_init__(self):
        p = "dynamics"
        positive(self.step_error, f"{p}.step_error")
        require(self.predictor in PREDICTORS, f"{p}.predictor",
                f"expected one of {', '.join(PREDICTORS)}, got {self.predictor!r}")
        positive(self.end_time, f"{p}.end_time")
        positive(self.time_step, f"{p}.time_step")
        require(self.time_step <= self.end_time, f"{p}.time_step", f"expected at most end_time ({self.end_time:g} s), "
                f"got {self.time_step!r}")
        if self.max_step is not None:
            positive(self.max_step, f"{p}.max_step")
            require(self.max_step >= self.time_step, f"{p}.max_step", "expected max_step >= time_step")
        if self.min_step is not None:
            positive(self.min_step, f"{p}.min_step")
            require(self.min_step <= self.time_step, f"{p}.min_step", "expected min_step <= time_step")
        finite(self.rho_infinity, f"{p}.rho_infinity")
        require(0.0 <= self.rho_infinity <= 1.0, f"{p}.rho_infinity",
                f"expected a spectral radius in [0, 1], got {self.rho_infinity!r}")
        for name in ("damping_mass", "damping_stiffness"):
            value = getattr(self, name)
            finite(value, f"{p}.damping.{name.split('_')[1]}")
            require(value >= 0, f"{p}.damping.{name.split('_')[1]}", f"expected a number >= 0, got {value!r}")

    @property
    def largest_step(self) -> float:
        return self.max_step if self.max_step is not None else self.time_step

    @property
    def smallest_step(self) -> float:
        return self.min_step if self.min_step is not None else 1e-4 * self.time_step


def dynamics_from_dict(data: dict) -> Dynamics:
    from .schema import read_scalars  # it imports this module's dataclasses

    p = "dynamics"
    kwargs = read_scalars(data, p)
    if "damping" in data:
        damping = data["damping"]
        kwargs.update(read_scalars(damping, f"{p}.damping"))
    return Dynamics(**kwargs)


def gravity_from_dict(data: dict) -> Gravity:
    from .schema import allowed

    check_keys(data, allowed("gravity"), "gravity")
    if "g" not in data:
        return Gravity()
    g = data["g"]
    require(isinstance(g, list), "gravity.g", f"expected [gx, gy, gz] in mm/s², got {g!r}")
    return Gravity(g=tuple(g))  # checked there


def contact_from_dict(data: dict) -> Contact:
    from .schema import read_scalars

    p = "contact"
    kwargs = read_scalars(data, p)
    if "penalty" in data:
        value = data["penalty"]
        kwargs["penalty"] = value if isinstance(value, str) else typed(data, "penalty", float, p)
    return Contact(**kwargs)
