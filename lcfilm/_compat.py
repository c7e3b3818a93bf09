"""The only module that knows which dolfinx version is installed.

Supported: dolfinx 0.5.2 (Debian 12, PETSc 3.18) and dolfinx 0.9.0
(Debian 13, PETSc 3.22). Everything else in lcfilm calls these helpers.
"""

from __future__ import annotations

import dolfinx
import dolfinx.fem
import dolfinx.fem.petsc
import dolfinx.geometry
import numpy as np
import ufl
from petsc4py import PETSc

DOLFINX_VERSION = tuple(int(p) for p in dolfinx.__version__.split(".")[:2])
NEW_API = DOLFINX_VERSION >= (0, 8)


def library_versions() -> dict[str, str]:
    """dolfinx's and PETSc's versions, as the results record them."""
    return {"dolfinx": dolfinx.__version__, "petsc": ".".join(str(v) for v in PETSc.Sys.getVersion())}


def vector_space(mesh, family: str, degree: int, dim: int | None = None):
    """Vector-valued Lagrange/DG space: the mesh's dimension of components, or ``dim`` (a shell's
    displacement has 3 on its 2D mesh)."""
    dim = dim or mesh.geometry.dim
    if NEW_API:
        return dolfinx.fem.functionspace(mesh, (family, degree, (dim,)))
    return dolfinx.fem.VectorFunctionSpace(mesh, (family, degree), dim=dim)


def tensor_space(mesh, family: str, degree: int, shape: tuple[int, int] | None = None):
    """Tensor-valued space, gdim × gdim unless ``shape`` (the director tensor n⊗n is 3×3 on any mesh)."""
    gdim = mesh.geometry.dim
    shape = shape or (gdim, gdim)
    if NEW_API:
        return dolfinx.fem.functionspace(mesh, (family, degree, shape))
    return dolfinx.fem.TensorFunctionSpace(mesh, (family, degree), shape=shape)


def scalar_space(mesh, family: str, degree: int):
    if NEW_API:
        return dolfinx.fem.functionspace(mesh, (family, degree))
    return dolfinx.fem.FunctionSpace(mesh, (family, degree))


def petsc_vec(function) -> PETSc.Vec:
    """The PETSc vector wrapping a Function's values."""
    if NEW_API:
        return function.x.petsc_vec
    return function.vector


def interpolation_points(V) -> np.ndarray:
    points = V.element.interpolation_points
    return points() if callable(points) else points


def compile_expression(expr, V):
    """A UFL expression compiled for interpolation into V (compile once, interpolate often)."""
    return dolfinx.fem.Expression(expr, interpolation_points(V))


def interpolate_expression(function, expr) -> None:
    """Interpolate a UFL expression (or a compiled one) into ``function``."""
    if not isinstance(expr, dolfinx.fem.Expression):
        expr = compile_expression(expr, function.function_space)
    function.interpolate(expr)
    function.x.scatter_forward()


def apply_lifting(b, a, bcs, x0, scale: float) -> None:
    if NEW_API:
        dolfinx.fem.petsc.apply_lifting(b, [a], bcs=[bcs], x0=[x0], alpha=scale)
    else:
        dolfinx.fem.petsc.apply_lifting(b, [a], bcs=[bcs], x0=[x0], scale=scale)


def set_bc(b, bcs, x0, scale: float) -> None:
    if NEW_API:
        dolfinx.fem.petsc.set_bc(b, bcs, x0, alpha=scale)
    else:
        dolfinx.fem.petsc.set_bc(b, bcs, x0, scale)


def create_mesh(comm, cells, x, cell: str, facet_ghosts: bool = False):
    """Distributed mesh of degree-1 ``cell``s (dolfinx vertex ordering) from rank-0 arrays; the geometric
    dimension is the number of columns of ``x`` (3, or 2 for the section's quadrilaterals). ``facet_ghosts``:
    the cells across each partition facet ghosted, which interior-facet integrals need (the shell's penalty);
    dolfinx 0.5 does so by default, 0.9 not."""
    import dolfinx.mesh

    gdim = x.shape[1]
    if NEW_API:
        import basix.ufl

        domain = ufl.Mesh(basix.ufl.element("Lagrange", cell, 1, shape=(gdim,)))
        if facet_ghosts:
            partitioner = dolfinx.mesh.create_cell_partitioner(dolfinx.mesh.GhostMode.shared_facet)
            return dolfinx.mesh.create_mesh(comm, cells, x, domain, partitioner=partitioner)
        return dolfinx.mesh.create_mesh(comm, cells, x, domain)
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", ufl.Cell(cell, geometric_dimension=gdim), 1))
    if facet_ghosts:
        return dolfinx.mesh.create_mesh(comm, cells, x, domain, ghost_mode=dolfinx.mesh.GhostMode.shared_facet)
    return dolfinx.mesh.create_mesh(comm, cells, x, domain)


def geometry_dofmap(mesh) -> np.ndarray:
    """Cell → geometry node indices as a 2D array."""
    dofmap = mesh.geometry.dofmap
    if isinstance(dofmap, np.ndarray):
        return dofmap
    return dofmap.array.reshape(dofmap.num_nodes, -1)


def bounding_box_tree(mesh):
    tdim = mesh.topology.dim
    if hasattr(dolfinx.geometry, "bb_tree"):
        return dolfinx.geometry.bb_tree(mesh, tdim)
    return dolfinx.geometry.BoundingBoxTree(mesh, tdim)


def colliding_cells(mesh, tree, points: np.ndarray):
    """For each point, the local cells that contain it (AdjacencyList)."""
    if hasattr(dolfinx.geometry, "compute_collisions_points"):
        candidates = dolfinx.geometry.compute_collisions_points(tree, points)
    else:
        candidates = dolfinx.geometry.compute_collisions(tree, points)
    return dolfinx.geometry.compute_colliding_cells(mesh, candidates, points)


def vtk_file(comm, filename: str):
    return dolfinx.io.VTKFile(comm, filename, "w")
