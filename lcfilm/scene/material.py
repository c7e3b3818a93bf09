"""The film's material and its plies: ``[material]``, ``[[layers]]``, and the piecewise-linear
tables (against temperature or thickness) they take, inline or from CSV files."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from .errors import SceneError, check_keys, finite, positive, require, typed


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
    try:
        return _read_csv_columns(filename, columns, path)
    except UnicodeDecodeError as error:
        raise SceneError(path, f"CSV {filename.name}: expected UTF-8 text, found byte "
                         f"0x{error.object[error.start]:02x} at offset {error.start}") from None


def _read_csv_columns(filename: Path, columns: tuple[str, ...], path: str) -> dict[str, tuple[float, ...]]:
    with open(filename, newline="", encoding="utf-8-sig") as handle:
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


def table_from_value(value, path: str, base: Path, column: str, x_name: str = "temperature") -> Table:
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


# The tables' default CSV columns (a modulus table's column is named after the modulus it replaces).
_TABLE_COLUMNS = {"strain_parallel": "strain_parallel", "strain_perpendicular": "strain_perpendicular",
                  "modulus_parallel": "E_parallel", "modulus_perpendicular": "E_perpendicular"}


def material_from_dict(data: dict, path: str, base: Path, parent: Material | None = None) -> Material:
    from .schema import field_name, read_scalars  # it imports this module's dataclasses

    kwargs: dict[str, Any] = read_scalars(data, "material", path)
    for key, column in _TABLE_COLUMNS.items():
        if key in data:
            kwargs[field_name("material", key)] = table_from_value(data[key], f"{path}.{key}", base, column)
    kwargs["path"] = path
    if parent is not None:
        return replace(parent, **kwargs)
    return Material(**kwargs)


def _fraction(value, path: str, base: Path) -> float | Table:
    """A ply fraction: a number, or a table against the total thickness in mm."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return table_from_value(value, path, base, "fraction", x_name="thickness")


def layers_from_list(items, base: Path, material: Material) -> tuple[Ply, ...]:
    from .schema import allowed, read_scalars

    require(isinstance(items, list) and items, "layers", "expected an array of tables [[layers]]")
    plies = []
    for i, item in enumerate(items):
        p = f"layers[{i}]"
        check_keys(item, allowed("layers"), p)
        require("fraction" in item, f"{p}.fraction", "required: the ply's share of the thickness")
        kwargs = read_scalars(item, "layers", p)
        kwargs["fraction"] = _fraction(item["fraction"], f"{p}.fraction", base)
        if "material" in item:
            kwargs["material"] = material_from_dict(item["material"], f"{p}.material", base, parent=material)
        plies.append(Ply(index=i, **kwargs))
    return tuple(plies)
