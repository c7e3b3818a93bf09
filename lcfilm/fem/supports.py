"""The film's supports as Dirichlet conditions: a clamped end, the half model's mirror plane, and the point
constraints that remove the rigid motions of a free film (statically determinate, so they strain nothing)."""

from __future__ import annotations

import dolfinx.fem
import dolfinx.mesh
import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

from ..scene import Scene, SceneError
from .mesh import plane_tolerance

CLAMPED_ENDS = {"x-min": ("min",), "x-max": ("max",), "x-both": ("min", "max")}


def supports(scene: Scene, V, kin) -> list:
    """The Dirichlet conditions of a scene on the displacement space ``V`` of a model with kinematics ``kin``."""
    bcs = symmetry_plane(V) if kin.mirror else []
    clamp = scene.supports.clamp
    if clamp in CLAMPED_ENDS:
        return bcs + [clamped_ends(V, kin, clamp)]
    if scene.dynamics is not None:
        return bcs  # inertia holds the rigid motions: a point constraint would push the film about
    return bcs + rigid_body_constraints(scene, V, kin, in_plane_only=scene.contact is not None)


def clamped_ends(V, kin, clamp: str):
    """u = 0 on the boundary facets at the film's smallest and/or largest x."""
    fdim = V.mesh.topology.dim - 1
    dofs = dolfinx.fem.locate_dofs_topological(V, fdim, clamped_facets(V.mesh, clamp))
    return dolfinx.fem.dirichletbc(np.zeros(kin.gdim, dtype=PETSc.ScalarType), dofs, V)


def clamped_facets(mesh, clamp: str) -> np.ndarray:
    """The boundary facets at the film's smallest and/or largest x (``supports.clamp``)."""
    comm = mesh.comm
    fdim = mesh.topology.dim - 1
    x = mesh.geometry.x
    facets = []
    low = comm.allreduce(x[:, 0].min() if len(x) else np.inf, op=MPI.MIN)
    high = comm.allreduce(x[:, 0].max() if len(x) else -np.inf, op=MPI.MAX)
    tol = plane_tolerance(mesh)  # relative to the film: a scene in metres or in mm finds the same facets
    for end in CLAMPED_ENDS[clamp]:
        xc = low if end == "min" else high
        found = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda p, xc=xc, tol=tol: np.abs(p[0] - xc) < tol)
        if comm.allreduce(len(found), op=MPI.SUM) == 0:
            raise SceneError("supports.clamp", f"{clamp!r}: the outline has no edge at its {end}imum x "
                             f"(x = {xc:.6g}), only a corner: expected an outline with a straight edge there to "
                             "clamp, or clamp = 'none'")
        facets.append(found)
    return np.unique(np.concatenate(facets)).astype(np.int32)


def symmetry_plane(V) -> list:
    """The half model's mirror plane y = 0: no displacement across it."""
    fdim = V.mesh.topology.dim - 1
    tol = plane_tolerance(V.mesh)
    facets = dolfinx.mesh.locate_entities_boundary(V.mesh, fdim, lambda p: np.abs(p[1]) < tol)
    sub = V.sub(1)
    dofs = dolfinx.fem.locate_dofs_topological(sub, fdim, facets)
    return [dolfinx.fem.dirichletbc(PETSc.ScalarType(0), dofs, sub)]


def rigid_body_constraints(scene: Scene, V, kin, in_plane_only: bool = False) -> list:
    """The point constraints of ``kin.rigid_constraints`` at the nodes nearest the film's bottom centre, a
    point a quarter of its extent along x from it, and one as far along y."""
    comm = V.mesh.comm
    coords = kin.reference_points(V.tabulate_dof_coordinates())
    owned = coords[: V.dofmap.index_map.size_local]
    centre = comm.allreduce(owned.sum(axis=0), op=MPI.SUM) / comm.allreduce(len(owned), op=MPI.SUM)
    extent = scene.geometry.in_plane_extent()
    bottom = np.array([centre[0], 0.0 if kin.mirror else centre[1], 0.0])
    along_x = bottom + np.array([0.25 * extent, 0.0, 0.0])
    across = bottom + np.array([0.0, 0.25 * extent, 0.0])
    if hasattr(kin, "rigid_targets"):  # a ring: the point on the plate, the one across from it, one beside it
        bottom, along_x, across = kin.rigid_targets(scene.geometry.width)
    bcs = []
    block = kin.gdim
    for target, components in kin.rigid_constraints(bottom, along_x, across, in_plane_only):
        node = nearest_node(V, owned, target)
        for comp in components:
            dofs = np.array([node * block + comp], dtype=np.int32) if node is not None else np.zeros(0, np.int32)
            bcs.append(dolfinx.fem.dirichletbc(PETSc.ScalarType(0), dofs, V.sub(comp)))
    return bcs


def nearest_node(V, owned: np.ndarray, target: np.ndarray) -> int | None:
    """This rank's local index (owned or ghost) of the node nearest ``target`` over all ranks; None where
    the rank does not hold it. Every rank that holds a constrained node must mark it: one that ghosts
    it unmarked assembles into its row and column, so the constraint's Jacobian is wrong (measured on
    2 ranks: Newton's first step off the serial one by 0.5 %, and the flat Modes–Warner disk never
    converged)."""
    comm = V.mesh.comm
    d = np.linalg.norm(owned - target, axis=1) if len(owned) else np.array([np.inf])
    local = int(np.argmin(d))
    best = comm.allreduce((float(d[local]), comm.rank), op=MPI.MINLOC)
    imap = V.dofmap.index_map
    start = imap.local_range[0]
    node = comm.bcast(start + local if best[1] == comm.rank else None, root=best[1])
    if start <= node < start + imap.size_local:
        return node - start
    ghost = np.flatnonzero(np.asarray(imap.ghosts) == node)
    return int(imap.size_local + ghost[0]) if len(ghost) else None
