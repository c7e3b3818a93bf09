"""Meshes: shapes, thickness profiles and plies have the volumes geometry says."""

import math

import dolfinx.fem
import numpy as np
import pytest
import ufl
from mpi4py import MPI

from lcfilm.fem.mesh import MeshSpec, build_mesh, cache_dir, ply_index_per_cell
from lcfilm.scene import Geometry, Thickness


def volume(film, ply=None) -> float:
    dx = ufl.Measure("dx", domain=film.mesh, subdomain_data=film.ply_tags)
    measure = dx if ply is None else dx(ply + 1)
    one = dolfinx.fem.Constant(film.mesh, 1.0)
    local = dolfinx.fem.assemble_scalar(dolfinx.fem.form(one * measure))
    return film.mesh.comm.allreduce(local, op=MPI.SUM)


@pytest.mark.parametrize(
    "geometry, area",
    [
        (Geometry(shape="rectangle", length=4.0, width=1.0), 4.0),
        (Geometry(shape="polygon", vertices=((0, 0), (3, 0), (0, 2))), 3.0),
        (Geometry(shape="disk", radius=2.0), math.pi * 4.0),
        (Geometry(shape="sector", radius=2.0, angle=90.0), math.pi),
    ],
)
@pytest.mark.parametrize("cell", ["hexahedron", "tetrahedron"])
def test_shape_volume(geometry, area, cell):
    h = 0.05
    geometry = Geometry(**{**geometry.__dict__, "thickness": Thickness(kind="uniform", value=h)})
    film = build_mesh(MeshSpec(geometry, (1.0,), 0.25, (2,), cell))
    assert film.mesh.topology.cell_type.name == cell
    # Curved outlines are polygonal: the error is O(size²/R²).
    assert volume(film) == pytest.approx(area * h, rel=2e-2 if geometry.shape in ("disk", "sector") else 1e-12)


def test_linear_taper_and_plies():
    thickness = Thickness(kind="linear", start=0.05, end=0.02, start_point=(0.0, 0.0), end_point=(10.0, 0.0))
    geometry = Geometry(shape="rectangle", length=10.0, width=2.0, thickness=thickness)
    film = build_mesh(MeshSpec(geometry, (0.3, 0.7), 0.5, (1, 2)))
    total = 10.0 * 2.0 * 0.035
    assert volume(film) == pytest.approx(total, rel=1e-12)
    assert volume(film, 0) == pytest.approx(0.3 * total, rel=1e-12)
    assert volume(film, 1) == pytest.approx(0.7 * total, rel=1e-12)
    plies = ply_index_per_cell(film)
    assert set(np.unique(plies[: film.mesh.topology.index_map(3).size_local])) <= {0, 1}
    z = film.mesh.geometry.x
    assert z[:, 2].max() <= 0.05 + 1e-12


def test_radial_thickness_volume():
    thickness = Thickness(kind="radial", center=(0.0, 0.0), inner=0.05, outer=0.02, radius=2.0)
    film = build_mesh(MeshSpec(Geometry(shape="disk", radius=2.0, thickness=thickness), (1.0,), 0.2, (1,)))
    # ∫ h dA = 2π ∫ (0.05 − 0.03 r/2) r dr over [0, 2] = 2π (0.1 − 0.08)
    assert volume(film) == pytest.approx(2 * math.pi * (0.05 * 2.0 - 0.03 * 8.0 / 6.0), rel=2e-2)


def test_meshes_are_cached():
    geometry = Geometry(shape="rectangle", length=3.0, width=1.0, thickness=Thickness(value=0.1))
    spec = MeshSpec(geometry, (1.0,), 0.5, (1,))
    build_mesh(spec)
    path = cache_dir() / f"{spec.key()}.npz"
    assert path.exists()
    stamp = path.stat().st_mtime_ns
    build_mesh(spec)
    assert path.stat().st_mtime_ns == stamp
    # The thickness is applied after meshing, so it does not enter the key.
    other = MeshSpec(Geometry(shape="rectangle", length=3.0, width=1.0, thickness=Thickness(value=0.2)),
                     (1.0,), 0.5, (1,))
    assert other.key() == spec.key()


def test_ply_fractions_that_vary_with_thickness():
    """Each ply takes its tabulated share of the local thickness: here f₀(h) = 10 h (mm), f₁ = 1 − f₀."""
    from lcfilm.scene import Ply, Scene, Table

    thickness = Thickness(kind="linear", start=0.05, end=0.02, start_point=(0.0, 0.0), end_point=(10.0, 0.0))
    geometry = Geometry(shape="rectangle", length=10.0, width=2.0, thickness=thickness)
    bottom = Table((0.02, 0.05), (0.2, 0.5), x_name="thickness")
    top = Table((0.02, 0.05), (0.8, 0.5), x_name="thickness")
    scene = Scene(geometry=geometry, layers=(Ply(fraction=bottom, tilt=90.0), Ply(fraction=top, index=1)))
    assert scene.varying_ply_fractions
    film = build_mesh(MeshSpec(geometry, (0.2, 0.8), 0.5, (1, 2), local_fractions=scene.ply_fractions_at))
    # ∫ f₀ h dA = 2 ∫ 10 h² dx, h linear: ∫ h² dx = L (h₀² + h₀h₁ + h₁²)/3. Straight cell edges under
    # the parabolic ply boundary cost O(size²) (3e-4 here).
    bottom_volume = 2.0 * 10.0 * 10.0 * (0.05**2 + 0.05 * 0.02 + 0.02**2) / 3.0
    assert volume(film) == pytest.approx(2.0 * 10.0 * 0.035, rel=1e-12)
    assert volume(film, 0) == pytest.approx(bottom_volume, rel=1e-3)
    assert volume(film, 0) != pytest.approx(0.2 * 0.7, rel=0.1)  # not the nominal fraction


def test_ply_fractions_must_sum_to_one_at_every_thickness():
    from lcfilm.scene import Ply, Scene, SceneError, Table

    bottom = Table((0.02, 0.05), (0.2, 0.5), x_name="thickness")
    top = Table((0.02, 0.03, 0.05), (0.8, 0.6, 0.5), x_name="thickness")  # 0.9 at 0.03 mm
    with pytest.raises(SceneError, match=r"layers: .*summing to 1 at thickness 0.03 mm"):
        Scene(layers=(Ply(fraction=bottom), Ply(fraction=top, index=1)))
    with pytest.raises(SceneError, match=r"layers\[0\].fraction: expected a table against thickness"):
        Ply(fraction=Table((20.0, 30.0), (0.5, 0.5)))


@pytest.mark.parametrize("shape,size", [("disk", 0.625), ("disk", 0.5), ("disk", 0.37), ("sector", 0.97),
                                        ("sector", 0.48)])
def test_a_shell_outline_has_nodes_at_its_default_centerlines_ends(shape, size):
    """The shell's triangles take a disk's circle as four arcs and a sector's arc as two: with gmsh's one arc, a
    size of 0.625 mm on a 5 mm disk left an odd number of chords, (−R, 0) outside the mesh, and the scene's
    default centerline (from (−R, 0) to (R, 0); a sector's from its apex to its arc's middle, off the mesh for
    the 10 mm quarter disk at 0.97 and 0.48 mm) refused."""
    geometry = Geometry(shape=shape, radius=5.0 if shape == "disk" else 10.0, angle=90.0,
                        thickness=Thickness(kind="uniform", value=0.02))
    film = build_mesh(MeshSpec(geometry, (1.0,), size, (), cell="triangle", model="shell"))
    x = film.mesh.geometry.x[:, :2]
    for end in geometry.default_centerline() + ((geometry.radius, 0.0),):
        nearest = MPI.COMM_WORLD.allreduce(float(np.min(np.linalg.norm(x - end, axis=1), initial=np.inf)), op=MPI.MIN)
        assert nearest < 1e-12
