"""Temperatures that lag, per cell: the ``heat-exchange`` (each cell's own heat balance over the hot plate)
and the ``hot-plate`` rule followed over a time constant (``lag``).

    ρ c h dT/dt = H(g) (T_plate − T) + h_air (T_air − T),   H(g) = k_air / (g + g0)

with g the film's local gap to the plate (its lower face, either face down; 0 where it touches), h the
local thickness, ρ the cell's density and c the specific heat. Over a time step the gap is held at the
step's end state, so the balance is linear with constant coefficients and is advanced exactly:

    T_{n+1} = T_eq + (T_n − T_eq) exp(−Δt (H + h_air) / (ρ c h)),   T_eq = (H T_plate + h_air T_air) / (H + h_air)

In-plane conduction is left out: across a 20 µm film it relaxes over L²/κ ≈ 10 s for L = 1 mm (κ ≈ 1e-7
m²/s), slower than the plate's exchange (ρ c h / H ≈ 7 ms touching, ≈ 1 s 1 mm above it).

The scene's inputs are SI; lcfilm's units are mm, s, tonne, N: J/(kg K) × 10⁶, W/(m K) × 1, W/(m² K) × 10⁻³,
m × 10³.
"""

from __future__ import annotations

import numpy as np

SPECIFIC_HEAT = 1.0e6  # J/(kg K) → N mm/(tonne K)
CONDUCTIVITY = 1.0  # W/(m K) → N/(s K)
FILM_COEFFICIENT = 1.0e-3  # W/(m² K) → N/(mm s K)
LENGTH = 1.0e3  # m → mm


def time_constants(programme, density: float, thickness: float) -> tuple[float, float]:
    """(touching, in the air) s: how fast a film of ``density`` (tonne/mm³) and ``thickness`` (mm) follows the
    plate where it lies on it, ρ c h / (k_air/g0 + h_air), and cools once lifted far from it, ρ c h / h_air."""
    capacity = density * programme.specific_heat * SPECIFIC_HEAT * thickness
    air = programme.air_film_coefficient * FILM_COEFFICIENT
    touching = programme.air_conductivity * CONDUCTIVITY / (programme.air_gap * LENGTH)
    return capacity / (touching + air), capacity / air


class HeatExchange:
    """The per-cell temperatures of a ``heat-exchange`` scene and their exact step."""

    def __init__(self, programme, density: np.ndarray, thickness: np.ndarray):
        self.programme = programme
        self.capacity = density * programme.specific_heat * SPECIFIC_HEAT * thickness  # ρ c h, N/(mm K)
        self.conductivity = programme.air_conductivity * CONDUCTIVITY
        self.air_gap = programme.air_gap * LENGTH
        self.film_coefficient = programme.air_film_coefficient * FILM_COEFFICIENT
        self.values = np.full(len(density), float(programme.initial))

    def coefficient(self, gaps: np.ndarray) -> np.ndarray:
        """H(g) = k_air / (g + g0), N/(mm s K)."""
        return self.conductivity / (np.maximum(gaps, 0.0) + self.air_gap)

    def advance(self, dt: float, gaps: np.ndarray, time: float) -> None:
        """Over a step ending at ``time``, with the gaps and the plate's temperature held at the step's end."""
        H, h_air = self.coefficient(gaps), self.film_coefficient
        target = (H * self.programme.plate_at(time) + h_air * self.programme.air) / (H + h_air)  # T_eq
        self.values = target + (self.values - target) * np.exp(-dt * (H + h_air) / self.capacity)


class LaggedRule:
    """The per-cell temperatures of a ``hot-plate`` scene with a ``lag`` τ: each follows the rule's
    temperature T_r at the step's end, dT/dt = (T_r − T)/τ, advanced exactly with T_r held over the step:
    T_{n+1} = T_r + (T_n − T_r) exp(−Δt/τ). The rule's jumps (a cell entering or leaving the contact set)
    become ramps over τ."""

    def __init__(self, lag: float, initial: np.ndarray):
        self.lag = float(lag)
        self.values = np.asarray(initial, dtype=float).copy()

    def advance(self, dt: float, rule: np.ndarray) -> None:
        self.values = rule + (self.values - rule) * np.exp(-dt / self.lag)
