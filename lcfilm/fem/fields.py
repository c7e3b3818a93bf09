"""The film's per-cell data: which ply each cell is in, its director, and the DG0 material fields.

Every material value is one number per cell (DG0): the five stiffness coefficients, the eigenstrains and
their temperature rates, the eigenstrain of the mixed-Newton stress, the density; the director is held as
its structural tensor N = n⊗n, a DG0 tensor field. A temperature (one, or one per cell) refreshes them.
"""

from __future__ import annotations

import dolfinx.fem
import dolfinx.mesh
import numpy as np

from .. import _compat
from ..plan.director import cell_directors
from ..plan.material import material_values
from ..scene import Scene
from .mesh import FilmMesh, ply_index_per_cell

MATERIAL_FIELDS = ("lam", "mu_T", "mu_L", "a", "b", "eps_par", "eps_perp")
RATES = tuple(f"{name}_rate" for name in MATERIAL_FIELDS)
STRESS_EIGENSTRAIN = ("eps_par_s", "eps_perp_s")


class CellData:
    """Each local cell (owned, then ghosts): its ply, reference midpoint (x, y, z), thickness fraction ζ and
    director."""

    def __init__(self, scene: Scene, film: FilmMesh, kin):
        mesh = film.mesh
        tdim = mesh.topology.dim
        imap = mesh.topology.index_map(tdim)
        self.count = imap.size_local + imap.num_ghosts
        self.owned = imap.size_local
        self.ply_index = ply_index_per_cell(film)
        cells = np.arange(self.count, dtype=np.int32)
        self.midpoints = kin.reference_points(dolfinx.mesh.compute_midpoints(mesh, tdim, cells))
        self.thickness = kin.thickness(scene.geometry.thickness).evaluate(self.midpoints[:, 0], self.midpoints[:, 1])
        self.zeta = np.clip(self.midpoints[:, 2] / self.thickness, 0.0, 1.0)
        self.directors = cell_directors(scene.director, scene.plies, self.ply_index, self.midpoints, self.zeta)

    def per_ply(self, values) -> np.ndarray:
        """One value per ply → one per local cell."""
        return np.asarray(values)[self.ply_index]


class MaterialFields:
    """The DG0 fields the constitutive law is written on, and their refresh at a temperature."""

    def __init__(self, scene: Scene, mesh, cells: CellData):
        self.scene, self.cells = scene, cells
        Q = _compat.scalar_space(mesh, "DG", 0)
        T = _compat.tensor_space(mesh, "DG", 0, (3, 3))
        self.space = Q
        self.cell_dofs = dg0_cell_dofs(Q, cells.count)
        self.N = dolfinx.fem.Function(T, name="director_tensor")
        nn = np.einsum("ci,cj->cij", cells.directors, cells.directors).reshape(cells.count, 9)
        self.N.x.array.reshape(-1, 9)[dg0_cell_dofs(T, cells.count)] = nn
        self.N.x.scatter_forward()
        names = MATERIAL_FIELDS + STRESS_EIGENSTRAIN + RATES
        self.functions = {name: dolfinx.fem.Function(Q, name=name) for name in names}
        self._recent: dict[tuple, np.ndarray] = {}  # temperatures (ndim, bytes) → values, the last four
        self.ply_id = self.cell_function("ply", cells.ply_index.astype(float))
        self.density = self.cell_function("density", cells.per_ply([scene.ply_material(i).density
                                                                     for i in range(len(scene.plies))]))

    def cell_function(self, name: str, per_cell: np.ndarray) -> dolfinx.fem.Function:
        """A DG0 function holding one value per local cell."""
        function = dolfinx.fem.Function(self.space, name=name)
        function.x.array[self.cell_dofs] = per_cell
        function.x.scatter_forward()
        return function

    def values(self, T) -> np.ndarray:
        """(λ, μT, μL, a, b, ε∥, ε⊥) per local cell at T: one temperature, or one per local cell. The last few
        are kept: a time step sets the same temperatures at each Newton iteration (the mixed Newton's stress)."""
        key = (np.ndim(T), np.asarray(T, dtype=float).tobytes())
        if key not in self._recent:
            if len(self._recent) >= 4:
                self._recent.pop(next(iter(self._recent)))
            values = self._values(T)
            values.setflags(write=False)  # shared by every caller
            self._recent[key] = values
        return self._recent[key]

    def _values(self, T) -> np.ndarray:
        plies = len(self.scene.plies)
        ply_index = self.cells.ply_index
        if np.ndim(T) == 0:
            table = np.vstack([material_values(self.scene.ply_material(i), T) for i in range(plies)])
            return table[ply_index]
        T = np.asarray(T, dtype=float)
        values = np.empty((len(T), len(MATERIAL_FIELDS)))
        for i in range(plies):
            cells = ply_index == i
            values[cells] = material_values(self.scene.ply_material(i), T[cells])
        return values

    def fill(self, per_cell: np.ndarray, names: tuple[str, ...]) -> None:
        for k, name in enumerate(names):
            function = self.functions[name]
            function.x.array[self.cell_dofs] = per_cell[:, k]
            function.x.scatter_forward()

    def set_temperature(self, T) -> None:
        """Moduli and eigenstrains at T (a number, or one per local cell), and their temperature rates (which
        only a quasi-static continuation's ∂R/∂T needs: a time step sets the material several times, and
        skips them)."""
        self.fill(self.values(T), MATERIAL_FIELDS)
        if self.scene.dynamics is not None:
            return
        # Central differences: exact for constant α and inside the linear pieces of a table.
        h = 1e-4
        self.fill((self.values(np.add(T, h)) - self.values(np.subtract(T, h))) / (2 * h), RATES)

    def set_stress_temperature(self, T) -> None:
        """Temperature (a number or per cell) of the eigenstrain in the mixed-Newton stress."""
        self.fill(self.values(T)[:, -2:], STRESS_EIGENSTRAIN)


def dg0_cell_dofs(V, num_cells: int) -> np.ndarray:
    """DG0 dof (block) index of every local cell."""
    return np.array([V.dofmap.cell_dofs(c)[0] for c in range(num_cells)], dtype=np.int32)
