"""The scene file's schema: one table per TOML section (key, dataclass field, type, unit, description).

The readers take their allowed keys, the types of their simple scalars and the renames from TOML key to
dataclass field (``from`` → ``start_point``, ``damping.mass`` → ``damping_mass``) from here; defaults are
read from the dataclasses themselves. ``python -m lcfilm.scene.schema`` prints the reference page
(``docs/scene-reference.md``); a test keeps the checked-in page equal to it.

The readers import this module inside their functions (it imports their dataclasses).
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

from .errors import check_keys, typed
from .geometry import Geometry, Thickness
from .loads import Contact, Dynamics, Gravity
from .material import Material, Ply
from .scene import PICTURE_FIELDS, Director, InPlane, Model, Output, Scene, Solver, Supports
from .temperature import Temperature

# Kinds read by `read_scalars` (with `errors.typed`); every other kind has a reader of its own.
SCALAR_KINDS = {"number": float, "integer": int, "string": str, "boolean": bool}
NO_DEFAULT = "—"  # an unset optional key (its description says what that means), or no unit


@dataclass(frozen=True)
class Key:
    """A TOML key: its name in the file, the dataclass field it sets (None: a sub-table spread over several
    fields), its type as the user writes it, its unit and one line on what it does."""

    toml: str
    field: str | None
    kind: str
    unit: str
    doc: str
    required: bool = False


@dataclass(frozen=True)
class Section:
    """A TOML section (``path`` dotted, "" for the top level) and the dataclass its keys set."""

    path: str
    cls: type
    keys: tuple[Key, ...]
    doc: str
    array: bool = False  # an array of tables, [[path]]
    free_form: bool = False  # any key is allowed (no schema of its own)

    @property
    def heading(self) -> str:
        if not self.path:
            return "Top level"
        return f"[[{self.path}]]" if self.array else f"[{self.path}]"

    def key(self, toml: str) -> Key:
        return next(k for k in self.keys if k.toml == toml)


def _k(toml, kind, unit, doc, field=..., required=False) -> Key:
    return Key(toml, toml if field is ... else field, kind, unit, doc, required)


_STRING = "string"
_NUMBER = "number"
_INTEGER = "integer"
_POINT = "[x, y]"
_TABLE = "table"
_BOOLEAN = "boolean"

SECTIONS: tuple[Section, ...] = (
    Section("", Scene, (
        _k("name", _STRING, "", "the scene's name, used in results and messages"),
        _k("geometry", _TABLE, "", "the film's outline and thickness: see [geometry]", required=True),
        _k("director", _TABLE, "", "the director's through-thickness profile and in-plane pattern: see [director]"),
        _k("layers", "array of tables", "", "a stack of plies instead of a continuous profile: see [[layers]]"),
        _k("material", _TABLE, "", "the film's material: see [material]"),
        _k("temperature", _TABLE, "", "the temperature programme: see [temperature]"),
        _k("supports", _TABLE, "", "how the film is held: see [supports]"),
        _k("model", _TABLE, "", "discretisation: see [model]"),
        _k("solver", _TABLE, "", "continuation and Newton settings: see [solver]"),
        _k("output", _TABLE, "", "what is written: see [output]"),
        _k("gravity", _TABLE, "", "a body force; absent: none. See [gravity]"),
        _k("contact", _TABLE, "", "a rigid plate the film may touch; absent: none. See [contact]"),
        _k("dynamics", _TABLE, "", "inertia and time steps; absent: quasi-static. See [dynamics]"),
    ), "Keys at the top of the file, outside any section; every other key belongs to one of these sections."),
    Section("geometry", Geometry, (
        _k("shape", _STRING, "", "the outline: rectangle, polygon, disk or sector; or ring (a strip closed on itself)"),
        _k("length", _NUMBER, "mm", "rectangle: x runs from 0 to length; ring: the strip's length, its circumference"),
        _k("width", _NUMBER, "mm", "rectangle and ring: y runs from -width/2 to width/2"),
        _k("vertices", "list of [x, y]", "mm", "polygon: its corners in order (at least three, no edges crossing)"),
        _k("radius", _NUMBER, "mm", "disk and sector: the radius (centre, or apex, at the origin)"),
        _k("angle", _NUMBER, "degrees", "sector: its opening angle from the x axis, in (0, 360)"),
        _k("bottom", _NUMBER, "mm", "ring: the arc length from the joint of the point placed on the plate, in "
           "[0, length) (default: length / 2)"),
        _k("joint", _STRING, "", "ring: how its thick end (x = 0) joins its thin end (x = length), the bottom face "
           "continuous: bonded (the only joint for now)"),
        _k("thickness", "number or table", "mm", "h(x, y): a number (uniform) or a table, see [geometry.thickness]",
           required=True),
    ), "The film's reference outline in the plane z = 0, and its thickness."),
    Section("geometry.thickness", Thickness, (
        _k("kind", _STRING, "", "uniform, linear (between two points) or radial (about a centre)"),
        _k("value", _NUMBER, "mm", "uniform: the thickness (required for it)"),
        _k("start", _NUMBER, "mm", "linear: the thickness at `from` (required for it)"),
        _k("end", _NUMBER, "mm", "linear: the thickness at `to` (required for it)"),
        _k("from", _POINT, "mm", "linear: where the thickness is `start` (required for it)", field="start_point"),
        _k("to", _POINT, "mm", "linear: where it is `end`, held beyond both points (required for it)",
           field="end_point"),
        _k("center", _POINT, "mm", "radial: where the thickness is `inner`"),
        _k("inner", _NUMBER, "mm", "radial: the thickness at `center` (required for it)"),
        _k("outer", _NUMBER, "mm", "radial: the thickness at `radius` and beyond (required for it)"),
        _k("radius", _NUMBER, "mm", "radial: the distance from `center` where it reaches `outer` (required for it)"),
    ), "A thickness that varies over the film, written inline in [geometry] as "
       "`thickness = { kind = \"linear\", start = 0.05, end = 0.02, from = [0, 0], to = [20, 0] }`; "
       "a bare number `thickness = 0.05` is uniform."),
    Section("director", Director, (
        _k("profile", _STRING, "", "through the thickness: uniform, splay or twist ([[layers]]: layers, or none)"),
        _k("tilt", _NUMBER, "degrees", "uniform: the tilt out of the plane, in [-90, 90] (90 = homeotropic)"),
        _k("angle", _NUMBER, "degrees", "uniform: the angle in the plane, from x"),
        _k("tilt_bottom", _NUMBER, "degrees", "splay: the tilt at the bottom face"),
        _k("tilt_top", _NUMBER, "degrees", "splay: the tilt at the top face"),
        _k("angle_bottom", _NUMBER, "degrees", "twist: the in-plane angle at the bottom face"),
        _k("angle_top", _NUMBER, "degrees", "twist: the in-plane angle at the top face"),
        _k("in_plane", _TABLE, "", "a rotation of the director about z by γ(x, y): see [director.in_plane]"),
    ), "The liquid-crystal director through the thickness, bottom to top. With [[layers]] the plies hold the "
       "profile and [director] holds only `in_plane` (and `profile = \"layers\"`, or none)."),
    Section("director.in_plane", InPlane, (
        _k("pattern", _STRING, "", "γ(x, y): uniform, azimuthal or radial"),
        _k("angle", _NUMBER, "degrees", "uniform: γ, from x; azimuthal and radial: an offset added to the pattern"),
        _k("center", _POINT, "mm", "azimuthal and radial: the pattern's centre"),
    ), "Rotates the whole profile about z by γ(x, y)."),
    Section("layers", Ply, (
        _k("fraction", "number or table", "—",
           "the ply's share of the local thickness, in (0, 1]; or a table against the total thickness "
           "`{ thickness = [...], value = [...] }` (mm) or a CSV file; the plies' shares sum to 1",
           required=True),
        _k("tilt", _NUMBER, "degrees", "the ply's director tilt out of the plane, in [-90, 90]"),
        _k("angle", _NUMBER, "degrees", "the ply's director angle in the plane, from x"),
        _k("material", _TABLE, "", "keys of [material] that differ in this ply; unset: the scene's [material]"),
    ), "A stack of plies, bottom to top, one `[[layers]]` table each, instead of a continuous [director] profile.",
        array=True),
    Section("material", Material, (
        _k("E_parallel", _NUMBER, "MPa", "Young's modulus along the director"),
        _k("E_perpendicular", _NUMBER, "MPa", "Young's modulus across the director"),
        _k("nu_parallel", _NUMBER, "—", "Poisson's ratio, ∥–⊥ (bounded by positive-definite stiffness)"),
        _k("nu_perpendicular", _NUMBER, "—", "Poisson's ratio in the plane across the director, in (-1, 1)"),
        _k("G_parallel", _NUMBER, "MPa",
           "shear modulus ∥–⊥; unset: E∥ E⊥ / (E∥ + E⊥ + 2 ν∥ E⊥), = E/(2(1+ν)) when isotropic"),
        _k("alpha_parallel", _NUMBER, "1/K", "thermal expansion along the director"),
        _k("alpha_perpendicular", _NUMBER, "1/K", "thermal expansion across the director"),
        _k("reference_temperature", _NUMBER, "°C", "where the film is stress-free and flat"),
        _k("density", _NUMBER, "tonne/mm³", "mass density (for gravity and inertia)"),
        _k("strain_parallel", "table or CSV file", "—",
           "ε∥(T) replacing alpha_parallel: `{ temperature = [...], value = [...] }` (°C), a CSV file name, "
           "or `{ file = ..., column = ... }`; with strain_perpendicular"),
        _k("strain_perpendicular", "table or CSV file", "—", "ε⊥(T) replacing alpha_perpendicular, likewise"),
        _k("modulus_parallel", "table or CSV file", "MPa",
           "E∥(T) replacing E_parallel, likewise (CSV column E_parallel); with modulus_perpendicular"),
        _k("modulus_perpendicular", "table or CSV file", "MPa",
           "E⊥(T) replacing E_perpendicular, likewise (CSV column E_perpendicular)"),
    ), "The film's material. The same keys make a ply's `material` table (`layers[].material`), which "
       "changes only the keys it sets. CSV files are named relative to the scene file and have a header row."),
    Section("temperature", Temperature, (
        _k("kind", _STRING, "", "uniform, table, gradient, hot-plate or heat-exchange"),
        _k("start", _NUMBER, "°C",
           "uniform: the first temperature of the continuation; gradient: the temperature at `from`"),
        _k("end", _NUMBER, "°C", "uniform: the last one (= start: one static solve); gradient: at `to`"),
        _k("time", "list of numbers", "s", "table: increasing times from 0 (needs [dynamics])"),
        _k("value", "list of numbers", "°C", "table: the uniform temperature at those times, linear between"),
        _k("from", _POINT, "mm", "gradient: the point at `start` (required for it)", field="from_point"),
        _k("to", _POINT, "mm", "gradient: the point at `end`, held beyond both (required for it)",
           field="to_point"),
        _k("plate", "number or { time = [...], value = [...] }", "°C",
           "hot-plate and heat-exchange: the plate's temperature (required for them), or a table of it in time "
           "(s, from 0; linear between, held after the last)"),
        _k("far", _NUMBER, "°C", "hot-plate: the temperature `distance` from the contact region (required for it)"),
        _k("distance", _NUMBER, "mm", "hot-plate: where the temperature reaches `far` (required for it)"),
        _k("gap", _NUMBER, "mm", "hot-plate: how close to the plate a point touches it; unset: 0.001"),
        _k("rise_time", _NUMBER, "s", "hot-plate: switch the rule on linearly over this time; unset: at once"),
        _k("lag", _NUMBER, "s", "hot-plate: the time constant each cell follows the rule with; unset: none"),
        _k("air", _NUMBER, "°C", "heat-exchange: the air's temperature (required for it)"),
        _k("initial", _NUMBER, "°C", "heat-exchange: the film's temperature at the start (required for it)"),
        _k("specific_heat", _NUMBER, "J/kg/K", "heat-exchange: the film's specific heat (SI)"),
        _k("air_conductivity", _NUMBER, "W/m/K", "heat-exchange: the air's thermal conductivity (SI)"),
        _k("air_film_coefficient", _NUMBER, "W/m²/K", "heat-exchange: the heat transfer coefficient to the air (SI)"),
        _k("air_gap", _NUMBER, "m", "heat-exchange: the air gap g0 under a film in contact (SI)"),
    ), "The film's temperature. A table, hot-plate and heat-exchange temperature derives its start and end "
       "(they may not be given); hot-plate and heat-exchange need [contact] and [dynamics]."),
    Section("temperature.plate", Temperature, (
        _k("time", "list of numbers", "s", "increasing times from 0", field="plate_time"),
        _k("value", "list of numbers", "°C", "the plate's temperature at those times, linear between, held after "
           "the last", field="plate_value"),
    ), "hot-plate and heat-exchange: a plate whose temperature follows a table in time (raised or cooled during "
       "the run), usually inline: `plate = { time = [0, 4, 5], value = [72, 72, 90] }`; `plate` is then its "
       "first value."),
    Section("supports", Supports, (
        _k("clamp", _STRING, "", "x-min, x-max, x-both or none (none: only rigid motion is removed); default "
           "x-min, a ring's none"),
    ), "How the film is held."),
    Section("model", Model, (
        _k("fidelity", _STRING, "", "fast, balanced or accurate: the defaults of the keys below"),
        _k("kind", _STRING, "", "auto (the cheapest the scene allows; the shell for a film too slender for "
           "the solid models), 3d, section, half or shell"),
        _k("size", _NUMBER, "mm", "in-plane cell size (along a rectangle's length; the shell's triangles); "
           "unset: from the fidelity"),
        _k("size_across", _NUMBER, "mm", "rectangles: the cell size across the width (the shell: a strip's "
           "structured triangles); unset: from the fidelity"),
        _k("cells_through_thickness", _INTEGER, "—",
           "per ply (layers) or in total; unset: from the fidelity (1 for a film uniform through it). Not "
           "the shell's: it integrates each ply exactly (a continuous profile in 48 plies)"),
        _k("degree", _INTEGER, "—", "the displacement's polynomial degree, 1, 2 or 3 (the shell: 2 or 3); "
           "unset: from the fidelity (3)"),
        _k("cell", _STRING, "", "the solid models' cells: hexahedron or tetrahedron (the shell's are triangles)"),
        _k("quadrature_degree", _INTEGER, "—", "the forms' quadrature degree; unset: 2 × degree"),
        _k("across", _STRING, "", "the section's strain across the width: auto (plane strain once w² > 50 R h, "
           "R the natural radius), plane-stress or plane-strain"),
    ), "The discretisation: `fidelity` picks defaults, explicit keys override them."),
    Section("solver", Solver, (
        _k("method", _STRING, "", "auto (steps, then arc-length at a limit point), steps or arc-length"),
        _k("initial_step", _NUMBER, "K", "the first temperature step"),
        _k("min_step", _NUMBER, "K", "the smallest temperature step before giving up"),
        _k("max_step", _NUMBER, "K", "the largest temperature step"),
        _k("switch_step", _NUMBER, "K", "auto: the temperature step below which arc-length takes over"),
        _k("max_iterations", _INTEGER, "—", "Newton iterations allowed per step"),
        _k("target_iterations", _INTEGER, "—", "Newton iterations a step is sized for"),
        _k("rtol", _NUMBER, "—", "Newton's relative residual tolerance"),
        _k("atol", _NUMBER, "N", "Newton's absolute residual tolerance"),
        _k("stol", _NUMBER, "—", "converged also when the Newton update is this small relative to the displacement"),
        _k("stress_predictor", _STRING, "", "mixed (MIP Newton) or displacement (plain Newton)"),
        _k("stability", _STRING, "", "auto, on or off: the tangent's inertia and branch switching at bifurcations"),
        _k("newton", _STRING, "", "auto, direct or krylov (Newton–Krylov, time steps only)"),
        _k("petsc_options", _TABLE, "", "options passed on to PETSc: see [solver.petsc_options]"),
    ), "Continuation in temperature (or time) and the Newton solves."),
    Section("solver.petsc_options", Solver, (), "Free-form: every `key = value` (e.g. `ksp_type = \"preonly\"`) "
            "is set as a PETSc option of the Newton solver, over lcfilm's own (both as strings).", free_form=True),
    Section("output", Output, (
        _k("every", _INTEGER, "—", "write the film every this many steps (and at the last)"),
        _k("centerline", "[[x0, y0], [x1, y1]]", "mm", "the reference line written to centerline.csv; "
           "unset: along x through the outline's middle"),
        _k("centerline_points", _INTEGER, "—", "points along the centerline, at least 3"),
        _k("vtk", _BOOLEAN, "—", "write VTU frames of the deformed film"),
        _k("pictures", "list of numbers or strings", "°C",
           "PNGs after the run: frames by temperature (the nearest written), or first, last, all"),
        _k("picture_field", _STRING, "", "what colours them: " + ", ".join(PICTURE_FIELDS)),
        _k("markers", "list of [x, y]", "mm", "reference points tracked at mid-thickness every step"),
        _k("checkpoint_every", _INTEGER, "—", "dynamics: steps between restart checkpoints"),
    ), "What the run writes besides summary.json."),
    Section("gravity", Gravity, (
        _k("g", "[gx, gy, gz]", "mm/s²", "the acceleration of gravity (9810 mm/s² is standard)"),
    ), "A body force ρ g; absent: none."),
    Section("contact", Contact, (
        _k("plane", _NUMBER, "mm", "the rigid plate z = plane that any part of the film's surface may touch"),
        _k("friction", _NUMBER, "—", "regularised Coulomb coefficient μ (> 0 needs [dynamics]); 0: frictionless"),
        _k("penalty", "number or string", "N/mm³", "the contact penalty, or auto (from the film's stiffness)"),
        _k("slip_speed", _NUMBER, "mm/s", "friction: slip faster than this meets the full μ p"),
        _k("points", _STRING, "", "where the plate pushes on a facet: lobatto (includes its edges) or gauss; "
           "default lobatto, a ring's and the shell's gauss"),
    ), "A rigid plate, enforced by a penalty; absent: none."),
    Section("dynamics", Dynamics, (
        _k("end_time", _NUMBER, "s", "the run's duration"),
        _k("time_step", _NUMBER, "s", "the first time step"),
        _k("max_step", _NUMBER, "s", "the largest time step; unset: time_step (fixed steps)"),
        _k("min_step", _NUMBER, "s", "the smallest time step before giving up; unset: time_step / 10⁴"),
        _k("rho_infinity", _NUMBER, "—", "generalized-α spectral radius at infinite frequency, in [0, 1]"),
        _k("damping", _TABLE, "", "Rayleigh damping: see [dynamics.damping]", field=None),
        _k("step_error", _NUMBER, "—",
           "adaptive steps with rho_infinity < 1: the local error allowed, relative to the film's size (√area)"),
        _k("predictor", _STRING, "", "where a step's Newton starts: previous (the last converged state), velocity "
           "(its constant-velocity extrapolation) or auto (the one of the two with the smaller residual)"),
    ), "Inertia, integrated in time by generalized-α; absent: quasi-static."),
    Section("dynamics.damping", Dynamics, (
        _k("mass", _NUMBER, "1/s", "Rayleigh's mass-proportional coefficient", field="damping_mass"),
        _k("stiffness", _NUMBER, "s", "Rayleigh's stiffness-proportional coefficient", field="damping_stiffness"),
    ), "Rayleigh damping, usually inline: `damping = { mass = 0.0, stiffness = 0.0 }`."),
)

SECTION = {s.path: s for s in SECTIONS}


# --------------------------------------------------------------------------- for the readers


def allowed(path: str) -> set[str]:
    """The TOML keys section ``path`` accepts."""
    return {k.toml for k in SECTION[path].keys}


def read_scalars(data: dict, path: str, where: str | None = None) -> dict:
    """Check ``data``'s keys against section ``path`` (an unknown key is an error), then return its simple
    scalars, type-checked, as dataclass field kwargs. ``where`` names the section in messages (default
    ``path``; e.g. ``layers[2]`` for ``layers``)."""
    where = path if where is None else where
    check_keys(data, allowed(path), where)
    return {k.field: typed(data, k.toml, SCALAR_KINDS[k.kind], where) for k in SECTION[path].keys
            if k.kind in SCALAR_KINDS and k.toml in data}


def field_name(path: str, toml: str) -> str:
    """The dataclass field a TOML key sets."""
    return SECTION[path].key(toml).field


# --------------------------------------------------------------------------- defaults and the page


def dataclass_default(cls: type, name: str):
    """A dataclass field's default (its default_factory called), or dataclasses.MISSING."""
    f = {f.name: f for f in dataclasses.fields(cls)}[name]
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def toml_literal(value) -> str:
    """A Python default as the user would write it in TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return re.sub(r"e([+-]?)0*(\d)", r"e\1\2", repr(value))
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(toml_literal(v) for v in value) + "]"
    if dataclasses.is_dataclass(value):
        return "{}"  # the section's own defaults
    raise TypeError(f"no TOML literal for {value!r}")


def default_text(section: Section, key: Key) -> str:
    """The default column: "required", "—" (unset), or the default's TOML literal."""
    if key.required:
        return "required"
    if key.field is None:
        return "{}"  # a sub-table: its keys' defaults
    value = dataclass_default(section.cls, key.field)
    if value is None or (value == () and key.kind == "array of tables"):
        return NO_DEFAULT
    if value == () and key.kind == _TABLE:
        return "{}"
    return toml_literal(value)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


INTRO = ("Every section and key of a scene file (TOML), as generated from the readers' schema "
         "(`lcfilm/scene/schema.py`): its type as written in TOML, its default, its unit and what it does. "
         "A key marked \"required\" must be given; \"—\" as a default means unset (the description says what "
         "that does), and `{}` a table whose keys take their own defaults. Any other key is an error. Units: "
         "lengths mm, stresses MPa, times s, temperatures °C (differences K), density tonne/mm³, accelerations "
         "mm/s²; the heat-exchange inputs are SI, as their units say. Angles are in degrees.")


def page() -> str:
    """The reference page (markdown)."""
    lines = ["# Scene file reference", "", INTRO]
    for section in SECTIONS:
        lines += ["", f"## {section.heading}", "", section.doc, "",
                  "| key | type | default | unit | description |", "| --- | --- | --- | --- | --- |"]
        if section.free_form:
            lines.append("| *any* | string, number or boolean | — | — | a PETSc option and its value |")
        for key in section.keys:
            default = default_text(section, key)
            if default not in ("required", NO_DEFAULT):
                default = f"`{default}`"
            lines.append(f"| `{key.toml}` | {_cell(key.kind)} | {_cell(default)} | {key.unit or NO_DEFAULT} | "
                         f"{_cell(key.doc)} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(page(), end="")
