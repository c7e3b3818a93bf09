"""Scene description: frozen, validated dataclasses and the TOML reader.

Every dataclass checks itself in ``__post_init__``; the TOML reader checks
keys and types and builds the same dataclasses, so a scene written in Python
and one read from a file go through the same validation. Errors are
:class:`SceneError` with the key's dotted path, what was found and what was
expected.

The sections live in modules of their own (``scene_geometry``, ``scene_material``,
``scene_temperature``, ``scene_loads``); this module holds the director, the
model, solver and output settings, the :class:`Scene` that joins them, and
re-exports the rest so that ``lcfilm.scene`` stays the one place to import from.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from .errors import SceneError, check_keys, finite, point, positive, require
from .geometry import Geometry, Thickness, geometry_from_dict
from .loads import Contact, Dynamics, Gravity, contact_from_dict, dynamics_from_dict, gravity_from_dict
from .material import Material, Ply, Table, layers_from_list, material_from_dict, read_csv_columns
from .overrides import Overrides, apply_overrides, naming_override, override_pairs
from .temperature import Temperature, temperature_from_dict

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = ["Contact", "Director", "Dynamics", "FIDELITIES", "Geometry", "Gravity", "InPlane", "MODEL_KINDS",
           "Material", "Model", "Output", "PICTURE_FIELDS", "Ply", "Scene", "SceneError", "Solver", "Supports", "Table",
           "Temperature", "Thickness", "describe", "read_csv_columns", "scene_from_dict"]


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


# --------------------------------------------------------------------------- loading, supports, model


@dataclass(frozen=True)
class Supports:
    clamp: str | None = None  # None: the scene's default, "x-min" (a ring: "none", it has no end to clamp)

    def __post_init__(self):
        require(self.clamp is None or self.clamp in ("x-min", "x-max", "x-both", "none"), "supports.clamp",
                 f"expected 'x-min', 'x-max', 'x-both' or 'none', got {self.clamp!r}")


FIDELITIES = ("fast", "balanced", "accurate")
# What a picture of the deformed film can be coloured by (post.pictures draws them).
PICTURE_FIELDS = ("curvature", "temperature", "tilt", "displacement", "ply", "gaussian_curvature")
MODEL_KINDS = ("auto", "3d", "section", "half", "shell")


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
    # The section's strain across the width: auto (by w² / (R h), plan.section), plane-stress or plane-strain.
    across: str = "auto"

    def __post_init__(self):
        require(self.across in ("auto", "plane-stress", "plane-strain"), "model.across",
                f"expected 'auto', 'plane-stress' or 'plane-strain', got {self.across!r}")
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
        if self.kind == "shell":
            self._check_shell()

    def _check_shell(self) -> None:
        """The shell meshes the outline alone (triangles; the plies are in its laminate integrals), so the
        solid models' keys for the mesh through the thickness and across a strip mean nothing to it."""
        shell = "model.kind = 'shell'"
        require(self.cells_through_thickness is None, "model.cells_through_thickness",
                f"{shell} integrates the plies exactly and has no cells through the thickness: expected it unset")
        require(self.cell == "hexahedron", "model.cell", f"{shell} meshes the outline with triangles: expected "
                "model.cell unset")
        require(self.across == "auto", "model.across", f"{shell} has no section: expected model.across unset")
        require(self.degree in (None, 2, 3), "model.degree", f"{shell}: expected 2 or 3 (its bending strain "
                f"is the displacement's second derivative, zero in a degree-1 cell), got {self.degree}")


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
    # direct: every Newton iteration assembles the Jacobian and factorises it. krylov: Newton–Krylov, GMRES on
    # the residual's finite-difference directional derivatives, preconditioned by the LU of an assembled
    # Jacobian that is refreshed only when GMRES slows (solver.py). auto: krylov for time steps of a model with
    # at least 3000 DOFs (below that an LU is cheap: measured), else direct.
    newton: str = "auto"  # auto | direct | krylov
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
        require(self.newton in ("auto", "direct", "krylov"), "solver.newton",
                 f"expected 'auto', 'direct' or 'krylov', got {self.newton!r}")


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
        for i, item in enumerate(self.pictures):
            ok = item in ("first", "last", "all") or (isinstance(item, (int, float)) and not isinstance(item, bool)
                                                      and math.isfinite(item))
            require(ok, f"output.pictures[{i}]", f"expected a temperature or 'first', 'last', 'all', got {item!r}")
        require(self.picture_field in PICTURE_FIELDS, "output.picture_field",
                 f"expected one of {', '.join(PICTURE_FIELDS)}, got {self.picture_field!r}")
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
        ring = self.geometry.shape == "ring"
        if self.supports.clamp is None:  # a strip scene becomes a ring by its shape alone
            object.__setattr__(self, "supports", replace(self.supports, clamp="none" if ring else "x-min"))
        if self.contact is not None and self.contact.points is None:
            # A ring has no corners to hold, and it rests stably only between two of the plate's points: on one
            # (a Lobatto point at a cell's corner) it is a faceted wheel on a vertex (fem.ring). The shell's
            # triangles have no Lobatto points.
            gauss = ring or self.model.kind == "shell"
            object.__setattr__(self, "contact", replace(self.contact, points="gauss" if gauss else "lobatto"))
        if ring and self.contact is not None:
            require(self.contact.plane == 0.0, "contact.plane", "a ring stands on the plane z = 0 (its point "
                    f"geometry.bottom there): expected 0, got {self.contact.plane!r}")
        if ring:
            require(self.supports.clamp == "none", "supports.clamp", f"a ring has no end to clamp: expected "
                    f"'none' (the default for a ring), got {self.supports.clamp!r}")
        if self.dynamics is not None:
            require(self.temperature.kind != "uniform" or self.temperature.start == self.temperature.end,
                    "temperature", "with [dynamics], the temperature is a function of time: expected kind = "
                    "'table' (time, value), a field, or a uniform one with start == end")
        else:
            require(self.temperature.kind != "table", "temperature.kind", "a table against time needs [dynamics]")
            require(self.solver.newton != "krylov", "solver.newton", "'krylov' is for time steps (it needs "
                    "[dynamics]): arc-length continuation works on the assembled Jacobian; expected 'auto' or "
                    "'direct'")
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
        self._check_temperature_units()
        if self.layers:
            # A scene numbers its own plies (their index names them in messages), and a stack of plies is the
            # director's profile: the plies carry the tilt and angle, [director] only the in-plane pattern.
            require(all(isinstance(p, Ply) for p in self.layers), "layers", "expected a tuple of Ply")
            if any(p.index != i for i, p in enumerate(self.layers)):
                object.__setattr__(self, "layers", tuple(replace(p, index=i) for i, p in enumerate(self.layers)))
            require(self.director.profile in ("uniform", "layers"), "director.profile",
                    f"with layers, the plies hold the profile: expected no profile (or 'layers'), got "
                    f"{self.director.profile!r}")
            if self.director.profile != "layers":
                object.__setattr__(self, "director", replace(self.director, profile="layers"))
            # Piecewise-linear fractions: their sum is linear between the union of breakpoints.
            breakpoints = sorted({h for p in self.layers for h in p.thickness_breakpoints}) or [1.0]
            for h in breakpoints:
                total = sum(p.fraction_at(h) for p in self.layers)
                where = f" at thickness {h:g} mm" if self.varying_ply_fractions else ""
                require(abs(total - 1.0) < 1e-9, "layers", f"expected ply fractions summing to 1{where}, "
                         f"got {total:.12g}")
        else:
            require(self.director.profile != "layers", "layers", "profile 'layers' needs [[layers]]")

    def _check_temperature_units(self) -> None:
        """A reference temperature in kelvin beside a programme in °C (20 °C written 293.15) would heat the film
        by 273 K: refused, naming the key."""
        low, high = self.temperature.span
        materials = [self.material] + [p.material for p in self.layers if p.material is not None]
        for material in materials:
            reference = material.reference_temperature
            celsius = reference - 273.15
            # 150 K above every temperature of the programme, and its start once 273.15 is taken off.
            if reference - high > 150.0 and abs(celsius - self.temperature.start) <= 30.0:
                raise SceneError(f"{material.path}.reference_temperature", f"{reference:g} reads as kelvin "
                                 f"({celsius:.6g} °C) beside the temperature programme's {low:g} to {high:g} °C: "
                                 f"lcfilm's temperatures are all °C; expected {celsius:.6g}")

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
    def from_toml(cls, filename: str | Path, overrides: Overrides | None = None,
                  fidelity: str | None = None) -> Scene:
        """The scene a file describes; ``overrides`` change its keys first (``{"temperature.plate": 80}``, or
        ``["temperature.plate=80"]`` as on the command line: see ``lcfilm.scene.overrides``), and the result is
        validated as the file is, an error naming the override that set the value. ``fidelity`` (the command
        line's ``--fidelity``) replaces ``[model] fidelity`` after them."""
        scene = cls._from_toml(Path(filename), overrides)
        if fidelity is None:
            return scene
        return replace(scene, model=replace(scene.model, fidelity=fidelity))

    @classmethod
    def _from_toml(cls, filename: Path, overrides: Overrides | None) -> Scene:
        try:
            text = filename.read_text(encoding="utf-8-sig")  # a byte-order mark, as some editors write, is read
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
        if overrides is None:
            return scene_from_dict(data, base=filename.parent)
        pairs = override_pairs(overrides)
        data = apply_overrides(data, pairs)
        try:
            return scene_from_dict(data, base=filename.parent)
        except SceneError as error:
            raise naming_override(error, pairs) from None


# --------------------------------------------------------------------------- dict → dataclasses

def _director(data: dict) -> Director:
    from .schema import read_scalars  # it imports this module's dataclasses

    p = "director"
    kwargs = read_scalars(data, p)
    if "in_plane" in data:
        q = f"{p}.in_plane"
        ip = read_scalars(data["in_plane"], q)
        if "center" in data["in_plane"]:
            ip["center"] = point(data["in_plane"]["center"], f"{q}.center")
        kwargs["in_plane"] = InPlane(**ip)
    return Director(**kwargs)


def _model(data: dict) -> Model:
    from .schema import read_scalars

    p = "model"
    return Model(**read_scalars(data, p))


def _solver(data: dict) -> Solver:
    from .schema import read_scalars

    p = "solver"
    kwargs = read_scalars(data, p)
    if "petsc_options" in data:
        options = data["petsc_options"]  # free-form: any key
        check_keys(options, set(options) if isinstance(options, dict) else set(), f"{p}.petsc_options")
        kwargs["petsc_options"] = tuple((str(k), str(v)) for k, v in options.items())
    return Solver(**kwargs)


def _output(data: dict) -> Output:
    from .schema import read_scalars

    p = "output"
    kwargs = read_scalars(data, p)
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
    from .schema import read_scalars

    kwargs: dict[str, Any] = read_scalars(data, "")
    require("geometry" in data, "geometry", "required section [geometry] is missing")
    kwargs["geometry"] = geometry_from_dict(data["geometry"])
    material = material_from_dict(data.get("material", {}), "material", base)
    kwargs["material"] = material
    if "layers" in data:
        kwargs["layers"] = layers_from_list(data["layers"], base, material)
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
        kwargs["supports"] = Supports(**read_scalars(data["supports"], "supports"))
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
