"""The analytical validation cases (``lcfilm validate``) and the formulas they are held against
(``analytical``)."""

from .suite import (
    STATIONS,
    TOLERANCE,
    WINDOW,
    Case,
    bilayer_case,
    bilayer_expectation,
    bilayer_finite_strain,
    bilayer_scene,
    cases,
    compare,
    prepare,
    run_validation,
    splay_curvature_of_cells,
    splay_expectation,
    splay_finite_strain,
    splay_scene,
)

__all__ = ["STATIONS", "TOLERANCE", "WINDOW", "Case", "bilayer_case", "bilayer_expectation", "bilayer_finite_strain",
           "bilayer_scene", "cases", "compare", "prepare", "run_validation", "splay_curvature_of_cells",
           "splay_expectation", "splay_finite_strain", "splay_scene"]
