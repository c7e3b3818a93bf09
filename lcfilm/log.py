"""Logging for the command line and for scripts: progress lines on stderr, from rank 0 only."""

from __future__ import annotations

import logging
import sys

from mpi4py import MPI


class _RankZeroFilter(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return MPI.COMM_WORLD.rank == 0


def configure_logging(verbose: bool = False, quiet: bool = False) -> None:
    """Progress lines on stderr from rank 0 (as the command line does); ``quiet``: warnings only."""
    level = logging.WARNING if quiet else (logging.DEBUG if verbose else logging.INFO)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    handler.addFilter(_RankZeroFilter())
    root = logging.getLogger("lcfilm")
    root.handlers[:] = [handler]
    root.setLevel(level)
    root.propagate = False
    # The JIT's compiler (setuptools' distutils log) writes its build lines at INFO on the root logger,
    # whose level it raises itself, through the handler ffcx's import installs: keep them off the
    # terminal unless --verbose (a filter on the logger, since the handler may come later).
    for name in ("ffcx", "ufl", "dolfinx"):
        logging.getLogger(name).setLevel(logging.DEBUG if verbose else logging.WARNING)
    root_logger = logging.getLogger()
    root_logger.filters[:] = [f for f in root_logger.filters if not isinstance(f, _CompilerFilter)]
    if not verbose:
        root_logger.addFilter(_CompilerFilter())
    if not root_logger.handlers:
        root_logger.addHandler(logging.NullHandler())


class _CompilerFilter(logging.Filter):
    """Drops what is logged on the root logger below WARNING (the JIT's compiler command lines)."""

    def filter(self, record: logging.LogRecord) -> bool:
        return record.levelno >= logging.WARNING
