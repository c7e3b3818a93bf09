"""The film's thermal state: the temperature it is at (one number, or one per local cell), what the scene's
programme gives at a time, and the temperatures that lag (the heat exchange, the hot-plate rule with a
lag), which the time stepper advances from the converged state."""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

from ..plan.heat_exchange import HeatExchange, LaggedRule
from ..scene import Scene
from .fields import CellData, MaterialFields
from .nodes import FilmNodes


class ThermalState:
    """Sets the material fields at a temperature and remembers it (``temperature`` is the mean of a field)."""

    def __init__(self, scene: Scene, cells: CellData, material: MaterialFields, nodes: FilmNodes):
        self.scene, self.cells, self.material, self.nodes = scene, cells, material, nodes
        self.comm: MPI.Comm = nodes.comm
        self.temperature = float(scene.temperature.start)
        self.cell_values: np.ndarray | None = None  # a temperature field: one value per local cell
        # A static solve ramps a temperature field on from the material's reference temperature.
        self.ramp_origin = scene.material.reference_temperature
        self.heat = None  # temperatures that lag (the heat exchange, a hot-plate rule with a lag), per local cell
        # hot-plate: each local cell's distance from the last contact region that was not empty (None before
        # the film has touched): a film that hops off the plate for a step keeps its temperatures.
        self.contact_region: np.ndarray | None = None
        programme = scene.temperature
        if programme.kind == "heat-exchange":
            densities = cells.per_ply([scene.ply_material(i).density for i in range(len(scene.plies))])
            self.heat = HeatExchange(programme, densities, cells.thickness)
        elif programme.kind == "hot-plate" and programme.lag is not None:
            self.heat = LaggedRule(programme.lag, np.full(cells.count, self.ramp_origin))
        self.set(self.at(0.0, ramp=0.0 if scene.dynamics is None else 1.0))
        material.set_stress_temperature(self.state)

    def set(self, T) -> None:
        """Moduli and eigenstrains at temperature T, and their temperature rates: T one number (uniform) or
        one per local cell (a temperature field; ``temperature`` is then its mean over the film)."""
        if np.ndim(T) == 0:
            self.cell_values = None
            self.temperature = float(T)
        else:
            self.cell_values = np.asarray(T, dtype=float).copy()
            owned = self.cell_values[: self.cells.owned]
            self.temperature = self.comm.allreduce(owned.sum(), op=MPI.SUM) / self.comm.allreduce(len(owned),
                                                                                                 op=MPI.SUM)
        self.material.set_temperature(T)

    @property
    def state(self):
        """The temperature as set: a number, or the per-cell field."""
        return self.temperature if self.cell_values is None else self.cell_values

    def at(self, time: float, ramp: float = 1.0):
        """The scene's temperature at a time: a number, or per local cell for a field (``ramp`` of the way
        from the ramp origin to it, for a static solve)."""
        programme = self.scene.temperature
        if not programme.is_field:
            return programme.at(time)
        if self.heat is not None:  # the cells' own state, advanced by the time stepper
            return self.heat.values.copy()
        if programme.kind == "hot-plate":  # from the current state's contact set (no ramp: dynamics only)
            return programme.hot_plate(self._contact_distances(programme.contact_gap), time, self.ramp_origin)
        values = programme.field(self.cells.midpoints, time)
        return self.ramp_origin + ramp * (values - self.ramp_origin)

    def range(self) -> tuple[float, float]:
        """The lowest and highest temperature over the film."""
        if self.cell_values is None:
            return self.temperature, self.temperature
        owned = self.cell_values[: self.cells.owned]
        low = owned.min() if len(owned) else np.inf
        high = owned.max() if len(owned) else -np.inf
        return self.comm.allreduce(low, op=MPI.MIN), self.comm.allreduce(high, op=MPI.MAX)

    def advance_heat(self, dt: float, time: float) -> None:
        """The lagging temperatures over a time step ending at ``time``, from the current (converged) state:
        its gaps (the heat exchange) or its contact set (the hot-plate rule with a lag)."""
        programme = self.scene.temperature
        if programme.kind == "hot-plate":
            self.heat.advance(dt, programme.hot_plate(self._contact_distances(programme.contact_gap), time,
                                                      self.ramp_origin))
        else:
            self.heat.advance(dt, self.nodes.cell_gaps(self.cells.midpoints, self.scene.contact.plane), time)

    def _contact_distances(self, gap: float) -> np.ndarray:
        """Each local cell's distance from the contact region (``FilmNodes.contact_distances``). Off the plate:
        the region where it last touched (measured: with none, the rocking triangle's temperature flipped from
        50–72 °C to 33 °C throughout and back as it hopped); never touched: far (inf)."""
        distances = self.nodes.contact_distances(self.cells.midpoints, self.scene.contact.plane, gap)
        if distances is None:
            return np.full(self.cells.count, np.inf) if self.contact_region is None else self.contact_region
        self.contact_region = distances
        return distances
