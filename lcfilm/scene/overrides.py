"""Overrides of a scene file's keys by dotted path (``--set temperature.plate=80``).

They are applied to the parsed TOML, before any dataclass is built, so an overridden scene is validated
exactly as a file is: an unknown key, a wrong type or an inadmissible value is refused with its path. A path
reaches into sections and inline tables (``dynamics.damping.mass``) and, by a whole-number index, into
arrays (``layers.0.tilt``, also written ``layers[0].tilt``); it cannot run through a value that is not a
table or an array, nor index past an array's end. A section that the file lacks is created
(``gravity.g=[0, 0, -9810]`` adds gravity).

On the command line a value is a TOML literal (``80``, ``1.0e-4``, ``[1.0, 2.0]``, ``true``, ``"x"``,
``{ mass = 5.0 }``), and text that is not one is taken as a plain string (``model.kind=section``).
"""

from __future__ import annotations

import copy
import json
import math
import re
from collections.abc import Iterable, Mapping
from typing import Any, Union

from .errors import SceneError

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = ["Overrides", "apply_overrides", "naming_override", "normalise_key", "override_pairs", "parse_assignment",
           "parse_value", "to_literal", "to_text"]

# A mapping {key: value} (Python values, used as they are), or an iterable of (key, value) pairs or of
# "KEY=VALUE" strings (values read as TOML literals, as on the command line); applied in order.
Overrides = Union[Mapping[str, Any], Iterable[Union[tuple[str, Any], str]]]

_INDEX = re.compile(r"\[(\d+)\]")
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def normalise_key(key: str, option: str = "overrides") -> str:
    """A dotted key with ``[i]`` written ``.i`` and no blanks around its parts; an empty part is refused
    (naming ``option``, where the key was given)."""
    if not isinstance(key, str):
        raise SceneError(option, f"expected a dotted key such as temperature.plate, got {key!r}")
    dotted = _INDEX.sub(r".\1", key.strip())
    parts = [part.strip() for part in dotted.split(".")]
    if not key.strip() or any(not part for part in parts):
        raise SceneError(option, f"expected a dotted key such as temperature.plate, got {key!r}")
    return ".".join(parts)


def parse_value(text: str) -> Any:
    """A command-line value: the TOML literal it is, else the plain string (blanks around it dropped)."""
    stripped = text.strip()
    try:
        parsed = tomllib.loads(f"value = {stripped}")
    except tomllib.TOMLDecodeError:
        return stripped
    return parsed["value"] if set(parsed) == {"value"} else stripped  # "1\nother = 2" is no single literal


def parse_assignment(text: str, option: str = "--set") -> tuple[str, Any]:
    """``KEY=VALUE`` as (normalised key, parsed value); a text without ``=`` or with an empty key is refused,
    naming ``option``."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise SceneError(option, f"expected KEY=VALUE (e.g. temperature.plate=80), got {text!r}")
    return normalise_key(key, option), parse_value(value)


def override_pairs(overrides: Overrides | None, option: str = "overrides") -> list[tuple[str, Any]]:
    """``overrides`` in any of its forms as (normalised key, value) pairs, in order."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        items: Iterable = overrides.items()
    elif isinstance(overrides, (str, bytes)):
        raise SceneError(option, f"expected a mapping or a list of KEY=VALUE strings, got the string {overrides!r}")
    else:
        items = overrides
    pairs = []
    for item in items:
        if isinstance(item, str):
            pairs.append(parse_assignment(item, option))
        elif isinstance(item, tuple) and len(item) == 2:
            pairs.append((normalise_key(item[0], option), item[1]))
        else:
            raise SceneError(option, f"expected (key, value) pairs or KEY=VALUE strings, got {item!r}")
    return pairs


def apply_overrides(data: dict, overrides: Overrides | None, option: str = "overrides") -> dict:
    """A copy of the parsed scene ``data`` with every override set (``data`` is left as it was)."""
    result = copy.deepcopy(data)
    for key, value in override_pairs(overrides, option):
        _assign(result, key, value)
    return result


def _assign(data: dict, key: str, value: Any) -> None:
    parts = key.split(".")
    node: Any = data
    for depth, part in enumerate(parts):
        here = ".".join(parts[:depth])
        last = depth == len(parts) - 1
        if isinstance(node, dict):
            if last:
                node[part] = copy.deepcopy(value)
                return
            if part not in node:
                if parts[depth + 1].isdigit():
                    raise SceneError(key, f"{_join(here, part)} is not in the scene: an index needs an array "
                                     "that the scene file has")
                node[part] = {}  # a section (or inline table) the file lacks
            child = node[part]
        else:  # a list: an array of tables or of values
            if not part.isdigit():
                raise SceneError(key, f"{here} is an array: expected a whole-number index (0 to {len(node) - 1}), "
                                 f"got {part!r}")
            index = int(part)
            if index >= len(node):
                raise SceneError(key, f"{here} has {len(node)} entries (indices 0 to {len(node) - 1}): no entry "
                                 f"{index} (an override changes entries, it adds none)")
            if last:
                node[index] = copy.deepcopy(value)
                return
            child = node[index]
        if not isinstance(child, (dict, list)):
            path = _join(here, part)
            raise SceneError(key, f"{path} is {_kind(child)} ({_show(child)}), not a table: it has no key "
                             f"{parts[depth + 1]!r}; set {path} itself to replace it (e.g. {path}={{ ... }})")
        node = child


def _join(here: str, part: str) -> str:
    return f"{here}.{part}" if here else part


def _show(value: Any) -> str:
    try:
        return to_literal(value)
    except SceneError:  # a TOML date, say
        return repr(value)


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    return f"a {type(value).__name__}"


def to_literal(value: Any) -> str:
    """A Python value as a TOML literal (what ``parse_value`` reads back as the same value)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # JSON's escapes are TOML basic-string escapes
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(to_literal(v) for v in value) + "]"
    if isinstance(value, Mapping):
        items = ", ".join(f"{k if _BARE_KEY.fullmatch(str(k)) else json.dumps(str(k))} = {to_literal(v)}"
                          for k, v in value.items())
        return "{ " + items + " }" if items else "{}"
    raise SceneError("overrides", f"{value!r} has no TOML literal: expected a number, string, boolean, "
                     "array or table")


def to_text(value: Any) -> str:
    """A value as a person writes it after ``KEY=``: a string bare, anything else as its TOML literal."""
    return value if isinstance(value, str) else to_literal(value)


def matching_override(path: str, pairs: list[tuple[str, Any]]) -> tuple[str, Any] | None:
    """The last override that set ``path`` (a SceneError's key, ``layers[0].tilt`` style too), a table
    above it or a key below it; None when ``path`` came from the file alone."""
    try:
        path = normalise_key(path)
    except SceneError:
        return None
    for key, value in reversed(pairs):
        if key == path or key.startswith(path + ".") or path.startswith(key + "."):
            return key, value
    return None


def naming_override(error: SceneError, pairs: list[tuple[str, Any]]) -> SceneError:
    """``error`` saying which override set the value it is about (the file's own values are not overrides)."""
    match = matching_override(error.path, pairs)
    if match is None:
        return error
    key, value = match
    return SceneError(error.path, f"{error.message} (set by the override {key}={to_text(value)})")
