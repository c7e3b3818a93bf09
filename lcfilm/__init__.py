"""lcfilm: shape changes of heated liquid-crystal polymer thin films (FEniCSx).

    >>> import lcfilm
    >>> scene = lcfilm.Scene.from_toml("demos/bilayer_m1.toml")
    >>> result = lcfilm.solve(scene, out="results/m1")
    >>> result.final["turns"]

The package's folders are its stages, each importing only those after it:
``scene`` (what a user writes) → ``plan`` (scene → discretisation, numpy) → ``fem`` (dolfinx/UFL: mesh,
kinematics, constitutive law, problem, terms) → ``solvers`` (Newton, step size, continuation, time
steps) → ``run`` (solve, observers, results directory) → ``post`` (metrics, shape fits, motion,
pictures); ``cli`` and ``validation`` drive the chain.
"""

from ._version import __version__
from .log import configure_logging
from .scene import Scene, SceneError


def solve(scene, out=None, **kwargs):
    """Solve a scene (see :func:`lcfilm.run.solve.solve`)."""
    from .run.solve import solve as _solve

    return _solve(scene, out=out, **kwargs)


def sweep(scene_path, vary, **kwargs):
    """Run a scene file over the Cartesian product of ``vary``'s values (see :func:`lcfilm.run.sweep.sweep`)."""
    from .run.sweep import sweep as _sweep

    return _sweep(scene_path, vary, **kwargs)


__all__ = ["Scene", "SceneError", "solve", "sweep", "configure_logging", "__version__"]
