"""Checks shared by the scene's dataclasses and its TOML reader.

Every error is a :class:`SceneError` naming the dotted key that is wrong,
what was found and what was expected.
"""

from __future__ import annotations

import math


class SceneError(ValueError):
    """An invalid scene; ``path`` is the dotted key that is wrong."""

    def __init__(self, path: str, message: str):
        self.path, self.message = path, message
        super().__init__(f"{path}: {message}" if path else message)

    def __reduce__(self):  # sent between ranks (parallel.on_rank_zero) as what it was made of
        return type(self), (self.path, self.message)


def require(condition: bool, path: str, message: str) -> None:
    if not condition:
        raise SceneError(path, message)


def positive(value: float, path: str) -> None:
    require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0, path,
            f"expected a positive number, got {value!r}")


def finite(value: float, path: str) -> None:
    require(isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value), path,
            f"expected a finite number, got {value!r}")


def point(value, path: str) -> tuple[float, float]:
    require(isinstance(value, (list, tuple)) and len(value) == 2, path, f"expected [x, y], got {value!r}")
    for i, v in enumerate(value):
        finite(v, f"{path}[{i}]")
    return (float(value[0]), float(value[1]))


_TYPES = {float: (int, float), int: (int,), str: (str,), bool: (bool,)}


def check_keys(data: dict, allowed, path: str) -> None:
    require(isinstance(data, dict), path or "scene", f"expected a table, got {type(data).__name__}")
    for key in data:
        if key not in allowed:
            where = f"{path}.{key}" if path else key
            raise SceneError(where, f"unknown key; expected one of: {', '.join(sorted(allowed))}")


def typed(data: dict, key: str, kind, path: str, default=None):
    if key not in data:
        return default
    value = data[key]
    where = f"{path}.{key}" if path else key
    ok = isinstance(value, _TYPES[kind]) and not (kind is not bool and isinstance(value, bool))
    require(ok, where, f"expected {kind.__name__ if kind is not float else 'a number'}, got {value!r}")
    return float(value) if kind is float else value
