"""The scene's ``[temperature]``: uniform, a table against time, a gradient over the film, or a callable
(the Python API), and its TOML reader. Kept out of ``scene.py`` (which imports it), as the load sections
live in ``scene_loads.py``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import SceneError, check_keys, finite, point, positive, require

TEMPERATURE_KINDS = ("uniform", "table", "gradient", "function", "hot-plate", "heat-exchange")
FIELD_KINDS = ("gradient", "function", "hot-plate", "heat-exchange")  # temperatures that vary over the film
DEFAULT_CONTACT_GAP = 1e-3  # mm: how close to the plate a point counts as touching it (hot-plate)


@dataclass(frozen=True)
class Temperature:
    """The film's temperature.

    - ``uniform``: quasi-static continuation from ``start`` to ``end`` (equal: one static solve).
    - ``table``: a uniform T against time (``time`` in s, ``value`` in °C, piecewise linear, held after
      the last point), for dynamics; its start and end are its first and last values.
    - ``gradient``: linear in the reference plane, ``start`` at point ``from_point`` and ``end`` at
      ``to_point`` (held beyond them), constant in time.
    - ``function``: ``function(x, y, z, t)`` of reference coordinates (numpy arrays) and time (the Python
      API); ``start`` and ``end`` then bound the temperatures it takes (for resolution and checks).

    - ``hot-plate`` (the seed's rule, with [contact] and [dynamics]): where the film touches the plate
      (a point within ``gap`` mm of it) it has the ``plate`` temperature; elsewhere T falls linearly with
      the in-plane reference distance from the nearest touching point, reaching ``far`` at ``distance`` mm
      (and held beyond). Re-evaluated at the start of every time step from the converged state; a film
      that has never touched is at ``far`` throughout, one off the plate keeps the region where it last
      touched. Its start and end are ``plate`` and ``far``. With
      ``rise_time`` (s) the rule is switched on linearly over that time from the material's reference
      temperature (a plate heating up, rather than a film put down on a hot plate at once). With ``lag``
      τ (s) each cell follows the rule over that time constant, from the material's reference temperature:
      T_{n+1} = T_rule + (T_n − T_rule) exp(−Δt/τ), the rule taken from the step's end state. Beyond the
      seed: its rule is instantaneous, and every change of the contact set is then a jump of kelvins.

    - ``heat-exchange`` (with [contact] and [dynamics]): each cell's temperature follows its own heat balance
      with the plate and the air (``heat_exchange.py``), from ``initial``; SI inputs ``specific_heat``
      (J/kg/K), ``air_conductivity`` (W/m/K), ``air_film_coefficient`` (W/m²/K), ``air_gap`` g0 (m). Its
      start and end are ``initial`` and ``plate``.

    ``plate`` (both kinds) is a number, or a table in time (``plate_time`` s, ``plate_value`` °C, piecewise
    linear, held after the last point: a plate raised or cooled during the run); ``plate`` is then its first
    value, and ``plate_at(t)`` the plate at any time.

    A field (gradient, function) in a static solve is ramped on from the material's reference
    temperature; with [dynamics] it acts from the first instant.
    """

    kind: str = "uniform"
    start: float = 20.0
    end: float = 110.0
    time: tuple[float, ...] = ()
    value: tuple[float, ...] = ()
    from_point: tuple[float, float] | None = None
    to_point: tuple[float, float] | None = None
    function: Callable | None = None
    plate: float | None = None
    plate_time: tuple[float, ...] = ()
    plate_value: tuple[float, ...] = ()
    far: float | None = None
    distance: float | None = None
    gap: float | None = None
    rise_time: float | None = None
    lag: float | None = None
    air: float | None = None
    initial: float | None = None
    specific_heat: float = 1500.0
    air_conductivity: float = 0.026
    air_film_coefficient: float = 10.0
    air_gap: float = 5.0e-6

    def __post_init__(self):
        require(self.kind in TEMPERATURE_KINDS, "temperature.kind",
                f"expected one of {', '.join(TEMPERATURE_KINDS)}, got {self.kind!r}")
        if self.kind == "table":
            _check_table(self.time, self.value, "temperature.time", "temperature.value")
            # Derived, so that everything that samples the programme (resolution, checks) sees the table's.
            object.__setattr__(self, "start", float(self.value[0]))
            object.__setattr__(self, "end", float(self.value[-1]))
        else:
            require(not self.time and not self.value, "temperature.time", "only kind = 'table' takes time and value")
        if self.kind == "gradient":
            for name in ("from_point", "to_point"):
                require(getattr(self, name) is not None, f"temperature.{name.split('_')[0]}",
                        "required for kind = 'gradient': a point [x, y] of the reference plane")
            require(self.from_point != self.to_point, "temperature.to", "expected a point other than 'from'")
        else:
            require(self.from_point is None and self.to_point is None, "temperature.from",
                    "only kind = 'gradient' takes from and to")
        require((self.function is not None) == (self.kind == "function"), "temperature.function",
                "kind = 'function' takes a Python callable T(x, y, z, t), and only it")
        if self.function is not None:
            require(callable(self.function), "temperature.function", "expected a callable T(x, y, z, t)")
        if self.plate_time or self.plate_value:
            require(self.kind in ("hot-plate", "heat-exchange"), "temperature.plate",
                    "only kind = 'hot-plate' or 'heat-exchange' takes a plate temperature")
            _check_table(self.plate_time, self.plate_value, "temperature.plate.time", "temperature.plate.value")
            require(self.plate is None or self.plate == self.plate_value[0], "temperature.plate",
                    f"a number or a table, not both (got {self.plate!r} and a table from {self.plate_value[0]!r})")
            object.__setattr__(self, "plate", float(self.plate_value[0]))
        if self.kind == "hot-plate":
            for name in ("plate", "far", "distance"):
                require(getattr(self, name) is not None, f"temperature.{name}", "required for kind = 'hot-plate'")
                finite(getattr(self, name), f"temperature.{name}")
            positive(self.distance, "temperature.distance")
            if self.gap is not None:
                positive(self.gap, "temperature.gap")
            for name in ("rise_time", "lag"):
                if getattr(self, name) is not None:
                    positive(getattr(self, name), f"temperature.{name}")
            for name in ("air", "initial"):
                require(getattr(self, name) is None, f"temperature.{name}", "only kind = 'heat-exchange' takes it")
            object.__setattr__(self, "start", float(self.plate))
            object.__setattr__(self, "end", float(self.far))
        elif self.kind == "heat-exchange":
            for name in ("plate", "air", "initial"):
                require(getattr(self, name) is not None, f"temperature.{name}", "required for kind = 'heat-exchange'")
                finite(getattr(self, name), f"temperature.{name}")
            for name in ("specific_heat", "air_conductivity", "air_gap"):
                positive(getattr(self, name), f"temperature.{name}")
            finite(self.air_film_coefficient, "temperature.air_film_coefficient")
            require(self.air_film_coefficient >= 0.0, "temperature.air_film_coefficient",
                    f"expected >= 0, got {self.air_film_coefficient!r}")
            for name in ("far", "distance", "gap", "rise_time", "lag"):
                require(getattr(self, name) is None, f"temperature.{name}", "only kind = 'hot-plate' takes it")
            object.__setattr__(self, "start", float(self.initial))
            object.__setattr__(self, "end", float(self.plate_value[-1] if self.plate_value else self.plate))
        if self.kind not in ("hot-plate", "heat-exchange"):
            for name in ("plate", "far", "distance", "gap", "rise_time", "lag", "air", "initial"):
                require(getattr(self, name) is None, f"temperature.{name}",
                        "only kind = 'hot-plate' or 'heat-exchange' takes it")
        finite(self.start, "temperature.start")
        finite(self.end, "temperature.end")

    @property
    def is_field(self) -> bool:
        return self.kind in FIELD_KINDS

    @property
    def contact_gap(self) -> float:
        """hot-plate: the distance (mm) from the plate within which a point touches it."""
        return DEFAULT_CONTACT_GAP if self.gap is None else float(self.gap)

    def hot_plate(self, distances, time: float, origin: float) -> np.ndarray:
        """The hot-plate rule at in-plane reference distances (mm) from the contact region (inf where the
        film has not touched: ``far``); with ``rise_time``, switched on linearly over it from ``origin``."""
        share = np.clip(np.asarray(distances, dtype=float) / self.distance, 0.0, 1.0)
        plate = self.plate_at(time)
        rule = plate + share * (self.far - plate)
        if self.rise_time is None or time >= self.rise_time:
            return rule
        return origin + (time / self.rise_time) * (rule - origin)

    def plate_at(self, time: float) -> float:
        """hot-plate, heat-exchange: the plate's temperature at time t (s), from its table if it has one."""
        if self.plate_time:
            return float(np.interp(time, self.plate_time, self.plate_value))
        return float(self.plate)

    @property
    def plate_span(self) -> tuple[float, float]:
        """hot-plate, heat-exchange: the plate's lowest and highest temperatures."""
        values = self.plate_value or (self.plate,)
        return float(min(values)), float(max(values))

    @property
    def span(self) -> tuple[float, float]:
        """The lowest and highest temperatures of the programme."""
        values = (self.start, self.end, *self.value, *self.plate_value,
                  *((self.air,) if self.air is not None else ()))
        return min(values), max(values)

    def at(self, time: float) -> float:
        """The uniform temperature at time t (s): the table's, or ``start`` (a uniform one has no time)."""
        if self.kind == "table":
            return float(np.interp(time, self.time, self.value))
        return self.start

    def field(self, points: np.ndarray, time: float) -> np.ndarray:
        """Temperatures at reference points (n, 3) at time t (s)."""
        points = np.asarray(points, dtype=float)
        if self.kind == "gradient":
            a, b = np.array(self.from_point), np.array(self.to_point)
            share = np.clip((points[:, :2] - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
            return self.start + share * (self.end - self.start)
        if self.kind == "function":
            values = np.asarray(self.function(points[:, 0], points[:, 1], points[:, 2], time), dtype=float)
            values = np.broadcast_to(values, (len(points),)).copy()
            if not np.all(np.isfinite(values)):
                raise SceneError("temperature.function", f"returned a non-finite temperature at t = {time:g} s")
            return values
        if self.kind == "hot-plate":
            raise ValueError("a hot-plate temperature depends on the film's contact set: use hot_plate()")
        return np.full(len(points), self.at(time))


def _check_table(times: tuple, values: tuple, time_key: str, value_key: str) -> None:
    """A temperature table in time: as many finite values as times, the times increasing from 0."""
    require(len(times) >= 1 and len(times) == len(values), time_key,
            f"expected as many times as values (at least one), got {len(times)} and {len(values)}")
    for i, (t, v) in enumerate(zip(times, values)):
        finite(t, f"{time_key}[{i}]")
        finite(v, f"{value_key}[{i}]")
    require(all(b > a for a, b in zip(times, times[1:])), time_key, "expected strictly increasing times")
    require(times[0] == 0.0, f"{time_key}[0]", f"expected 0 (the run's start), got {times[0]!r}")


def _numbers(values, where: str) -> tuple[float, ...]:
    require(isinstance(values, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                             for v in values), where, "expected a list of numbers")
    return tuple(float(v) for v in values)


def temperature_from_dict(data: dict) -> Temperature:
    from .schema import allowed, field_name, read_scalars  # it imports this module's dataclass

    p = "temperature"
    kwargs = read_scalars(data, p)
    require(kwargs.get("kind") != "function", f"{p}.kind", "'function' is for the Python API (a callable); in "
            "a scene file, expected one of uniform, table, gradient")
    for key in ("from", "to"):
        if key in data:
            kwargs[field_name(p, key)] = point(data[key], f"{p}.{key}")
    if kwargs.get("kind") in ("table", "hot-plate", "heat-exchange"):
        for key in ("start", "end"):
            require(key not in data, f"{p}.{key}", f"a {kwargs['kind']} temperature's start and end are derived "
                    "(a table's first and last values; a hot plate's plate and far; a heat exchange's initial and "
                    "plate)")
    for key in ("time", "value"):
        if key in data:
            kwargs[field_name(p, key)] = _numbers(data[key], f"{p}.{key}")
    if "plate" in data:
        plate = data["plate"]
        if isinstance(plate, dict):
            check_keys(plate, allowed(f"{p}.plate"), f"{p}.plate")
            for key in ("time", "value"):
                require(key in plate, f"{p}.plate.{key}", "required for a plate temperature table")
                kwargs[field_name(f"{p}.plate", key)] = _numbers(plate[key], f"{p}.plate.{key}")
        else:
            require(isinstance(plate, (int, float)) and not isinstance(plate, bool), f"{p}.plate",
                    f"expected a number or a table {{ time = [...], value = [...] }}, got {plate!r}")
            kwargs["plate"] = float(plate)
    return Temperature(**kwargs)
