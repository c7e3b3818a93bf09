"""Results directory: summary.json, centerline.csv and the deformed film (VTK).

Only rank 0 writes the shared text files; ``summary.json`` is replaced
atomically after every converged step, so an interrupted or failed run
keeps everything up to its last converged step.
"""

from __future__ import annotations

import json
import logging
import os
import tempfile
from pathlib import Path

import numpy as np
import dolfinx
import dolfinx.fem
from mpi4py import MPI
from petsc4py import PETSc

from . import __version__, _compat

logger = logging.getLogger(__name__)


def versions() -> dict:
    return {"lcfilm": __version__, "dolfinx": dolfinx.__version__,
            "petsc": ".".join(str(v) for v in PETSc.Sys.getVersion())}


def write_json_atomic(path: Path, data: dict) -> None:
    fd, tmp = tempfile.mkstemp(prefix=".summary-", suffix=".json", dir=path.parent)
    with os.fdopen(fd, "w") as handle:
        json.dump(data, handle, indent=2, default=_json_default, ensure_ascii=False)
        handle.write("\n")
    os.replace(tmp, path)


def _json_default(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"cannot serialise {type(value).__name__}")


class ResultsWriter:
    """Writes one run's results directory as the run goes."""

    def __init__(self, directory: Path | str, comm: MPI.Comm, problem=None, write_vtk: bool = True):
        self.directory = Path(directory)
        self.comm = comm
        self.root = comm.rank == 0
        if self.root:
            self.directory.mkdir(parents=True, exist_ok=True)
            (self.directory / "centerline.csv").write_text("step,temperature,s,x,y,z\n")
        comm.barrier()
        self._vtk = None
        self.problem = problem
        if problem is not None and write_vtk:
            self._setup_vtk(problem)

    def _setup_vtk(self, problem) -> None:
        # Cell data as scalar DG0 fields: dolfinx 0.5's VTK writer takes only scalar DG0 as cell data.
        Q = problem.ply_id.function_space
        cells = problem.cell_dofs_scalar
        self.cell_fields = []
        for k, name in enumerate(("director_x", "director_y", "director_z")):
            field = dolfinx.fem.Function(Q, name=name)
            field.x.array[cells] = problem.directors[:, k]
            self.cell_fields.append(field)
        tilt = dolfinx.fem.Function(Q, name="director_tilt_deg")
        tilt.x.array[cells] = np.degrees(np.arcsin(np.clip(np.abs(problem.directors[:, 2]), 0.0, 1.0)))
        self.temperature_field = dolfinx.fem.Function(Q, name="temperature")
        self.cell_fields += [tilt, self.temperature_field, problem.ply_id]
        self._vtk = _compat.vtk_file(self.comm, str(self.directory / "film.pvd"))

    def write_summary(self, summary: dict) -> None:
        if self.root:
            write_json_atomic(self.directory / "summary.json", summary)

    def write_centerline(self, step: int, temperature: float, s: np.ndarray, positions: np.ndarray) -> None:
        if not self.root:
            return
        with open(self.directory / "centerline.csv", "a") as handle:
            for si, (x, y, z) in zip(s, positions):
                handle.write(f"{step},{temperature:.10g},{si:.10g},{x:.10g},{y:.10g},{z:.10g}\n")

    def write_fields(self, temperature: float) -> None:
        if self._vtk is None:
            return
        self.temperature_field.x.array[:] = temperature
        self._vtk.write_function([self.problem.u, *self.cell_fields], temperature)

    def close(self) -> None:
        if self._vtk is not None:
            self._vtk.close()
            self._vtk = None
