"""Which model a scene allows: the strip's x–z section, a mirror-symmetric half, or the whole 3D film.

The section (plane stress or plane strain across the width, ``plan.section``) holds a film whose thickness,
director and temperature vary only along x and whose bending is cylindrical about y: a rectangle, or an
outline mirror-symmetric about the x axis, its width w(x) weighting the section; the half holds the side
y >= 0 of a film that its mirror image y → −y maps onto
itself. ``choose`` takes the cheapest model a scene allows (``[model] kind = "auto"``) or checks the
one it names; every condition that fails is named, so ``lcfilm check`` can say why.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..scene import Scene, SceneError
from .checks import SLENDERNESS_LIMIT, slenderness
from .director import director_vectors, in_plane_angle, tilt_and_twist

ORDER = ("section", "half", "3d")  # cheapest first (the shell: for films more slender than these resolve)
MIRROR = np.diag([1.0, -1.0, 1.0])
RING_MODELS = ("geometry.shape = 'ring': a ring is modelled by its x–z section or as a 3D film (the half and "
                     "the shell rings are not built yet)")


@dataclass(frozen=True)
class Eligibility:
    model: str
    failed: tuple[str, ...]  # the conditions that do not hold; empty when the scene allows the model

    @property
    def allowed(self) -> bool:
        return not self.failed


@dataclass(frozen=True)
class Choice:
    model: str
    reason: str
    checks: tuple[Eligibility, ...]


def _temperatures(scene: Scene) -> np.ndarray:
    return np.linspace(*scene.temperature.span, 21)


def _sample_points(scene: Scene, count: int = 9) -> np.ndarray:
    """(x, y) points over the outline's bounding box (the director needs no point inside)."""
    g = scene.geometry
    if g.is_strip:
        xs, ys = np.linspace(0.0, g.length, count), np.linspace(-g.width / 2, g.width / 2, count)
    elif g.shape == "polygon":
        v = np.array(g.vertices)
        xs, ys = np.linspace(v[:, 0].min(), v[:, 0].max(), count), np.linspace(v[:, 1].min(), v[:, 1].max(), count)
    else:
        xs = ys = np.linspace(-g.radius, g.radius, count)
    x, y = np.meshgrid(xs, ys)
    return np.column_stack([x.ravel(), y.ravel()])


def directors_at(scene: Scene, xy: np.ndarray, zeta_samples: int = 21) -> np.ndarray:
    """Director vectors (plies or ζ samples, points, 3) at in-plane points."""
    gamma = in_plane_angle(scene.director.in_plane, xy[:, 0], xy[:, 1])
    if scene.director.profile == "layers":
        profile = [(np.radians(p.tilt), np.radians(p.angle)) for p in scene.plies]
    else:
        theta, phi = tilt_and_twist(scene.director, np.linspace(0.0, 1.0, zeta_samples))
        profile = list(zip(theta, phi))
    return np.array([director_vectors(np.full_like(gamma, t), np.full_like(gamma, f), gamma) for t, f in profile])


def _mirror_symmetric(vertices) -> bool:
    """Whether a polygon's mirror image y → −y is itself: each mirrored vertex among the vertices."""
    from scipy.spatial import cKDTree  # n log n, not n²

    v = np.array(vertices, dtype=float)
    distance, _ = cKDTree(v * np.array([1.0, -1.0])).query(v)
    return distance.max() <= 1e-9 * max(np.abs(v).max(), 1.0)


def section_eligibility(scene: Scene) -> Eligibility:
    failed = []
    g = scene.geometry
    if g.shape not in ("rectangle", "polygon", "ring"):
        failed.append(f"geometry.shape is {g.shape!r}: the section needs a rectangle, a ring, or a polygon "
                      "mirror-symmetric about the x axis")
    elif g.shape == "polygon" and not _mirror_symmetric(g.vertices):
        failed.append("geometry.vertices are not mirror-symmetric about the x axis (y → −y): the section stands for "
                      "a film that curls about y alike across its width, which a skewed outline (a parallelogram) "
                      "does not; the 3D model holds it")
    t = g.thickness
    if t.kind == "radial" or (t.kind == "linear" and t.start_point[1] != t.end_point[1]):
        failed.append("geometry.thickness varies across the width (y): the section needs h(x)")
    if scene.director.in_plane.pattern != "uniform":
        failed.append(f"director.in_plane.pattern is {scene.director.in_plane.pattern!r}: the section needs a "
                      "director that does not vary across the width")
    else:
        n = directors_at(scene, np.zeros((1, 2)))
        if np.abs(n[..., 1]).max() > 1e-9:
            failed.append("the director leaves the x–z plane (a ply or profile angle not 0° or 180°, nor "
                          "homeotropic): it shears the strip across its width")
    # ε*_yy = ε⊥ in every ply when the director lies in the x–z plane: equal through the thickness, or
    # the strip would bend across its width as well.
    spread = max(np.ptp([scene.ply_material(i).strains(float(T))[1] for i in range(len(scene.plies))])
                 for T in _temperatures(scene))
    if spread > 1e-12:
        failed.append(f"the plies' strains across the director differ (by up to {spread:.3g}): the strip bends "
                      "across its width too")
    if scene.output.centerline is not None:
        (_, y0), (_, y1) = scene.output.centerline
        if y0 != y1:
            failed.append("output.centerline is not parallel to x")
    temperature = scene.temperature
    if temperature.kind == "function":
        failed.append("temperature.kind 'function' may vary across the width")
    elif temperature.kind == "gradient" and temperature.from_point[1] != temperature.to_point[1]:
        failed.append("the temperature gradient has a component across the width (y)")
    return Eligibility("section", tuple(failed))


def half_eligibility(scene: Scene) -> Eligibility:
    failed = []
    g = scene.geometry
    if g.shape == "ring":
        failed.append(RING_MODELS)
    if g.shape == "sector":
        failed.append("geometry.shape 'sector' (from 0° to its angle) is not symmetric about y = 0")
    elif g.shape == "polygon" and not _mirror_symmetric(g.vertices):
        failed.append("geometry.vertices are not symmetric about y = 0")
    t = g.thickness
    if (t.kind == "linear" and t.start_point[1] != t.end_point[1]) or (t.kind == "radial" and t.center[1] != 0):
        failed.append("geometry.thickness is not symmetric about y = 0")
    xy = _sample_points(scene)
    n = directors_at(scene, xy)
    n_mirror = directors_at(scene, xy * np.array([1.0, -1.0]))
    alignment = np.abs(np.einsum("...i,ij,...j->...", n_mirror, MIRROR, n))
    if alignment.min() < 1.0 - 1e-9:
        failed.append("the director field is not mirror-symmetric about y = 0")
    if scene.output.centerline is not None:
        (_, y0), (_, y1) = scene.output.centerline
        if min(y0, y1) < 0:
            failed.append("output.centerline has points at y < 0 (the half holds y >= 0)")
    temperature = scene.temperature
    if temperature.kind == "function":
        failed.append("temperature.kind 'function' need not be symmetric about y = 0")
    elif temperature.kind == "gradient" and temperature.from_point[1] != temperature.to_point[1]:
        failed.append("the temperature gradient is not symmetric about y = 0")
    return Eligibility("half", tuple(failed))


def shell_eligibility(scene: Scene) -> Eligibility:
    """What the shell (``fem.shell_problem``) holds: a film, static or moving, under gravity and on the plate,
    at a temperature that is uniform or varies over the film but not through its thickness (the stack is at one
    temperature per cell)."""
    failed = []
    if scene.geometry.shape == "ring":
        failed.append(RING_MODELS)
    if scene.dynamics is not None and scene.dynamics.damping_stiffness:
        failed.append("dynamics.damping.stiffness: the shell's damping is mass-proportional only (the stiffness "
                      "part is the solid models' 3D material tangent)")
    if scene.contact is not None and scene.contact.points == "lobatto":
        # A scene that names kind = "shell" gets gauss by default (Scene); under auto the default is the solid
        # models' lobatto, which the shell would otherwise ignore without a word.
        failed.append("contact.points = 'lobatto': the shell's triangles have no Lobatto points; its plate acts at "
                      "the face's Gauss points (contact.points = 'gauss', the default of kind = 'shell')")
    if scene.temperature.kind == "function":
        failed.append("temperature.kind = 'function': a function of (x, y, z) may vary through the thickness, "
                      "and the shell's stack is at one temperature per cell")
    model = scene.model
    if model.degree == 1:
        failed.append("model.degree = 1: the shell's bending strain is the displacement's second derivative, zero "
                      "in a degree-1 cell")
    solid_keys = [key for key, unset in (("cells_through_thickness", model.cells_through_thickness is None),
                                         ("cell", model.cell == "hexahedron"), ("across", model.across == "auto"))
                  if not unset]
    if solid_keys:
        failed.append(", ".join(f"model.{key}" for key in solid_keys) + " set: the solid models' mesh, not the "
                      "shell's")
    return Eligibility("shell", tuple(failed))


def choose(scene: Scene) -> Choice:
    """The model for a scene: ``[model] kind``, or under "auto" the cheapest the scene allows."""
    checks = (section_eligibility(scene), half_eligibility(scene))
    by_name = {c.model: c for c in checks}
    kind = scene.model.kind
    if kind == "3d":
        return Choice("3d", "model.kind = '3d'", checks)
    if kind == "shell":
        by_name["shell"] = shell_eligibility(scene)
    if kind != "auto":
        check = by_name[kind]
        if not check.allowed:
            raise SceneError("model.kind", f"{kind!r} does not hold this scene: " + "; ".join(check.failed))
        return Choice(kind, f"model.kind = {kind!r}", checks)
    solid = _cheapest_solid(scene, checks)
    shell = shell_eligibility(scene)
    ratio = slenderness(scene, solid.model)
    if ratio > SLENDERNESS_LIMIT and shell.allowed:
        return Choice("shell", f"auto: the film's span is {ratio:.4g} thinnest thicknesses, more slender than the "
                      f"solid models resolve ({SLENDERNESS_LIMIT:g})", (*checks, shell))
    return replace(solid, checks=(*checks, shell))


def _cheapest_solid(scene: Scene, checks: tuple[Eligibility, ...]) -> Choice:
    """Auto's choice among the solid models: the cheapest the scene allows."""
    for check in checks:
        if check.allowed and check.model == "section" and scene.model.fidelity == "accurate":
            # The section approximates (plane stress across the width, no clamp boundary layer); accurate
            # is the converged 3D answer it is measured against. The half is exact by symmetry.
            continue
        if check.allowed:
            why = {"section": "a film uniform across its width (each cut alike, its width weighting the section) "
                              "that bends about y only",
                   "half": "the scene is mirror-symmetric about y = 0"}[check.model]
            return Choice(check.model, f"auto: {why}", checks)
    if checks[0].allowed:
        return Choice("3d", "auto at fidelity 'accurate': the converged 3D film, not the section", checks)
    return Choice("3d", "auto: neither reduced model holds this scene", checks)
