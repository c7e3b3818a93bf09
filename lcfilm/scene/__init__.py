"""What a user writes: the scene's frozen, validated dataclasses and the TOML reader (numpy and tomllib only).

``lcfilm.scene`` is the one place to import a scene's parts from; its modules hold one section each
(``geometry``, ``material``, ``temperature``, ``loads``; ``scene`` the rest and the reader).
"""

from .errors import SceneError
from .geometry import Geometry, Thickness
from .loads import Contact, Dynamics, Gravity
from .material import Material, Ply, Table, read_csv_columns
from .overrides import apply_overrides, parse_assignment, parse_value, to_literal
from .scene import (
    FIDELITIES,
    MODEL_KINDS,
    PICTURE_FIELDS,
    Director,
    InPlane,
    Model,
    Output,
    Scene,
    Solver,
    Supports,
    describe,
    scene_from_dict,
)
from .temperature import Temperature

__all__ = ["Contact", "Director", "Dynamics", "FIDELITIES", "Geometry", "Gravity", "InPlane", "MODEL_KINDS",
           "Material", "Model", "Output", "PICTURE_FIELDS", "Ply", "Scene", "SceneError", "Solver", "Supports",
           "Table", "Temperature", "Thickness", "apply_overrides", "describe", "parse_assignment", "parse_value",
           "read_csv_columns", "scene_from_dict", "to_literal"]
