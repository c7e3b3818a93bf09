"""Where the film's displacement nodes are, against the plate: reference positions, thickness, deformed
heights, penetration, each cell's gap and its distance from the region that touches."""

from __future__ import annotations

import functools

import numpy as np
from mpi4py import MPI
from scipy.spatial import cKDTree


class FilmNodes:
    """The displacement's nodes on this rank (owned, then ghosts) and the deformed state's heights."""

    def __init__(self, V, u, kin, thickness):
        self.V, self.u, self.kin, self.thickness = V, u, kin, thickness
        self.comm = V.mesh.comm

    @functools.cached_property
    def reference(self) -> np.ndarray:
        """Reference positions (n, 3) of the displacement's nodes on this rank, owned then ghosts."""
        return self.kin.reference_points(self.V.tabulate_dof_coordinates())

    @functools.cached_property
    def spatial(self) -> np.ndarray:
        """Where those nodes are in space before the displacement (a ring's mesh is not its flat strip)."""
        return self.kin.spatial_points(self.V.tabulate_dof_coordinates())

    @functools.cached_property
    def owned_thickness(self) -> np.ndarray:
        """The film's thickness at the owned nodes' reference positions (every step's penetration divides by it)."""
        nodes = self.reference[: self.V.dofmap.index_map.size_local]
        return self.thickness.evaluate(nodes[:, 0], nodes[:, 1])

    def owned_heights(self) -> tuple[np.ndarray, np.ndarray]:
        """The owned nodes' reference positions and their deformed heights z + u_z (z is the last component)."""
        block = self.kin.gdim
        owned = self.V.dofmap.index_map.size_local
        return self.reference[:owned], (self.spatial[:owned, 2]
                                        + self.u.x.array[: owned * block].reshape(-1, block)[:, -1])

    def penetration_ratio(self, plane: float) -> float:
        """The largest penetration of the plate over the nodes, per local thickness (the at-rest bound is 1 %);
        0 where nothing penetrates."""
        _, height = self.owned_heights()
        depth = (plane - height) / self.owned_thickness
        local = float(depth.max()) if len(depth) else -np.inf
        return max(self.comm.allreduce(local, op=MPI.MAX), 0.0)

    def cell_gaps(self, midpoints: np.ndarray, plane: float) -> np.ndarray:
        """Each local cell's gap (mm) between the film's lower face and the plate, in the current state: at
        the cell's in-plane position, the lower of the bottom and top faces' nearest nodes (either face may
        be down), less the plane; 0 where it touches or penetrates. The faces' nodes are gathered from every
        rank (a column of cells may span ranks)."""
        nodes, height = self.owned_heights()
        thickness = self.thickness.evaluate(nodes[:, 0], nodes[:, 1])
        lowest = np.full(len(midpoints), np.inf)
        for face in (np.abs(nodes[:, 2]) <= 1e-9 * thickness, np.abs(nodes[:, 2] - thickness) <= 1e-9 * thickness):
            xy = np.vstack(self.comm.allgather(nodes[face, :2]))
            z = np.concatenate(self.comm.allgather(height[face]))
            if len(z) == 0:  # the shell's nodes are its bottom face's
                continue
            _, nearest = cKDTree(xy).query(midpoints[:, :2])
            lowest = np.minimum(lowest, z[nearest])
        return np.maximum(lowest - plane, 0.0)

    def contact_distances(self, midpoints: np.ndarray, plane: float, gap: float) -> np.ndarray | None:
        """Each local cell's in-plane reference distance (mm; a ring's along its strip) from the region where the
        film touches the plate (its nodes within ``gap`` of it, or below, in the current state); None where none
        does. The region is the touching nodes' neighbourhoods: a midpoint whose nearest node touches is at 0, others at
        their distance to the nearest touching node less that to their nearest node (a cell's half-width,
        about)."""
        owned, height = self.owned_heights()
        touching = np.vstack(self.comm.allgather(owned[height - plane <= gap, :2]))
        if len(touching) == 0:
            return None
        ring = getattr(self.kin, "ring", None)
        if ring is not None:  # a ring's distances run along its strip, across the joint either way
            touching = np.vstack([touching + np.array([shift, 0.0]) for shift in (-ring.length, 0.0, ring.length)])
        to_region, _ = cKDTree(touching).query(midpoints[:, :2])
        to_nearest, _ = cKDTree(self.reference[:, :2]).query(midpoints[:, :2])
        return np.maximum(to_region - to_nearest, 0.0)
