"""Scene description: frozen, validated dataclasses and the TOML reader.

Every dataclass checks itself in ``__post_init__``; the TOML reader checks
keys and types and builds the same dataclasses, so a scene written in Python
and one read from a file go through the same validation. Errors are
:class:`SceneError` with the key's dotted path, what was found and what was
expected.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from ._validate import SceneError, check_keys, finite, point, positive, require, scalars, typed
from .scene_loads import Contact, Dynamics, Gravity, contact_from_dict, dynamics_from_dict, gravity_from_dict
from .scene_temperature import Temperature, temperature_from_dict

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]


# --------------------------------------------------------------------------- tables


@dataclass(frozen=True)
class Table:
    """Piecewise-linear table y(x), held constant beyond its ends (x: temperature or thickness)."""

    x: tuple[float, ...]
    values: tuple[float, ...]
    path: str = "table"
    x_name: str = "temperature"

    def __post_init__(self):
        require(len(self.x) >= 2, self.path, "expected at least two rows")
        require(len(self.x) == len(self.values), self.path,
                 f"expected as many values as {self.x_name}s, got {len(self.values)} and {len(self.x)}")
        for i, (t, v) in enumerate(zip(self.x, self.values)):
            finite(t, f"{self.path}.{self.x_name}[{i}]")
            finite(v, f"{self.path}[{i}]")
        require(all(b > a for a, b in zip(self.x, self.x[1:])), self.path,
                 f"expected strictly increasing {self.x_name}s")

    def __call__(self, x):
        """y at x (a number or a numpy array)."""
        y = np.interp(x, self.x, self.values)
        return float(y) if np.ndim(y) == 0 else y


def read_csv_columns(filename: Path, columns: tuple[str, ...], path: str) -> dict[str, tuple[float, ...]]:
    """Read named numeric columns of a CSV file with a header row."""
    require(filename.is_file(), path, f"expected a CSV file, {str(filename)!r} does not exist")
    with open(filename, newline="") as handle:
        reader = csv.DictReader(row for row in handle if not row.lstrip().startswith("#"))
        header = [h.strip() for h in (reader.fieldnames or [])]
        missing = [c for c in columns if c not in header]
        require(not missing, path, f"CSV {filename.name} lacks columns {missing}; it has {header}")
        out: dict[str, list[float]] = {c: [] for c in columns}
        for line, row in enumerate(reader, start=2):
            row = {k.strip(): v for k, v in row.items() if k is not None}
            for c in columns:
                try:
                    out[c].append(float(row[c]))
                except (TypeError, ValueError):
                    raise SceneError(path, f"CSV {filename.name} line {line}: {c}={row.get(c)!r} is not a number"
                                     ) from None
    return {c: tuple(v) for c, v in out.items()}


# --------------------------------------------------------------------------- geometry


@dataclass(frozen=True)
class Thickness:
    """h(x, y): uniform, linear between two points, or radial."""

    kind: str = "uniform"
    value: float = 0.05  # uniform
    start: float = 0.0  # linear: h at `start_point`, `end` at `end_point`
    end: float = 0.0
    start_point: tuple[float, float] = (0.0, 0.0)
    end_point: tuple[float, float] = (1.0, 0.0)
    center: tuple[float, float] = (0.0, 0.0)  # radial: inner at center, outer at radius
    inner: float = 0.0
    outer: float = 0.0
    radius: float = 1.0

    def __post_init__(self):
        p = "geometry.thickness"
        require(self.kind in ("uniform", "linear", "radial"), f"{p}.kind",
                 f"expected 'uniform', 'linear' or 'radial', got {self.kind!r}")
        if self.kind == "uniform":
            positive(self.value, p)
        elif self.kind == "linear":
            positive(self.start, f"{p}.start")
            positive(self.end, f"{p}.end")
            require(self.start_point != self.end_point, f"{p}.to", "expected 'to' to differ from 'from'")
        else:
            positive(self.inner, f"{p}.inner")
            positive(self.outer, f"{p}.outer")
            positive(self.radius, f"{p}.radius")

    def _weight(self, x, y):
        if self.kind == "linear":
            (x0, y0), (x1, y1) = self.start_point, self.end_point
            d2 = (x1 - x0) ** 2 + (y1 - y0) ** 2
            s = ((x - x0) * (x1 - x0) + (y - y0) * (y1 - y0)) / d2
        else:
            r = np.hypot(x - self.center[0], y - self.center[1])
            s = r / self.radius
        return s

    def evaluate(self, x, y):
        """h at arrays of points (numpy)."""
        x = np.asarray(x, dtype=float)
        if self.kind == "uniform":
            return np.full_like(x, self.value)
        s = np.clip(self._weight(x, np.asarray(y, dtype=float)), 0.0, 1.0)
        a, b = (self.start, self.end) if self.kind == "linear" else (self.inner, self.outer)
        return a + (b - a) * s

    def minimum(self) -> float:
        return self.value if self.kind == "uniform" else min(
            (self.start, self.end) if self.kind == "linear" else (self.inner, self.outer))


@dataclass(frozen=True)
class Geometry:
    shape: str = "rectangle"
    length: float = 20.0
    width: float = 5.0
    vertices: tuple[tuple[float, float], ...] = ()
    radius: float = 10.0
    angle: float = 90.0
    thickness: Thickness = field(default_factory=Thickness)

    def __post_init__(self):
        p = "geometry"
        require(self.shape in ("rectangle", "polygon", "disk", "sector"), f"{p}.shape",
                 f"expected 'rectangle', 'polygon', 'disk' or 'sector', got {self.shape!r}")
        if self.shape == "rectangle":
            positive(self.length, f"{p}.length")
            positive(self.width, f"{p}.width")
        elif self.shape == "polygon":
            require(len(self.vertices) >= 3, f"{p}.vertices", "expected at least three [x, y] vertices")
            require(abs(_polygon_area(self.vertices)) > 0, f"{p}.vertices", "expected a polygon of non-zero area")
            crossing = _first_crossing(self.vertices)
            require(crossing is None, f"{p}.vertices", "expected a simple polygon (no edge crossing another), "
                     f"but edges {crossing} cross")
        else:
            positive(self.radius, f"{p}.radius")
            if self.shape == "sector":
                require(isinstance(self.angle, (int, float)) and 0 < self.angle < 360, f"{p}.angle",
                         f"expected an angle in (0, 360) degrees, got {self.angle!r}")
        require(isinstance(self.thickness, Thickness), f"{p}.thickness", "expected a Thickness")

    def mesh_key(self) -> dict:
        """What the thickness-fraction mesh depends on (not the thickness)."""
        return {"shape": self.shape, "length": self.length, "width": self.width,
                "vertices": [list(v) for v in self.vertices], "radius": self.radius, "angle": self.angle}

    def area(self) -> float:
        if self.shape == "rectangle":
            return self.length * self.width
        if self.shape == "polygon":
            return abs(_polygon_area(self.vertices))
        if self.shape == "disk":
            return math.pi * self.radius**2
        return 0.5 * math.radians(self.angle) * self.radius**2

    def in_plane_extent(self) -> float:
        """Smallest in-plane dimension: the scale fidelity sizes refer to."""
        if self.shape == "rectangle":
            return min(self.length, self.width)
        if self.shape == "polygon":
            xs = [v[0] for v in self.vertices]
            ys = [v[1] for v in self.vertices]
            return min(max(xs) - min(xs), max(ys) - min(ys))
        return self.radius

    def default_centerline(self) -> tuple[tuple[float, float], tuple[float, float]]:
        if self.shape == "rectangle":
            return ((0.0, 0.0), (self.length, 0.0))
        if self.shape == "polygon":
            xs = [v[0] for v in self.vertices]
            ys = [v[1] for v in self.vertices]
            yc = 0.5 * (min(ys) + max(ys))
            return ((min(xs), yc), (max(xs), yc))
        if self.shape == "disk":
            return ((-self.radius, 0.0), (self.radius, 0.0))
        half = math.radians(self.angle) / 2
        return ((0.0, 0.0), (self.radius * math.cos(half), self.radius * math.sin(half)))


def _first_crossing(vertices) -> tuple[int, int] | None:
    """The first pair of non-adjacent edges (i, j) that touch or cross (edge i joins vertex i to i + 1)."""
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    scale = np.abs(v).max() or 1.0

    def orientation(a, b, c):
        value = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return 0 if abs(value) <= 1e-12 * scale**2 else (1 if value > 0 else -1)

    def on_segment(a, b, c):  # c on segment ab, given collinear
        return min(a[0], b[0]) - 1e-12 * scale <= c[0] <= max(a[0], b[0]) + 1e-12 * scale and \
            min(a[1], b[1]) - 1e-12 * scale <= c[1] <= max(a[1], b[1]) + 1e-12 * scale

    for i in range(n):
        p1, p2 = v[i], v[(i + 1) % n]
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue  # neighbours share a vertex
            q1, q2 = v[j], v[(j + 1) % n]
            o = (orientation(p1, p2, q1), orientation(p1, p2, q2), orientation(q1, q2, p1), orientation(q1, q2, p2))
            if (o[0] != o[1] and o[2] != o[3]) or any(
                    k == 0 and on_segment(*segment) for k, segment in
                    zip(o, ((p1, p2, q1), (p1, p2, q2), (q1, q2, p1), (q1, q2, p2)))):
                return (i, j)
    return None


def _polygon_area(vertices) -> float:
    return 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(vertices, vertices[1:] + vertices[:1]))


# --------------------------------------------------------------------------- director


@dataclass(frozen=True)
class InPlane:
    """γ(x, y): rotation of the director about z."""

    pattern: str = "uniform"  # uniform | azimuthal | radial | callable
    angle: float = 0.0  # degrees; uniform pattern, and an offset for the others
    center: tuple[float, float] = (0.0, 0.0)
    function: Callable | None = None  # γ(x, y) in radians, numpy arrays in and out

    def __post_init__(self):
        require(self.pattern in ("uniform", "azimuthal", "radial", "callable"), "director.in_plane.pattern",
                 f"expected 'uniform', 'azimuthal' or 'radial', got {self.pattern!r}")
        finite(self.angle, "director.in_plane.angle")
        if self.pattern == "callable":
            require(callable(self.function), "director.in_plane.function", "expected a callable gamma(x, y)")


@dataclass(frozen=True)
class Director:
    """Through-thickness profile; degrees throughout."""

    profile: str = "uniform"  # uniform | splay | twist | layers
    tilt: float = 0.0
    angle: float = 0.0
    tilt_bottom: float = 90.0
    tilt_top: float = 0.0
    angle_bottom: float = 0.0
    angle_top: float = 90.0
    in_plane: InPlane = field(default_factory=InPlane)

    def __post_init__(self):
        p = "director"
        require(self.profile in ("uniform", "splay", "twist", "layers"), f"{p}.profile",
                 f"expected 'uniform', 'splay' or 'twist', got {self.profile!r}")
        for name in ("tilt", "tilt_bottom", "tilt_top"):
            value = getattr(self, name)
            require(isinstance(value, (int, float)) and -90.0 <= value <= 90.0, f"{p}.{name}",
                     f"expected a tilt in [-90, 90] degrees, got {value!r}")
        for name in ("angle", "angle_bottom", "angle_top"):
            finite(getattr(self, name), f"{p}.{name}")


# --------------------------------------------------------------------------- material


_MATERIAL_CONSTANTS = ("E_parallel", "E_perpendicular", "nu_parallel", "nu_perpendicular", "G_parallel",
                       "alpha_parallel", "alpha_perpendicular")


@dataclass(frozen=True)
class Material:
    E_parallel: float = 1000.0
    E_perpendicular: float = 1000.0
    nu_parallel: float = 0.3
    nu_perpendicular: float = 0.3
    G_parallel: float | None = None
    alpha_parallel: float = -9.0e-5
    alpha_perpendicular: float = 2.7e-4
    reference_temperature: float = 20.0
    density: float = 1.2e-9
    # Tabulated alternatives: ε∥(T), ε⊥(T) replace the α's; E∥(T), E⊥(T) the constant moduli.
    strain_parallel: Table | None = None
    strain_perpendicular: Table | None = None
    modulus_parallel: Table | None = None
    modulus_perpendicular: Table | None = None
    path: str = "material"

    def __post_init__(self):
        p = self.path
        positive(self.E_parallel, f"{p}.E_parallel")
        positive(self.E_perpendicular, f"{p}.E_perpendicular")
        finite(self.nu_parallel, f"{p}.nu_parallel")
        finite(self.nu_perpendicular, f"{p}.nu_perpendicular")
        if self.G_parallel is not None:
            positive(self.G_parallel, f"{p}.G_parallel")
        finite(self.alpha_parallel, f"{p}.alpha_parallel")
        finite(self.alpha_perpendicular, f"{p}.alpha_perpendicular")
        finite(self.reference_temperature, f"{p}.reference_temperature")
        positive(self.density, f"{p}.density")
        require((self.strain_parallel is None) == (self.strain_perpendicular is None), f"{p}.strain_table",
                 "expected both parallel and perpendicular strain tables, or neither")
        require((self.modulus_parallel is None) == (self.modulus_perpendicular is None), f"{p}.modulus_table",
                 "expected both parallel and perpendicular modulus tables, or neither")
        # ν admissibility: the compliance must be positive definite at every tabulated modulus.
        require(-1.0 < self.nu_perpendicular < 1.0, f"{p}.nu_perpendicular",
                 f"expected -1 < nu_perpendicular < 1, got {self.nu_perpendicular}")
        for E1, E2 in self._modulus_pairs():
            limit = math.sqrt(0.5 * (1.0 - self.nu_perpendicular) * E1 / E2)
            require(abs(self.nu_parallel) < limit, f"{p}.nu_parallel",
                     f"expected |nu_parallel| < {limit:.4g} for E_parallel={E1:g}, E_perpendicular={E2:g} and "
                     f"nu_perpendicular={self.nu_perpendicular:g} (positive-definite stiffness), "
                     f"got {self.nu_parallel}")

    def _modulus_pairs(self):
        if self.modulus_parallel is None:
            return [(self.E_parallel, self.E_perpendicular)]
        temps = sorted(set(self.modulus_parallel.x) | set(self.modulus_perpendicular.x))
        return [(self.modulus_parallel(t), self.modulus_perpendicular(t)) for t in temps]

    def moduli(self, T: float) -> tuple[float, float]:
        if self.modulus_parallel is None:
            return self.E_parallel, self.E_perpendicular
        return self.modulus_parallel(T), self.modulus_perpendicular(T)

    def shear_modulus(self, E1: float, E2: float) -> float:
        """G∥; by default Huber's estimate E1 E2 / (E1 + E2 + 2 ν∥ E2), = E/(2(1+ν)) when isotropic."""
        if self.G_parallel is not None:
            if self.modulus_parallel is None:
                return self.G_parallel
            # A fixed G∥ with tabulated moduli scales with E⊥, keeping its ratio at the reference.
            E1r, E2r = self.moduli(self.reference_temperature)
            return self.G_parallel * E2 / E2r
        return E1 * E2 / (E1 + E2 + 2.0 * self.nu_parallel * E2)

    def strains(self, T: float) -> tuple[float, float]:
        """(ε∥, ε⊥) at temperature T."""
        if self.strain_parallel is not None:
            return self.strain_parallel(T), self.strain_perpendicular(T)
        dT = T - self.reference_temperature
        return self.alpha_parallel * dT, self.alpha_perpendicular * dT


@dataclass(frozen=True)
class Ply:
    """A ply of the film. ``fraction`` is its share of the local thickness: a number, or a table
    against the total thickness (mm) where the ply depths depend on it (as measured by SEM)."""

    fraction: float | Table
    tilt: float = 0.0
    angle: float = 0.0
    material: Material | None = None  # None: the scene's material
    index: int = 0

    def __post_init__(self):
        p = f"layers[{self.index}]"
        if isinstance(self.fraction, Table):
            require(self.fraction.x_name == "thickness", f"{p}.fraction",
                     f"expected a table against thickness, got one against {self.fraction.x_name}")
            for i, (h, f) in enumerate(zip(self.fraction.x, self.fraction.values)):
                require(h > 0, f"{p}.fraction.thickness[{i}]", f"expected a positive thickness (mm), got {h!r}")
                require(0 < f <= 1, f"{p}.fraction[{i}]", f"expected a fraction in (0, 1], got {f!r}")
        else:
            require(isinstance(self.fraction, (int, float)) and 0 < self.fraction <= 1, f"{p}.fraction",
                     f"expected a fraction in (0, 1] or a table against thickness, got {self.fraction!r}")
        require(isinstance(self.tilt, (int, float)) and -90 <= self.tilt <= 90, f"{p}.tilt",
                 f"expected a tilt in [-90, 90] degrees, got {self.tilt!r}")
        finite(self.angle, f"{p}.angle")

    def fraction_at(self, thickness):
        """The ply's share of a total thickness (number or numpy array, mm)."""
        if isinstance(self.fraction, Table):
            return self.fraction(thickness)
        return self.fraction if np.ndim(thickness) == 0 else np.full(np.shape(thickness), float(self.fraction))

    @property
    def thickness_breakpoints(self) -> tuple[float, ...]:
        return self.fraction.x if isinstance(self.fraction, Table) else ()


# --------------------------------------------------------------------------- loading, supports, model


@dataclass(frozen=True)
class Supports:
    clamp: str = "x-min"

    def __post_init__(self):
        require(self.clamp in ("x-min", "x-max", "x-both", "none"), "supports.clamp",
                 f"expected 'x-min', 'x-max', 'x-both' or 'none', got {self.clamp!r}")


FIDELITIES = ("fast", "balanced", "accurate")
MODEL_KINDS = ("auto", "3d", "section", "half")


@dataclass(frozen=True)
class Model:
    """Discretisation. ``fidelity`` picks defaults; explicit fields override them."""

    fidelity: str = "balanced"
    # auto: the cheapest model the scene allows (section, then half, then 3d); or one of them by name.
    kind: str = "auto"
    size: float | None = None  # in-plane cell size, mm (along a rectangle's length)
    size_across: float | None = None  # rectangles: cell size across the width
    cells_through_thickness: int | None = None  # per ply (layers) or in total (continuous profiles)
    degree: int | None = None
    cell: str = "hexahedron"
    quadrature_degree: int | None = None

    def __post_init__(self):
        require(self.fidelity in FIDELITIES, "model.fidelity",
                 f"expected one of {', '.join(FIDELITIES)}, got {self.fidelity!r}")
        require(self.kind in MODEL_KINDS, "model.kind", f"expected one of {', '.join(MODEL_KINDS)}, got {self.kind!r}")
        if self.size is not None:
            positive(self.size, "model.size")
        if self.size_across is not None:
            positive(self.size_across, "model.size_across")
        for name in ("cells_through_thickness", "degree", "quadrature_degree"):
            value = getattr(self, name)
            if value is not None:
                require(isinstance(value, int) and not isinstance(value, bool) and value >= 1,
                         f"model.{name}", f"expected a whole number >= 1, got {value!r}")
        if self.degree is not None:
            require(self.degree in (1, 2, 3), "model.degree", f"expected 1, 2 or 3, got {self.degree}")
        require(self.cell in ("hexahedron", "tetrahedron"), "model.cell",
                 f"expected 'hexahedron' or 'tetrahedron', got {self.cell!r}")


@dataclass(frozen=True)
class Solver:
    # auto: temperature steps, handing over to arc-length continuation where the steps stall (a limit
    # point); steps: temperature steps only; arc-length: arc-length continuation throughout.
    method: str = "auto"
    initial_step: float = 10.0  # K
    min_step: float = 1e-3
    switch_step: float = 0.1  # auto: temperature step (K) below which arc-length takes over
    max_step: float = 30.0
    max_iterations: int = 30
    target_iterations: int = 10
    rtol: float = 1e-8
    atol: float = 1e-10
    # Converged also when the Newton update is this small relative to the displacement: the residual's
    # round-off floor can sit above rtol × a small step's first residual (seen with PETSc 3.22).
    stol: float = 1e-9
    stress_predictor: str = "mixed"  # mixed (MIP Newton) | displacement (plain Newton)
    # Inertia of the tangent after every step, and a switch onto the buckled branch at a bifurcation
    # (stability.py). auto: on where the film can buckle (not a strip that bends about y alone).
    stability: str = "auto"  # auto | on | off
    petsc_options: tuple[tuple[str, str], ...] = ()

    def __post_init__(self):
        require(self.method in ("auto", "steps", "arc-length"), "solver.method",
                 f"expected 'auto', 'steps' or 'arc-length', got {self.method!r}")
        for name in ("initial_step", "min_step", "max_step", "switch_step", "rtol", "atol", "stol"):
            positive(getattr(self, name), f"solver.{name}")
        require(self.min_step <= self.initial_step <= self.max_step, "solver.initial_step",
                 "expected min_step <= initial_step <= max_step")
        for name in ("max_iterations", "target_iterations"):
            value = getattr(self, name)
            require(isinstance(value, int) and value >= 1, f"solver.{name}",
                     f"expected an integer >= 1, got {value!r}")
        require(self.stress_predictor in ("mixed", "displacement"), "solver.stress_predictor",
                 f"expected 'mixed' or 'displacement', got {self.stress_predictor!r}")
        require(self.stability in ("auto", "on", "off"), "solver.stability",
                 f"expected 'auto', 'on' or 'off', got {self.stability!r}")


@dataclass(frozen=True)
class Output:
    every: int = 1
    centerline: tuple[tuple[float, float], tuple[float, float]] | None = None
    centerline_points: int = 201
    vtk: bool = True
    # PNGs of the deformed film after the run: frames by temperature (°C, the nearest written one) or
    # "first" / "last" / "all"; coloured by picture_field.
    pictures: tuple = ()
    picture_field: str = "curvature"
    markers: tuple[tuple[float, float], ...] = ()  # reference points (x, y), tracked at mid-thickness
    checkpoint_every: int = 50  # dynamics: steps between restart checkpoints

    def __post_init__(self):
        from .pictures import FIELDS

        for i, item in enumerate(self.pictures):
            ok = item in ("first", "last", "all") or (isinstance(item, (int, float)) and not isinstance(item, bool)
                                                      and math.isfinite(item))
            require(ok, f"output.pictures[{i}]", f"expected a temperature or 'first', 'last', 'all', got {item!r}")
        require(self.picture_field in FIELDS, "output.picture_field",
                 f"expected one of {', '.join(FIELDS)}, got {self.picture_field!r}")
        require(not self.pictures or self.vtk, "output.pictures", "pictures are made from the VTU frames: "
                 "expected vtk = true")
        require(isinstance(self.checkpoint_every, int) and self.checkpoint_every >= 1, "output.checkpoint_every",
                f"expected an integer >= 1, got {self.checkpoint_every!r}")
        require(isinstance(self.every, int) and self.every >= 1, "output.every",
                 f"expected an integer >= 1, got {self.every!r}")
        require(isinstance(self.centerline_points, int) and self.centerline_points >= 3,
                 "output.centerline_points", f"expected an integer >= 3, got {self.centerline_points!r}")


@dataclass(frozen=True)
class Scene:
    name: str = "scene"
    geometry: Geometry = field(default_factory=Geometry)
    director: Director = field(default_factory=Director)
    layers: tuple[Ply, ...] = ()
    material: Material = field(default_factory=Material)
    temperature: Temperature = field(default_factory=Temperature)
    supports: Supports = field(default_factory=Supports)
    model: Model = field(default_factory=Model)
    solver: Solver = field(default_factory=Solver)
    output: Output = field(default_factory=Output)
    gravity: Gravity | None = None  # none: no body force in the model
    contact: Contact | None = None  # none: no plate
    dynamics: Dynamics | None = None  # none: quasi-static

    def __post_init__(self):
        require(isinstance(self.name, str) and self.name.strip() != "", "name", "expected a non-empty string")
        if self.dynamics is not None:
            require(self.temperature.kind != "uniform" or self.temperature.start == self.temperature.end,
                    "temperature", "with [dynamics], the temperature is a function of time: expected kind = "
                    "'table' (time, value), a field, or a uniform one with start == end")
        else:
            require(self.temperature.kind != "table", "temperature.kind", "a table against time needs [dynamics]")
        if self.temperature.kind in ("hot-plate", "heat-exchange"):
            require(self.contact is not None and self.dynamics is not None, "temperature.kind",
                    f"'{self.temperature.kind}' follows the film's contact with the plate: it needs [contact] and "
                    "[dynamics]")
        if self.contact is not None and self.contact.friction > 0.0:
            require(self.dynamics is not None, "contact.friction", "friction needs [dynamics]: it resists slip, "
                    "and a static solve has no slip history (expected 0 without [dynamics])")
        free = self.supports.clamp == "none" and self.dynamics is None
        # A static free film is held by contact and gravity together: the plate holds it against its
        # weight (in-plane rigid motion is removed by point constraints).
        if free and self.gravity is not None:
            require(self.contact is not None, "gravity", "a free film (supports.clamp = 'none') under gravity "
                    "needs [contact] (a plate to rest on) or a clamp: a static solve has no equilibrium otherwise")
        if free and self.contact is not None:
            require(self.gravity is not None, "contact", "a free film on a plate needs [gravity] to hold it "
                    "there: a static solve has no equilibrium otherwise")
            require(self.contact.plane == 0.0, "contact.plane", "a static free film rests on the plate: expected 0 "
                    f"(the film's bottom face), got {self.contact.plane!r} (with [dynamics] it may start above)")
        if self.layers:
            # Piecewise-linear fractions: their sum is linear between the union of breakpoints.
            breakpoints = sorted({h for p in self.layers for h in p.thickness_breakpoints}) or [1.0]
            for h in breakpoints:
                total = sum(p.fraction_at(h) for p in self.layers)
                where = f" at thickness {h:g} mm" if self.varying_ply_fractions else ""
                require(abs(total - 1.0) < 1e-9, "layers", f"expected ply fractions summing to 1{where}, "
                         f"got {total:.12g}")
        else:
            require(self.director.profile != "layers", "layers", "profile 'layers' needs [[layers]]")

    @property
    def varying_ply_fractions(self) -> bool:
        return any(p.thickness_breakpoints for p in self.layers)

    def ply_fractions_at(self, thickness) -> np.ndarray:
        """Ply fractions at local total thicknesses: shape (plies,) or (plies, N)."""
        return np.array([p.fraction_at(thickness) for p in self.plies], dtype=float)

    @property
    def plies(self) -> tuple[Ply, ...]:
        """The plies; a continuous profile is one ply holding the whole thickness."""
        return self.layers if self.layers else (Ply(fraction=1.0),)

    def ply_material(self, index: int) -> Material:
        ply = self.plies[index]
        return ply.material if ply.material is not None else self.material

    @classmethod
    def from_toml(cls, filename: str | Path) -> Scene:
        filename = Path(filename)
        try:
            text = filename.read_text(encoding="utf-8")
        except OSError as error:
            raise SceneError("", f"cannot read scene file {str(filename)!r}: {error.strerror}") from None
        except UnicodeDecodeError as error:
            byte = error.object[error.start]
            raise SceneError("", f"{filename.name}: expected UTF-8 text (TOML), found byte 0x{byte:02x} at offset "
                             f"{error.start}") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise SceneError("", f"{filename.name}: TOML syntax error: {error}") from None
        return scene_from_dict(data, base=filename.parent)


# --------------------------------------------------------------------------- dict → dataclasses

def _thickness(value, path: str) -> Thickness:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        positive(value, path)
        return Thickness(kind="uniform", value=float(value))
    check_keys(value, {"kind", "value", "start", "end", "from", "to", "center", "inner", "outer", "radius"}, path)
    kind = typed(value, "kind", str, path, "uniform")
    kwargs = scalars(value, {"value": float, "start": float, "end": float, "inner": float, "outer": float,
                              "radius": float}, path)
    if "from" in value:
        kwargs["start_point"] = point(value["from"], f"{path}.from")
    if "to" in value:
        kwargs["end_point"] = point(value["to"], f"{path}.to")
    if "center" in value:
        kwargs["center"] = point(value["center"], f"{path}.center")
    required = {"uniform": ("value",), "linear": ("start", "end", "from", "to"),
                "radial": ("inner", "outer", "radius")}.get(kind, ())
    for key in required:
        require(key in value, f"{path}.{key}", f"required for kind = {kind!r}")
    return Thickness(kind=kind, **kwargs)


def _geometry(data: dict) -> Geometry:
    p = "geometry"
    check_keys(data, {"shape", "length", "width", "vertices", "radius", "angle", "thickness"}, p)
    kwargs = scalars(data, {"shape": str, "length": float, "width": float, "radius": float, "angle": float}, p)
    if "vertices" in data:
        require(isinstance(data["vertices"], list), f"{p}.vertices", "expected a list of [x, y]")
        kwargs["vertices"] = tuple(point(v, f"{p}.vertices[{i}]") for i, v in enumerate(data["vertices"]))
    require("thickness" in data, f"{p}.thickness", "required: a number (mm) or a thickness table")
    kwargs["thickness"] = _thickness(data["thickness"], f"{p}.thickness")
    return Geometry(**kwargs)


def _director(data: dict) -> Director:
    p = "director"
    check_keys(data, {"profile", "tilt", "angle", "tilt_bottom", "tilt_top", "angle_bottom", "angle_top",
                       "in_plane"}, p)
    kwargs = scalars(data, {"profile": str, "tilt": float, "angle": float, "tilt_bottom": float, "tilt_top": float,
                             "angle_bottom": float, "angle_top": float}, p)
    if "in_plane" in data:
        q = f"{p}.in_plane"
        check_keys(data["in_plane"], {"pattern", "angle", "center"}, q)
        ip = scalars(data["in_plane"], {"pattern": str, "angle": float}, q)
        if "center" in data["in_plane"]:
            ip["center"] = point(data["in_plane"]["center"], f"{q}.center")
        kwargs["in_plane"] = InPlane(**ip)
    return Director(**kwargs)


def _table(value, path: str, base: Path, column: str, x_name: str = "temperature") -> Table:
    """A piecewise-linear table: inline {<x_name> = [...], value = [...]}, or from a CSV file with a
    header row: 'file.csv' (columns <x_name> and <column>) or {file = "file.csv", column = "name"}."""
    if isinstance(value, str):
        value = {"file": value}
    require(isinstance(value, dict), path, f"expected a table, a CSV file name or a number, got {value!r}")
    if "file" in value:
        check_keys(value, {"file", "column"}, path)
        file = typed(value, "file", str, path)
        column = typed(value, "column", str, path, column)
        cols = read_csv_columns(base / file, (x_name, column), path)
        return Table(cols[x_name], cols[column], path=path, x_name=x_name)
    check_keys(value, {x_name, "value"}, path)
    for key in (x_name, "value"):
        require(isinstance(value.get(key), list) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                          for v in value.get(key, [])),
                 f"{path}.{key}", "expected a list of numbers")
    return Table(tuple(float(t) for t in value[x_name]), tuple(float(v) for v in value["value"]), path=path,
                 x_name=x_name)


_MATERIAL_SCALARS = {"E_parallel": float, "E_perpendicular": float, "nu_parallel": float, "nu_perpendicular": float,
                     "G_parallel": float, "alpha_parallel": float, "alpha_perpendicular": float,
                     "reference_temperature": float, "density": float}
_MATERIAL_TABLES = {"strain_parallel": "strain_parallel", "strain_perpendicular": "strain_perpendicular",
                    "modulus_parallel": "E_parallel", "modulus_perpendicular": "E_perpendicular"}


def _material(data: dict, path: str, base: Path, parent: Material | None = None) -> Material:
    check_keys(data, set(_MATERIAL_SCALARS) | set(_MATERIAL_TABLES), path)
    kwargs: dict[str, Any] = scalars(data, _MATERIAL_SCALARS, path)
    for key, column in _MATERIAL_TABLES.items():
        if key in data:
            kwargs[key] = _table(data[key], f"{path}.{key}", base, column)
    kwargs["path"] = path
    if parent is not None:
        return replace(parent, **kwargs)
    return Material(**kwargs)


def _fraction(value, path: str, base: Path) -> float | Table:
    """A ply fraction: a number, or a table against the total thickness in mm."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return _table(value, path, base, "fraction", x_name="thickness")


def _layers(items, base: Path, material: Material) -> tuple[Ply, ...]:
    require(isinstance(items, list) and items, "layers", "expected an array of tables [[layers]]")
    plies = []
    for i, item in enumerate(items):
        p = f"layers[{i}]"
        check_keys(item, {"fraction", "tilt", "angle", "material"}, p)
        require("fraction" in item, f"{p}.fraction", "required: the ply's share of the thickness")
        kwargs = scalars(item, {"tilt": float, "angle": float}, p)
        kwargs["fraction"] = _fraction(item["fraction"], f"{p}.fraction", base)
        if "material" in item:
            kwargs["material"] = _material(item["material"], f"{p}.material", base, parent=material)
        plies.append(Ply(index=i, **kwargs))
    return tuple(plies)


def _model(data: dict) -> Model:
    p = "model"
    check_keys(data, {"fidelity", "kind", "size", "size_across", "cells_through_thickness", "degree", "cell",
                       "quadrature_degree"}, p)
    kwargs = scalars(data, {"fidelity": str, "kind": str, "size": float, "size_across": float,
                             "cells_through_thickness": int, "degree": int, "cell": str, "quadrature_degree": int}, p)
    return Model(**kwargs)


def _solver(data: dict) -> Solver:
    p = "solver"
    check_keys(data, {"method", "initial_step", "min_step", "max_step", "switch_step", "max_iterations",
                       "target_iterations", "rtol", "atol", "stol", "stress_predictor", "stability",
                       "petsc_options"}, p)
    kwargs = scalars(data, {"method": str, "initial_step": float, "min_step": float, "max_step": float,
                             "switch_step": float,
                             "max_iterations": int, "target_iterations": int, "rtol": float, "atol": float,
                             "stol": float,
                             "stress_predictor": str, "stability": str}, p)
    if "petsc_options" in data:
        options = data["petsc_options"]
        check_keys(options, set(options) if isinstance(options, dict) else set(), f"{p}.petsc_options")
        kwargs["petsc_options"] = tuple((str(k), str(v)) for k, v in options.items())
    return Solver(**kwargs)


def _output(data: dict) -> Output:
    p = "output"
    check_keys(data, {"every", "centerline", "centerline_points", "vtk", "pictures", "picture_field", "markers",
                       "checkpoint_every"}, p)
    kwargs = scalars(data, {"every": int, "centerline_points": int, "vtk": bool, "picture_field": str,
                            "checkpoint_every": int}, p)
    if "pictures" in data:
        pictures = data["pictures"]
        require(isinstance(pictures, list), f"{p}.pictures", "expected a list of temperatures or 'last'")
        kwargs["pictures"] = tuple(pictures)
    if "markers" in data:
        markers = data["markers"]
        require(isinstance(markers, list), f"{p}.markers", "expected a list of [x, y] points")
        kwargs["markers"] = tuple(point(m, f"{p}.markers[{i}]") for i, m in enumerate(markers))
    if "centerline" in data:
        line = data["centerline"]
        require(isinstance(line, list) and len(line) == 2, f"{p}.centerline", "expected [[x0, y0], [x1, y1]]")
        kwargs["centerline"] = (point(line[0], f"{p}.centerline[0]"), point(line[1], f"{p}.centerline[1]"))
    return Output(**kwargs)


def scene_from_dict(data: dict, base: Path = Path(".")) -> Scene:
    """Build a Scene from parsed TOML, checking every key and type."""
    sections = {"name", "geometry", "director", "layers", "material", "temperature", "supports", "model", "solver",
                "output", "gravity", "contact", "dynamics"}
    check_keys(data, sections, "")
    kwargs: dict[str, Any] = {}
    if "name" in data:
        kwargs["name"] = typed(data, "name", str, "")
    require("geometry" in data, "geometry", "required section [geometry] is missing")
    kwargs["geometry"] = _geometry(data["geometry"])
    material = _material(data.get("material", {}), "material", base)
    kwargs["material"] = material
    if "layers" in data:
        kwargs["layers"] = _layers(data["layers"], base, material)
        director = _director(data.get("director", {}))
        extra = set(data.get("director", {})) - {"in_plane", "profile"}
        require(not extra, f"director.{sorted(extra)[0]}" if extra else "director",
                 "with [[layers]], [director] holds only in_plane (each ply has its own tilt and angle)")
        require(director.profile in ("uniform", "layers") or "profile" not in data.get("director", {}),
                 "director.profile", "with [[layers]], expected no profile (or 'layers')")
        kwargs["director"] = replace(director, profile="layers")
    else:
        kwargs["director"] = _director(data.get("director", {}))
    if "temperature" in data:
        kwargs["temperature"] = temperature_from_dict(data["temperature"])
    if "supports" in data:
        check_keys(data["supports"], {"clamp"}, "supports")
        kwargs["supports"] = Supports(**scalars(data["supports"], {"clamp": str}, "supports"))
    readers = {"model": _model, "solver": _solver, "output": _output, "gravity": gravity_from_dict,
               "contact": contact_from_dict, "dynamics": dynamics_from_dict}
    for key, read in readers.items():
        if key in data:
            kwargs[key] = read(data[key])
    return Scene(**kwargs)


def describe(obj, indent: int = 0) -> str:
    """Readable multi-line dump of a (nested) dataclass, for `lcfilm check`."""
    pad = "  " * indent
    lines = []
    for f in fields(obj):
        if f.name in ("path", "index", "function"):
            continue
        value = getattr(obj, f.name)
        if hasattr(value, "__dataclass_fields__"):
            lines.append(f"{pad}{f.name}:")
            lines.append(describe(value, indent + 1))
        elif isinstance(value, tuple) and value and hasattr(value[0], "__dataclass_fields__"):
            for i, item in enumerate(value):
                lines.append(f"{pad}{f.name}[{i}]:")
                lines.append(describe(item, indent + 1))
        else:
            lines.append(f"{pad}{f.name} = {value!r}")
    return "\n".join(lines)
