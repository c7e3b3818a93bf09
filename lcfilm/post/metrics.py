"""Shape measures on the deformed film: centerline, turns, curvature, tip.

The centerline is sampled at mid-thickness along a reference segment; the
same points at the bottom and top faces give the deformed film normal, which
orients the bending rotation (positive when the film bends towards its +z
side). Point evaluation is parallel: each rank evaluates the points its
cells hold and the values are combined on every rank, so every rank sees
the same centerline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from .. import _compat
from ..scene import SceneError


class PointEvaluator:
    """Evaluate a Function at fixed reference points (the cells are found once)."""

    def __init__(self, mesh, points: np.ndarray, drop_outside: bool = False, key: str = "output.centerline"):
        self.comm = mesh.comm
        self.points = np.ascontiguousarray(points, dtype=np.float64)
        self.kept = np.ones(len(self.points), dtype=bool)  # which of ``points`` are evaluated
        if drop_outside:  # keep the points some cell holds (a curved outline's chords cut some off)
            self.kept = self._found(mesh)
            self.points = self.points[self.kept]
        tree = _compat.bounding_box_tree(mesh)
        cells = _compat.colliding_cells(mesh, tree, self.points)
        imap = mesh.topology.index_map(mesh.topology.dim)
        owned = imap.size_local
        found = [cells.links(i)[cells.links(i) < owned] for i in range(len(self.points))]  # owned: counted once
        # dolfinx's collision test has an absolute tolerance: a point a hair inside a face of a film measured in
        # metres, or of one of a thousand plies, can be missed. Such a point is taken by the nearest owned cell
        # whose box, widened by 1e-6 of the film's size, holds it (and a film size's 1e-6 is nothing to it).
        unfound = self.comm.allreduce(np.array([len(links) == 0 for links in found], dtype=float), op=MPI.SUM)
        unfound = np.flatnonzero(unfound == self.comm.size)
        if len(unfound):
            for i, cell in zip(unfound, _boxed_cells(mesh, self.points[unfound], owned)):
                if cell >= 0:
                    found[i] = np.array([cell], dtype=np.int32)
        local_points, local_cells, index = [], [], []
        for i, links in enumerate(found):
            if len(links):
                local_points.append(self.points[i])
                local_cells.append(links[0])
                index.append(i)
        self.local_points = np.array(local_points, dtype=np.float64).reshape(-1, 3)
        self.local_cells = np.array(local_cells, dtype=np.int32)
        self.index = np.array(index, dtype=np.int64)
        counts = np.zeros(len(self.points))
        counts[self.index] = 1.0
        self.counts = self.comm.allreduce(counts, op=MPI.SUM)
        missing = np.flatnonzero(self.counts == 0)
        if len(missing):
            raise SceneError(key, f"point {self.points[missing[0]].tolist()} (mesh coordinates) lies outside the "
                             "film: expected points on the film's reference outline")

    def _found(self, mesh) -> np.ndarray:
        tree = _compat.bounding_box_tree(mesh)
        cells = _compat.colliding_cells(mesh, tree, self.points)
        owned = mesh.topology.index_map(mesh.topology.dim).size_local
        local = np.array([np.any(cells.links(i) < owned) for i in range(len(self.points))], dtype=float)
        return self.comm.allreduce(local, op=MPI.SUM) > 0

    def __call__(self, function) -> np.ndarray:
        size = function.function_space.dofmap.index_map_bs
        values = np.zeros((len(self.points), size))
        if len(self.local_cells):
            values[self.index] = function.eval(self.local_points, self.local_cells).reshape(-1, size)
        total = self.comm.allreduce(values, op=MPI.SUM)
        return total / self.counts[:, None]


def _boxed_cells(mesh, points: np.ndarray, owned: int) -> np.ndarray:
    """For each point, an owned cell that holds it to 1e-6 of its own size (its vertices' convex hull, in
    barycentric terms: the mesh's cells have straight edges), the one with the nearest midpoint where several
    do; -1 where none does. Candidates are the cells whose box, widened by 1e-6 of the mesh's size, holds it."""
    from scipy.spatial import Delaunay

    x = mesh.geometry.x
    nodes = x[_compat.geometry_dofmap(mesh)[:owned]]  # (cells, nodes per cell, 3)
    # (allgather, not allreduce with MAX: mpi4py's object MAX compares arrays as a whole)
    extent = np.max(mesh.comm.allgather(np.ptp(x, axis=0) if len(x) else np.zeros(3)), axis=0)
    axes = np.flatnonzero(extent > 0)  # a section's mesh has no third coordinate
    pad = 1e-6 * float(extent.max())
    low, high = nodes.min(axis=1) - pad, nodes.max(axis=1) + pad
    middle = nodes.mean(axis=1)
    chosen = np.full(len(points), -1, dtype=np.int32)
    for k, point in enumerate(points):
        boxed = np.flatnonzero(np.all((low <= point) & (point <= high), axis=1))
        inside = [c for c in boxed if Delaunay(nodes[c][:, axes]).find_simplex(point[axes], tol=1e-6) >= 0]
        if inside:
            chosen[k] = inside[int(np.argmin(np.linalg.norm(middle[inside] - point, axis=1)))]
    return chosen


class Markers:
    """Reference points (x, y) at mid-thickness, followed into the deformed film (``[output] markers``).
    On the half model (``mirror``) a point at y < 0 is its mirror image's, reflected back."""

    def __init__(self, mesh, thickness, points, kin, mirror: bool = False):
        xy = np.asarray(points, dtype=float).reshape(-1, 2)
        self.kin = kin
        self.reference = np.column_stack([xy, 0.5 * thickness.evaluate(xy[:, 0], xy[:, 1])])
        self.flip = np.where(mirror & (xy[:, 1] < 0), -1.0, 1.0)
        modelled = self.reference * np.column_stack([np.ones(len(xy)), self.flip, np.ones(len(xy))])
        self.evaluator = PointEvaluator(mesh, kin.mesh_points(modelled), key="output.markers")

    def positions(self, displacement) -> np.ndarray:
        """Deformed positions (markers, 3)."""
        u = self.kin.displaced(self.evaluator, displacement, self.reference)
        u[:, 1] *= self.flip
        return self.reference + u


@dataclass(frozen=True)
class CenterlineShape:
    s: np.ndarray  # reference arc length at the points
    position: np.ndarray  # deformed mid-thickness positions (n, 3)
    tangent_angle: np.ndarray  # cumulative signed bending rotation at segment midpoints (n-1,)
    turns: float
    mean_curvature: float
    tip: np.ndarray


class Centerline:
    """Samples of the reference centerline at bottom, middle and top of the film."""

    def __init__(self, mesh, thickness, start, end, count: int, kin=None):
        from ..fem.kinematics import Solid

        self.kin = kin or Solid()
        start = np.asarray(start, dtype=float)
        end = np.asarray(end, dtype=float)
        t = np.linspace(0.0, 1.0, count)
        xy = start[None, :] + t[:, None] * (end - start)[None, :]
        h = thickness.evaluate(xy[:, 0], xy[:, 1])
        self.thickness = h
        self.s = t * np.linalg.norm(end - start)
        self.length = float(self.s[-1])
        # A ring's default centerline runs from the joint round to it: a closed loop.
        ring = getattr(self.kin, "ring", None)
        self.loop = ring.length if ring is not None and np.isclose(self.length, ring.length) else None
        layers = []
        # Faces nudged inside by a relative 1e-9 so that every point lies in a cell.
        for zeta in (1e-9, 0.5, 1.0 - 1e-9):
            layers.append(np.column_stack([xy, zeta * h]))
        self.reference = np.vstack(layers)
        self.count = count
        self.evaluator = PointEvaluator(mesh, self.kin.mesh_points(self.reference))

    def shape(self, displacement) -> CenterlineShape:
        x = self.reference + self.kin.displaced(self.evaluator, displacement, self.reference)
        n = self.count
        bottom, middle, top = x[:n], x[n:2 * n], x[2 * n:]
        return centerline_shape(self.s, bottom, middle, top)


def point_angles(segment_angles: np.ndarray) -> np.ndarray:
    """Rotation at the points from the per-segment rotation: averaged inside, extrapolated linearly to the
    two ends (the end segments' midpoints alone would miss half a segment of rotation at each end)."""
    inner = 0.5 * (segment_angles[1:] + segment_angles[:-1])
    first = 1.5 * segment_angles[0] - 0.5 * segment_angles[1]
    last = 1.5 * segment_angles[-1] - 0.5 * segment_angles[-2]
    return np.concatenate([[first], inner, [last]])


def centerline_shape(s: np.ndarray, bottom: np.ndarray, middle: np.ndarray, top: np.ndarray) -> CenterlineShape:
    """Signed rotation of the mid-line tangent about the film's own bending axis t × normal."""
    tangents = np.diff(middle, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1)[:, None]
    normals = top - bottom  # the deformed thickness fibre
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    t0, t1 = tangents[:-1], tangents[1:]
    axis = np.cross(t0, normals[1:-1])  # at the interior points, where consecutive segments meet
    axis /= np.linalg.norm(axis, axis=1)[:, None]
    dtheta = np.arctan2(np.einsum("ij,ij->i", np.cross(t0, t1), axis), np.einsum("ij,ij->i", t0, t1))
    angle = np.concatenate([[0.0], np.cumsum(dtheta)])  # per segment, at the segments' midpoints
    at_points = point_angles(angle)
    total = float(at_points[-1] - at_points[0])
    return CenterlineShape(s=s, position=middle, tangent_angle=angle, turns=total / (2.0 * np.pi),
                           mean_curvature=total / float(s[-1] - s[0]), tip=middle[-1].copy())


def centerline_self_contact(shape: CenterlineShape, thickness: np.ndarray, loop: float | None = None) -> bool:
    """True when two parts of the deformed mid-line more than half a turn apart come closer than their
    mean thickness: the rolled film then passes through itself (the model has no self-contact).

    ``thickness`` is h at the centerline points. The half-turn condition keeps neighbouring points of
    the same coil out of the comparison. A closed centerline (a ring's, of length ``loop``) has its two ends
    together: there, parts more than two thicknesses apart along the loop (either way round) are compared.
    """
    points = shape.position
    if loop is not None:
        along = np.abs(shape.s[:, None] - shape.s[None, :])
        apart = np.minimum(along, loop - along) > 2.0 * thickness.max()
    else:
        angle = point_angles(shape.tangent_angle)
        apart = np.abs(angle[:, None] - angle[None, :]) > np.pi
    distance = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    touching = distance < 0.5 * (thickness[:, None] + thickness[None, :])
    return bool(np.any(apart & touching))


def ring_state(shape: CenterlineShape, thickness: np.ndarray) -> dict:
    """Where a ring is, from its closed mid-line (from the joint round to it): its centre (the mean of the
    points, the repeated joint left out), the joint's angle about +y from the centre (degrees from +z towards
    +x: it grows as the ring rolls towards +x), the arc length of its lowest point (where it touches a plate)
    and that point's bottom face's height (``thickness`` at the points)."""
    points = shape.position[:-1]
    centre = points.mean(axis=0)
    joint = shape.position[0] - centre
    lowest = int(np.argmin(points[:, 2]))
    return {"centre": centre.tolist(), "angle_deg": float(np.degrees(np.arctan2(joint[0], joint[2]))),
            "contact_s": float(shape.s[lowest]), "lowest_z": float(points[lowest, 2] - 0.5 * thickness[lowest])}


def windowed_curvature(shape: CenterlineShape, s: np.ndarray, window: float) -> np.ndarray:
    """(θ(s + w) − θ(s − w)) / 2w: mean curvature over a window, insensitive to the kinks of C0 elements."""
    s_mid = 0.5 * (shape.s[1:] + shape.s[:-1])
    theta = shape.tangent_angle[: len(s_mid)]
    return (np.interp(s + window, s_mid, theta) - np.interp(s - window, s_mid, theta)) / (2 * window)


class MidSurface:
    """The deformed mid-surface at a grid of reference points over the whole outline (the half model's
    points are mirrored), and for rectangles the two edge rows, for ``final.shape_fit``."""

    def __init__(self, mesh, geometry, kin, mirror: bool = False, count: int = 31):
        from ..plan.resolution import sample_points

        xy = sample_points(geometry, count)
        if mirror:
            xy = xy[xy[:, 1] >= 0.0]
        self.kin, self.mirror = kin, mirror
        h = geometry.thickness.evaluate(xy[:, 0], xy[:, 1])
        reference = np.column_stack([xy, 0.5 * h])
        self.surface = PointEvaluator(mesh, kin.mesh_points(reference), drop_outside=True)
        self.surface_reference = reference[self.surface.kept]
        self.edges = None
        if geometry.shape == "rectangle":
            x = np.linspace(0.0, geometry.length, count)
            edge = 0.5 * geometry.width * (1.0 - 1e-6)  # just inside, so that a cell holds every point
            rows = np.vstack([np.column_stack([x, np.full_like(x, y), 0.5 * geometry.thickness.evaluate(
                x, np.full_like(x, y))]) for y in ((0.0, edge) if mirror else (-edge, edge))])
            self.s = x
            self.edges = PointEvaluator(mesh, kin.mesh_points(rows), key="shape_fit edge rows")
            self.edge_reference = rows

    def _deformed(self, evaluator: PointEvaluator, reference: np.ndarray, displacement) -> np.ndarray:
        return reference + self.kin.displaced(evaluator, displacement, reference)

    def points(self, displacement) -> np.ndarray:
        """Deformed mid-surface points, in the order of ``reference_points``."""
        reference = self.surface_reference
        return self._whole(reference, self._deformed(self.surface, reference, displacement))

    def reference_points(self) -> np.ndarray:
        return self._whole(self.surface_reference, self.surface_reference)

    def _whole(self, reference: np.ndarray, values: np.ndarray) -> np.ndarray:
        """The half's points and their mirror images (the film's whole mid-surface)."""
        if not self.mirror:
            return values
        off_plane = reference[:, 1] > 1e-12
        return np.vstack([values, values[off_plane] * np.array([1.0, -1.0, 1.0])])

    def edge_rows(self, displacement) -> tuple[np.ndarray, np.ndarray] | None:
        """Deformed (left, right) edge rows of a rectangle; the half's left row is its mirror image."""
        if self.edges is None:
            return None
        deformed = self._deformed(self.edges, self.edge_reference, displacement)
        n = len(self.s)
        left, right = deformed[:n], deformed[n:]
        if self.mirror:  # rows at y = 0 and the right edge: mirror the right edge for the left one
            left = right * np.array([1.0, -1.0, 1.0])
        return left, right


def describe_shape(surface: MidSurface, displacement) -> dict:
    """``final.shape_fit``: the best of plane, cylinder, cone and helicoid, and for a rectangle the rotation
    of its cross-section along the strip (twist)."""
    from .shape_fit import cross_section_rotation, fit_shape

    description = fit_shape(surface.points(displacement))
    rows = surface.edge_rows(displacement)
    if rows is not None:
        rotation = cross_section_rotation(rows[0], rows[1], surface.s)
        description["cross_section_rotation"] = rotation
    return description
