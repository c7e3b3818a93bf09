"""lcfilm: shape changes of heated liquid-crystal polymer thin films (FEniCSx).

    >>> import lcfilm
    >>> scene = lcfilm.Scene.from_toml("demos/bilayer_m1.toml")
    >>> result = lcfilm.solve(scene, out="results/m1")
    >>> result.final["turns"]
"""

__version__ = "0.1.0"

from .scene import Scene, SceneError  # noqa: E402


def solve(scene, out=None, **kwargs):
    """Solve a scene (see :func:`lcfilm.api.solve`)."""
    from .api import solve as _solve

    return _solve(scene, out=out, **kwargs)


def configure_logging(verbose: bool = False, quiet: bool = False) -> None:
    """Progress lines on stderr from rank 0 (as the command line does)."""
    from .cli import configure_logging as _configure

    _configure(verbose, quiet)


__all__ = ["Scene", "SceneError", "solve", "configure_logging", "__version__"]
