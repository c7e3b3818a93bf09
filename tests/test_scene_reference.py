"""The scene schema (lcfilm/scene/schema.py) against the readers, the dataclasses and docs/scene-reference.md."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import pytest

from lcfilm.scene import SceneError, scene_from_dict
from lcfilm.scene.schema import NO_DEFAULT, SCALAR_KINDS, SECTIONS, dataclass_default, default_text, page

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]

PAGE = Path(__file__).resolve().parents[1] / "docs" / "scene-reference.md"
API_ONLY = {"path", "index", "function"}  # dataclass fields of the Python API, not TOML keys
BASE = {"geometry": {"thickness": 0.05}}
UNKNOWN = "zz_unknown"
READ = [s for s in SECTIONS if not s.free_form]


def test_checked_in_page_is_the_generated_one():
    assert PAGE.read_text(encoding="utf-8") == page(), (
        "docs/scene-reference.md is out of date: regenerate it with "
        "`.venv/bin/python -m lcfilm.scene.schema > docs/scene-reference.md`")


def _with(path: str, value):
    """A minimal scene holding ``value`` as section ``path`` (a dict or, for [[layers]], its one ply)."""
    data = copy.deepcopy(BASE)
    if not path:
        data.update(value)
        return data, ""
    parts = path.split(".")
    where = data
    for part in parts[:-1]:
        where = where.setdefault(part, {})
    if parts == ["layers"]:
        where["layers"] = [{"fraction": 1.0, **value}]
        return data, "layers[0]"
    where[parts[-1]] = value
    return data, path


@pytest.mark.parametrize("section", READ, ids=lambda s: s.path or "top")
def test_reader_accepts_exactly_the_schema_keys(section):
    data, where = _with(section.path, {UNKNOWN: 1})
    with pytest.raises(SceneError) as info:
        scene_from_dict(data)
    expected = ", ".join(sorted(k.toml for k in section.keys))
    assert info.value.path == (f"{where}.{UNKNOWN}" if where else UNKNOWN)
    assert str(info.value).endswith(f"unknown key; expected one of: {expected}")


def test_a_ply_material_takes_the_material_keys():
    data, _ = _with("layers", {"material": {UNKNOWN: 1}})
    with pytest.raises(SceneError) as info:
        scene_from_dict(data)
    material = next(s for s in SECTIONS if s.path == "material")
    assert info.value.path == f"layers[0].material.{UNKNOWN}"
    assert str(info.value).endswith(", ".join(sorted(k.toml for k in material.keys)))


def test_petsc_options_are_free_form():
    data, _ = _with("solver.petsc_options", {"ksp_type": "preonly", UNKNOWN: 1})
    assert dict(scene_from_dict(data).solver.petsc_options) == {"ksp_type": "preonly", UNKNOWN: "1"}


@pytest.mark.parametrize("section", READ, ids=lambda s: s.path or "top")
def test_scalars_are_type_checked_under_their_toml_name(section):
    for key in section.keys:
        if key.kind not in SCALAR_KINDS:
            continue
        wrong = "text" if key.kind != "string" else 1.5
        data, where = _with(section.path, {key.toml: wrong})
        with pytest.raises(SceneError) as info:
            scene_from_dict(data)
        assert info.value.path == (f"{where}.{key.toml}" if where else key.toml)
        assert "expected" in str(info.value) and repr(wrong) in str(info.value)


def test_renamed_keys_reach_their_fields():
    data = {"geometry": {"thickness": {"kind": "linear", "start": 0.05, "end": 0.02, "from": [1, 0], "to": [9, 0]}},
            "temperature": {"kind": "gradient", "from": [0, 0], "to": [5, 0], "start": 20.0, "end": 60.0},
            "dynamics": {"end_time": 1.0, "damping": {"mass": 2.0, "stiffness": 3.0}}}
    scene = scene_from_dict(data)
    assert scene.geometry.thickness.start_point == (1.0, 0.0) and scene.geometry.thickness.end_point == (9.0, 0.0)
    assert scene.temperature.from_point == (0.0, 0.0) and scene.temperature.to_point == (5.0, 0.0)
    assert (scene.dynamics.damping_mass, scene.dynamics.damping_stiffness) == (2.0, 3.0)


@pytest.mark.parametrize("section", SECTIONS, ids=lambda s: s.path or "top")
def test_schema_fields_are_dataclass_fields(section):
    names = {f.name for f in dataclasses.fields(section.cls)}
    for key in section.keys:
        assert key.field is None or key.field in names, f"{section.path}.{key.toml}: no field {key.field!r}"
        assert key.field not in API_ONLY


def test_every_dataclass_field_is_a_key_or_python_only():
    covered: dict[type, set] = {}
    for section in SECTIONS:
        covered.setdefault(section.cls, set()).update(k.field for k in section.keys if k.field)
    for cls, fields in covered.items():
        missing = {f.name for f in dataclasses.fields(cls)} - fields - API_ONLY
        assert not missing, f"{cls.__name__}: fields {sorted(missing)} have no TOML key in the schema"


def _as_toml(value):
    if isinstance(value, tuple):
        return [_as_toml(v) for v in value]
    if dataclasses.is_dataclass(value):
        return {}
    return value


@pytest.mark.parametrize("section", SECTIONS, ids=lambda s: s.path or "top")
def test_default_shown_is_the_dataclass_default(section):
    for key in section.keys:
        shown = default_text(section, key)
        if key.field is None:
            assert shown == "{}"
            continue
        default = dataclass_default(section.cls, key.field)
        if key.required:
            assert shown == "required"
            continue
        assert default is not dataclasses.MISSING, f"{section.path}.{key.toml}: no default, so required"
        if shown == NO_DEFAULT:
            assert default is None or default == ()
            continue
        value = tomllib.loads(f"v = {shown}")["v"]
        expected = {} if default == () and key.kind == "table" else _as_toml(default)  # petsc_options: pairs
        assert value == expected and type(value) is type(expected), f"{section.path}.{key.toml}: {shown}"


def test_an_empty_section_reads_as_the_defaults():
    scene = scene_from_dict(copy.deepcopy(BASE))
    for name in ("director", "material", "temperature", "supports", "model", "solver", "output"):
        data, _ = _with(name, {})
        assert getattr(scene_from_dict(data), name) == getattr(scene, name)
