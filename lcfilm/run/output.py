"""Results directory: summary.json, centerline.csv and the deformed film (VTK).

Only rank 0 writes the shared text files. Each converged step's record is appended to ``steps.jsonl``
and ``history.csv``, so an interrupted, killed or failed run keeps everything up to its last converged
step; ``summary.json`` (every record, and the run's account) is replaced atomically at the start, at
checkpoints and at the end (see ``post.records``).
"""

from __future__ import annotations

import json
import logging
import os
import re
import tempfile
import time
from pathlib import Path

import dolfinx
import dolfinx.fem
import dolfinx.io
import numpy as np
from mpi4py import MPI

from .. import _compat
from .._version import __version__
from ..parallel import on_rank_zero
from ..plan.section import section_strip
from ..post.records import STEPS_FILE, read_appended
from .directory import RUN_FILE, prepare

logger = logging.getLogger(__name__)


def versions() -> dict:
    return {"lcfilm": __version__, **_compat.library_versions()}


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


RING_COLUMNS = ("ring_centre_x", "ring_centre_z", "ring_angle_deg", "contact_s")


def history_columns(markers: int, ring: bool = False) -> list[str]:
    """history.csv's columns (DESIGN.md): the step, its time and temperatures, the tip, the markers, the
    energies and the contact, and a ring's centre, the joint's angle about +y and the arc length from the
    joint of its lowest point (``post.metrics.ring_state``); a term the scene lacks contributes zeros."""
    columns = ["step", "time", "temperature_min", "temperature_max", "tip_x", "tip_y", "tip_z"]
    columns += [f"m{i}_{axis}" for i in range(markers) for axis in "xyz"]
    return columns + ["kinetic_energy", "elastic_energy", "gravity_energy", "contact_force", "contact_area",
                      "newton_iterations"] + (list(RING_COLUMNS) if ring else [])


def history_row(record: dict, markers: int) -> list:
    """A step record (api._record) as history.csv values."""
    temperature = record["temperature"]
    row = [record["step"], record.get("time", 0.0), record.get("temperature_min", temperature),
           record.get("temperature_max", temperature), *record["tip"]]
    for position in record.get("markers", [])[:markers]:
        row += list(position)
    row += [record.get("kinetic_energy", 0.0), record["energy"], record.get("gravity_energy", 0.0),
            record.get("contact_force", 0.0), record.get("contact_area", 0.0), record["newton_iterations"]]
    ring = record.get("ring")
    if ring is not None:
        row += [ring["centre"][0], ring["centre"][2], ring["angle_deg"], ring["contact_s"]]
    return row


class ResultsWriter:
    """Writes one run's results directory as the run goes."""

    def __init__(self, directory: Path | str, comm: MPI.Comm, problem=None, write_vtk: bool = True,
                 markers: int = 0, resume_after: tuple[int, float] | None = None, run_record: dict | None = None):
        """``resume_after``: a resumed run's last checkpointed (step, frame label); the files keep what came
        up to it. Otherwise a previous run's files are cleared first, and ``run_record`` is ``run.json``."""
        self.directory = Path(directory)
        self.comm = comm
        self.root = comm.rank == 0
        self.markers = markers
        self.ring = problem is not None and problem.scene.geometry.shape == "ring"
        self.resumed = resume_after
        self.run_record = run_record
        on_rank_zero(self._start, comm)
        self._vtk = None
        self._frames = None
        self.problem = problem
        if problem is not None and write_vtk:
            self._setup_vtk(problem)

    def _start(self) -> None:
        if self.resumed is None:
            prepare(self.directory, self.run_record)
        elif self.run_record is not None:  # a resumed run's record, with the overrides it added (--set)
            write_json_atomic(self.directory / RUN_FILE, self.run_record)
        for name, header in (("centerline.csv", "step,temperature,s,x,y,z"),
                             ("history.csv", ",".join(history_columns(self.markers, self.ring)))):
            path = self.directory / name
            if self.resumed is None:
                path.write_text(header + "\n")
            else:
                _truncate_after_step(path, header, self.resumed[0])
        steps = self.directory / STEPS_FILE
        if self.resumed is None:
            steps.write_text("")
        else:
            _truncate_records_after_step(steps, self.resumed[0])

    @property
    def _resume_label(self) -> float | None:
        return self.resumed[1] if self.resumed else None

    def _setup_vtk(self, problem) -> None:
        # Cell data as scalar DG0 fields: dolfinx 0.5's VTK writer takes only scalar DG0 as cell data.
        Q = problem.material.ply_id.function_space
        cells = problem.material.cell_dofs
        self.cell_fields = []
        for k, name in enumerate(("director_x", "director_y", "director_z")):
            field = dolfinx.fem.Function(Q, name=name)
            field.x.array[cells] = problem.cells.directors[:, k]
            self.cell_fields.append(field)
        tilt = dolfinx.fem.Function(Q, name="director_tilt_deg")
        tilt.x.array[cells] = np.degrees(np.arcsin(np.clip(np.abs(problem.cells.directors[:, 2]), 0.0, 1.0)))
        self.temperature_field = dolfinx.fem.Function(Q, name="temperature")
        self.cell_fields += [tilt, self.temperature_field, problem.material.ply_id]
        kin = problem.kin
        if kin.name == "shell":  # the face and its fibres: the film drawn with its thickness
            self._frames = ShellFrames(problem, self.directory, self._resume_label)
            return
        if kin.gdim == 2:  # a section's mesh: swept across the width for the picture
            self._frames = SectionFrames(problem, self.directory, self._resume_label)
            return
        self._frames = VertexFrames(problem, self.directory, mirror=kin.mirror, resume_after=self._resume_label)
        if kin.mirror:
            return  # the curved cells would show only the modelled part of the film
        # Degree-2 fields (curved cells) for ParaView; dolfinx writes VTU 2.2, which meshio cannot read,
        # so vertex values are also written as plain VTU frames (meshio) indexed by frames.pvd.
        # A resumed run starts a series of its own (dolfinx rewrites a series' index when it opens it).
        name = "film_p2.pvd" if not self.resumed else f"film_p2_resumed_{time.strftime('%Y%m%d-%H%M%S')}.pvd"
        self._vtk = _compat.vtk_file(self.comm, str(self.directory / name))
        # dolfinx's VTK writer stops at degree-2 hexahedra: higher degrees are interpolated to 2.
        self.curved_u = problem.u
        if problem.disc.degree > 2:
            self.curved_u = dolfinx.fem.Function(_compat.vector_space(problem.mesh, "Lagrange", 2),
                                                 name="displacement")

    def write_summary(self, summary: dict) -> None:
        if self.root:
            if self.run_record is not None:  # the command line's overrides (--set), in order
                summary = {**summary, "overrides": self.run_record.get("overrides", [])}
            write_json_atomic(self.directory / "summary.json", summary)

    def write_history(self, record: dict) -> None:
        """The step's record, appended to ``steps.jsonl`` (whole) and ``history.csv`` (its columns)."""
        if not self.root:
            return
        with open(self.directory / STEPS_FILE, "a", encoding="utf-8") as handle:
            handle.write(_json_line(record))
        with open(self.directory / "history.csv", "a") as handle:
            handle.write(",".join(f"{v:.10g}" if isinstance(v, float) else str(v)
                                  for v in history_row(record, self.markers)) + "\n")

    def write_centerline(self, step: int, temperature: float, s: np.ndarray, positions: np.ndarray) -> None:
        if not self.root:
            return
        with open(self.directory / "centerline.csv", "a") as handle:
            for si, (x, y, z) in zip(s, positions):
                handle.write(f"{step},{temperature:.10g},{si:.10g},{x:.10g},{y:.10g},{z:.10g}\n")

    def write_fields(self, temperature: float, label: float | None = None) -> None:
        """The deformed film at ``temperature``; frames are indexed by ``label`` (the time of a dynamic run),
        by default the temperature."""
        if self._frames is None:
            return
        cells = self.problem.thermal.cell_values  # a temperature field: its cell values, not their mean
        if cells is None:
            self.temperature_field.x.array[:] = temperature
        else:
            self.temperature_field.x.array[self.problem.material.cell_dofs] = cells
        temperature = temperature if label is None else label
        curvatures = list(self.problem.quantities.curvature_fields().values())
        if self._vtk is not None:
            if self.curved_u is not self.problem.u:
                self.curved_u.interpolate(self.problem.u)
            self._vtk.write_function([self.curved_u, *self.cell_fields, *curvatures], temperature)
        self._frames.write(temperature, {f.name: f for f in (*self.cell_fields, *curvatures)})

    def close(self) -> None:
        if self._vtk is not None:
            self._vtk.close()
            self._vtk = None


def _truncate_after_step(path: Path, header: str, step: int) -> None:
    """Keep a CSV's header and its whole rows of steps up to ``step`` (the first column); a row a kill cut
    short (no newline, or too few columns) goes."""
    lines = path.read_text().splitlines(keepends=True) if path.exists() else []
    columns = header.count(",") + 1
    kept = [line for line in lines[1:] if line.endswith("\n") and line.count(",") + 1 == columns
            and int(line.split(",", 1)[0]) <= step]
    path.write_text(header + "\n" + "".join(kept))


def _truncate_records_after_step(path: Path, step: int) -> None:
    """Keep the whole records of ``steps.jsonl`` up to ``step``."""
    kept = [record for record in read_appended(path) if record["step"] <= step]
    fd, tmp = tempfile.mkstemp(prefix=".steps-", suffix=".jsonl", dir=path.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as handle:  # replaced at once: a kill leaves the old file whole
        handle.write("".join(_json_line(r) for r in kept))
    os.replace(tmp, path)


def _json_line(record: dict) -> str:
    """A step record as one line of ``steps.jsonl``."""
    return json.dumps(record, default=_json_default, ensure_ascii=False) + "\n"


class FrameSeries:
    """VTU frames of the whole deformed film (meshio, rank 0) and the ``film.pvd`` that indexes them; a
    resumed run keeps the frames already listed and numbers on from them."""

    def __init__(self, directory: Path, comm: MPI.Comm, resume_after: float | None = None):
        self.directory = directory / "frames"
        self.frames: list[tuple[float, str]] = []
        if comm.rank == 0:
            self.directory.mkdir(parents=True, exist_ok=True)
            index = directory / "film.pvd"
            if resume_after is not None and index.exists():
                listed = re.findall(r'timestep="([^"]+)" part="0" file="frames/([^"]+)"', index.read_text())
                # Times are written to 10 digits: compare with a matching tolerance.
                self.frames = [(float(t), n) for t, n in listed if float(t) <= resume_after * (1 + 1e-9) + 1e-300]

    def add(self, temperature: float, x: np.ndarray, cell_type: str, cells: np.ndarray, displacement: np.ndarray,
            cell_data: dict) -> None:
        import meshio

        name = f"film_{len(self.frames):04d}.vtu"
        meshio.write(self.directory / name, meshio.Mesh(x, [(cell_type, cells)], point_data={
            "displacement": displacement}, cell_data={k: [v] for k, v in cell_data.items()}))
        self.frames.append((temperature, name))
        datasets = "\n".join(f'    <DataSet timestep="{t:.10g}" part="0" file="frames/{n}"/>' for t, n in self.frames)
        (self.directory.parent / "film.pvd").write_text(
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
            f"{datasets}\n  </Collection>\n</VTKFile>\n")


class VertexFrames:
    """The deformed film as plain VTU files (vertex displacement, cell data), gathered on rank 0; with
    ``mirror`` (the half model) joined to its mirror image y → −y, so the frames show the whole film.

    Geometry nodes are numbered by their index in the mesh input (the mesh is built on rank 0), so
    the ranks' pieces join into one grid.
    """

    def __init__(self, problem, directory: Path, mirror: bool = False, resume_after: float | None = None):
        self.problem = problem
        self.mirror = mirror
        self.comm = problem.mesh.comm
        self.series = FrameSeries(directory, self.comm, resume_after)
        self.vertex_u = dolfinx.fem.Function(_compat.vector_space(problem.mesh, "Lagrange", 1))
        self.nodes = GatheredNodes(problem.mesh, self.vertex_u.function_space)
        corners = self.nodes.cells_global.shape[1]
        self.cell_type = "hexahedron" if corners == 8 else "tetra"
        # dolfinx's tensor-product hexahedron order → VTK's counter-clockwise order.
        self.vtk_order = [0, 1, 3, 2, 4, 5, 7, 6] if corners == 8 else [0, 1, 2, 3]

    def write(self, temperature: float, cell_fields: dict) -> None:
        self.vertex_u.interpolate(self.problem.u)
        gathered = self.nodes.gather(self.vertex_u.x.array.reshape(-1, 3), cell_fields,
                                     self.problem.material.cell_dofs)
        if gathered is None:
            return
        x, disp, cells, data = gathered
        cells = cells[:, self.vtk_order]
        if self.mirror:
            flip = np.array([1.0, -1.0, 1.0])
            x, disp = np.vstack([x, x * flip]), np.vstack([disp, disp * flip])
            # A mirror image turns cells inside out: reorder its vertices to keep their volume positive.
            swap = [4, 5, 6, 7, 0, 1, 2, 3] if self.cell_type == "hexahedron" else [1, 0, 2, 3]
            cells = np.vstack([cells, cells[:, swap] + len(x) // 2])
            data = {name: np.concatenate([values, values]) for name, values in data.items()}
        self.series.add(temperature, x, self.cell_type, cells, disp, data)


class ShellFrames:
    """The shell's film as VTU frames: wedges over its triangles, from the bottom face (z = 0) to the top
    (z = h), the top carried by the fibre (``fem.shell.FibreField``); gathered on rank 0, nodes numbered by
    their index in the mesh input as in ``VertexFrames``."""

    def __init__(self, problem, directory: Path, resume_after: float | None = None):
        self.problem = problem
        self.comm = problem.mesh.comm
        self.series = FrameSeries(directory, self.comm, resume_after)
        self.vertex_fibre = dolfinx.fem.Function(_compat.vector_space(problem.mesh, "Lagrange", 1, dim=6))
        self.nodes = GatheredNodes(problem.mesh, self.vertex_fibre.function_space)
        x = self.nodes.node_x
        self.nodes.node_x = np.column_stack([x[:, 0], x[:, 1], np.zeros(len(x))])
        self.thickness = problem.scene.geometry.thickness

    def write(self, temperature: float, cell_fields: dict) -> None:
        self.vertex_fibre.interpolate(self.problem.kin.fibre.update())
        gathered = self.nodes.gather(self.vertex_fibre.x.array.reshape(-1, 6), cell_fields,
                                     self.problem.material.cell_dofs)
        if gathered is None:
            return
        x, fibre, triangles, data = gathered
        h = self.thickness.evaluate(x[:, 0], x[:, 1])[:, None]
        top = x + h * np.array([0.0, 0.0, 1.0])
        wedges = np.column_stack([triangles, triangles + len(x)])
        self.series.add(temperature, np.vstack([x, top]), "wedge", wedges,
                        np.vstack([fibre[:, :3], fibre[:, :3] + h * fibre[:, 3:]]), data)


class GatheredNodes:
    """The owned cells' geometry nodes, numbered by their index in the mesh input (the mesh is built on rank
    0, so the ranks' pieces join into one grid), with their dofs in a degree-1 space on the same nodes."""

    def __init__(self, mesh, P1):
        self.comm = mesh.comm
        self.owned_cells = mesh.topology.index_map(mesh.topology.dim).size_local
        geometry = _compat.geometry_dofmap(mesh)[: self.owned_cells]
        self.node_p1 = np.array([P1.dofmap.cell_dofs(c) for c in range(self.owned_cells)], dtype=np.int64).ravel()
        inputs = np.asarray(mesh.geometry.input_global_indices, dtype=np.int64)
        self.cells_global = inputs[geometry]
        self.node_x = mesh.geometry.x[geometry.ravel()]

    def gather(self, values: np.ndarray, cell_fields: dict, cell_dofs: np.ndarray):
        """On rank 0 (None elsewhere): the nodes' coordinates and ``values`` (per P1 dof, (dofs, k)), the cells
        in the joined numbering, and each DG0 field of ``cell_fields`` per cell (``cell_dofs``: each local cell's
        DG0 dof)."""
        cell_values = {name: f.x.array[cell_dofs[: self.owned_cells]] for name, f in cell_fields.items()}
        pieces = self.comm.gather((self.cells_global, self.node_x, values[self.node_p1], cell_values), root=0)
        if self.comm.rank != 0:
            return None
        ids = np.concatenate([p[0].ravel() for p in pieces])
        unique, first = np.unique(ids, return_index=True)
        x = np.concatenate([p[1] for p in pieces])[first]
        node_values = np.concatenate([p[2] for p in pieces])[first]
        renumber = np.full(unique.max() + 1, -1, dtype=np.int64)
        renumber[unique] = np.arange(len(unique))
        cells = renumber[np.concatenate([p[0] for p in pieces])]
        data = {name: np.concatenate([p[3][name] for p in pieces]) for name in cell_fields}
        return x, node_values, cells, data


class SectionFrames:
    """The section model's film as VTU frames: the section, sampled at its displacement's nodes along x
    and at a few levels through the thickness, swept across the strip's width (which it does not deform)."""

    LEVELS = (0.0, 0.25, 0.5, 0.75, 1.0)

    def __init__(self, problem, directory: Path, resume_after: float | None = None):
        from ..post.metrics import PointEvaluator

        self.problem = problem
        self.comm = problem.mesh.comm
        self.series = FrameSeries(directory, self.comm, resume_after)
        geometry = problem.scene.geometry
        strip = section_strip(geometry)
        start, length = strip.start, strip.length
        cells_along = max(1, round(length / problem.disc.size))
        x = np.linspace(start, start + length, problem.disc.degree * cells_along + 1)
        zeta = np.array(self.LEVELS)
        X, Z = np.meshgrid(x, zeta, indexing="ij")  # (along, levels)
        H = problem.thickness.evaluate(X, 0.0 * X)
        self.shape = X.shape
        inside = 1e-6  # relative: points on the faces, nudged into the cells (a picture needs no more)
        points = np.column_stack([np.clip(X.ravel(), start + inside * length, start + (1 - inside) * length),
                                  np.zeros(X.size), np.clip(Z.ravel(), inside, 1 - inside) * H.ravel()])
        self.nodes = PointEvaluator(problem.mesh, problem.kin.mesh_points(points))
        self.points = points
        centres = 0.25 * (points.reshape(*self.shape, 3)[:-1, :-1] + points.reshape(*self.shape, 3)[1:, :-1]
                          + points.reshape(*self.shape, 3)[:-1, 1:] + points.reshape(*self.shape, 3)[1:, 1:])
        self.centres = PointEvaluator(problem.mesh, problem.kin.mesh_points(centres.reshape(-1, 3)))
        half = 0.5 * strip.chord(X.ravel())  # the outline's half width at each x (a triangle's apex: none)
        reference = np.column_stack([X.ravel(), np.zeros(X.size), Z.ravel() * H.ravel()])
        self.rows = (-1.0, 0.0, 1.0)  # across the width: the edges and the centerline
        self.x = np.vstack([reference + np.column_stack([0.0 * half, side * half, 0.0 * half])
                            for side in self.rows])
        index = np.arange(X.size).reshape(self.shape)
        quads = np.column_stack([index[:-1, :-1].ravel(), index[:-1, 1:].ravel(), index[1:, 1:].ravel(),
                                 index[1:, :-1].ravel()])  # z × x = +y: towards the other face
        self.cells = np.vstack([np.column_stack([quads + k * X.size, quads + (k + 1) * X.size])
                                for k in range(len(self.rows) - 1)])

    def write(self, temperature: float, cell_fields: dict) -> None:
        kin = self.problem.kin
        u = kin.displaced(self.nodes, self.problem.u, self.points)  # a ring's: from its flat strip
        rows = len(self.rows)
        data = {name: np.tile(self.centres(f)[:, 0], rows - 1) for name, f in cell_fields.items()}
        if self.comm.rank == 0:
            self.series.add(temperature, self.x, "hexahedron", self.cells, np.vstack([u] * rows), data)
