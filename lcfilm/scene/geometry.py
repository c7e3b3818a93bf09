"""The scene's ``[geometry]``: the film's outline and its thickness h(x, y), and their reader."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import point, positive, require

MIN_CORNER_ANGLE = 0.1  # degrees: a polygon's sharpest corner (gmsh cannot mesh a spike much thinner)
# A ring's largest bending strain of closing, π h / L at its faces, that St Venant–Kirchhoff's small-strain law
# still holds (its stress departs from the linear law's by about half the strain: 1 % here).
MAX_CLOSING_STRAIN = 0.02
SHAPES = ("rectangle", "polygon", "disk", "sector", "ring")


@dataclass(frozen=True)
class Thickness:
    """h(x, y): uniform, linear between two points, or radial."""

    kind: str = "uniform"
    value: float = 0.05  # uniform
    start: float = 0.0  # linear: h at `start_point`, `end` at `end_point`
    end: float = 0.0
    start_point: tuple[float, float] = (0.0, 0.0)
    end_point: tuple[float, float] = (1.0, 0.0)
    center: tuple[float, float] = (0.0, 0.0)  # radial: inner at center, outer at radius
    inner: float = 0.0
    outer: float = 0.0
    radius: float = 1.0

    def __post_init__(self):
        p = "geometry.thickness"
        require(self.kind in ("uniform", "linear", "radial"), f"{p}.kind",
                 f"expected 'uniform', 'linear' or 'radial', got {self.kind!r}")
        if self.kind == "uniform":
            positive(self.value, p)
        elif self.kind == "linear":
            positive(self.start, f"{p}.start")
            positive(self.end, f"{p}.end")
            require(self.start_point != self.end_point, f"{p}.to", "expected 'to' to differ from 'from'")
        else:
            positive(self.inner, f"{p}.inner")
            positive(self.outer, f"{p}.outer")
            positive(self.radius, f"{p}.radius")

    def _weight(self, x, y):
        if self.kind == "linear":
            (x0, y0), (x1, y1) = self.start_point, self.end_point
            d2 = (x1 - x0) ** 2 + (y1 - y0) ** 2
            s = ((x - x0) * (x1 - x0) + (y - y0) * (y1 - y0)) / d2
        else:
            r = np.hypot(x - self.center[0], y - self.center[1])
            s = r / self.radius
        return s

    def evaluate(self, x, y):
        """h at arrays of points (numpy)."""
        x = np.asarray(x, dtype=float)
        if self.kind == "uniform":
            return np.full_like(x, self.value)
        s = np.clip(self._weight(x, np.asarray(y, dtype=float)), 0.0, 1.0)
        a, b = (self.start, self.end) if self.kind == "linear" else (self.inner, self.outer)
        return a + (b - a) * s

    def minimum(self) -> float:
        return self.value if self.kind == "uniform" else min(
            (self.start, self.end) if self.kind == "linear" else (self.inner, self.outer))

    def maximum(self) -> float:
        return self.value if self.kind == "uniform" else max(
            (self.start, self.end) if self.kind == "linear" else (self.inner, self.outer))


@dataclass(frozen=True)
class Geometry:
    shape: str = "rectangle"
    length: float = 20.0
    width: float = 5.0
    vertices: tuple[tuple[float, float], ...] = ()
    radius: float = 10.0
    angle: float = 90.0
    thickness: Thickness = field(default_factory=Thickness)
    bottom: float | None = None  # ring: the arc length from the joint of the point on the plate (None: length/2)
    joint: str = "bonded"  # ring: how its ends are joined

    def __post_init__(self):
        p = "geometry"
        require(self.shape in SHAPES, f"{p}.shape",
                f"expected 'rectangle', 'polygon', 'disk', 'sector' or 'ring', got {self.shape!r}")
        require(self.shape == "polygon" or not self.vertices, f"{p}.vertices",
                f"only a polygon has vertices: expected shape = 'polygon', or no vertices for a {self.shape}")
        require(self.shape == "ring" or self.bottom is None, f"{p}.bottom",
                f"only a ring has a bottom point: expected shape = 'ring', or no bottom for a {self.shape}")
        if self.shape in ("rectangle", "ring"):
            positive(self.length, f"{p}.length")
            positive(self.width, f"{p}.width")
        if self.shape == "ring":
            self._check_ring()
        elif self.shape == "polygon":
            require(len(self.vertices) >= 3, f"{p}.vertices", "expected at least three [x, y] vertices")
            require(abs(_polygon_area(self.vertices)) > 0, f"{p}.vertices", "expected a polygon of non-zero area")
            crossing = _first_crossing(self.vertices)
            require(crossing is None, f"{p}.vertices", "expected a simple polygon (no edge crossing another), "
                     f"but edges {crossing} cross")
            angle, corner = smallest_angle(without_collinear(self.vertices))
            require(angle >= MIN_CORNER_ANGLE, f"{p}.vertices", f"the outline's corner {corner} (after dropping "
                    f"vertices on straight runs) is a sliver of {angle:.3g}°: expected corners of at least "
                    f"{MIN_CORNER_ANGLE:g}° (a mesh cannot resolve a thinner spike)")
        else:
            positive(self.radius, f"{p}.radius")
            if self.shape == "sector":
                require(isinstance(self.angle, (int, float)) and 0 < self.angle < 360, f"{p}.angle",
                         f"expected an angle in (0, 360) degrees, got {self.angle!r}")
        require(isinstance(self.thickness, Thickness), f"{p}.thickness", "expected a Thickness")

    def _check_ring(self) -> None:
        p = "geometry"
        if self.bottom is None:
            object.__setattr__(self, "bottom", 0.5 * self.length)
        require(isinstance(self.bottom, (int, float)) and 0.0 <= self.bottom < self.length, f"{p}.bottom",
                f"expected an arc length from the joint in [0, length) = [0, {self.length:g}) mm, got {self.bottom!r}")
        require(self.joint == "bonded", f"{p}.joint", f"expected 'bonded' (the only joint for now), got {self.joint!r}")
        t = self.thickness
        require(t.kind in ("uniform", "linear"), f"{p}.thickness.kind",
                f"a ring's thickness is uniform or linear along its strip, got {t.kind!r}")
        if t.kind == "linear":
            require(t.start_point[1] == t.end_point[1], f"{p}.thickness.to",
                    "a ring's thickness varies along its strip (x) only: expected 'from' and 'to' at the same y")
        strain = math.pi * t.maximum() / self.length
        require(strain <= MAX_CLOSING_STRAIN, f"{p}.length", f"a ring of length {self.length:g} mm closes with a "
                f"bending strain of π h / L = {100 * strain:.3g} % at the faces of its thickest part, beyond the "
                f"small-strain model's {100 * MAX_CLOSING_STRAIN:g} %: expected a length of at least "
                f"{math.pi * t.maximum() / MAX_CLOSING_STRAIN:.4g} mm (R/h ≥ {1 / (2 * MAX_CLOSING_STRAIN):g}), "
                "or a thinner film")

    @property
    def is_strip(self) -> bool:
        """A rectangle, or a ring (a rectangle closed on itself): x along the strip, y across it."""
        return self.shape in ("rectangle", "ring")

    def mesh_key(self) -> dict:
        """What the thickness-fraction mesh depends on (not the thickness)."""
        return {"shape": self.shape, "length": self.length, "width": self.width,
                "vertices": [list(v) for v in self.vertices], "radius": self.radius, "angle": self.angle}

    def area(self) -> float:
        if self.is_strip:
            return self.length * self.width
        if self.shape == "polygon":
            return abs(_polygon_area(self.vertices))
        if self.shape == "disk":
            return math.pi * self.radius**2
        return 0.5 * math.radians(self.angle) * self.radius**2

    def in_plane_extent(self) -> float:
        """Smallest in-plane dimension: the scale fidelity sizes refer to."""
        if self.is_strip:
            return min(self.length, self.width)
        if self.shape == "polygon":
            xs = [v[0] for v in self.vertices]
            ys = [v[1] for v in self.vertices]
            return min(max(xs) - min(xs), max(ys) - min(ys))
        return self.radius

    def default_centerline(self) -> tuple[tuple[float, float], tuple[float, float]]:
        if self.is_strip:  # a ring's from the joint round to it
            return ((0.0, 0.0), (self.length, 0.0))
        if self.shape == "polygon":
            # Along x at mid-height, between the outline's first and last crossings of that line (a skewed
            # outline, a parallelogram, does not reach its extreme x there).
            ys = [v[1] for v in self.vertices]
            yc = 0.5 * (min(ys) + max(ys))
            xs = []
            for (x0, y0), (x1, y1) in zip(self.vertices, self.vertices[1:] + self.vertices[:1]):
                if y0 == y1 == yc:
                    xs += [x0, x1]
                elif min(y0, y1) <= yc <= max(y0, y1) and y0 != y1:
                    xs.append(x0 + (yc - y0) * (x1 - x0) / (y1 - y0))
            return ((min(xs), yc), (max(xs), yc))
        if self.shape == "disk":
            return ((-self.radius, 0.0), (self.radius, 0.0))
        half = math.radians(self.angle) / 2
        return ((0.0, 0.0), (self.radius * math.cos(half), self.radius * math.sin(half)))


def _first_crossing(vertices) -> tuple[int, int] | None:
    """The first pair of non-adjacent edges (i, j) that touch or cross (edge i joins vertex i to i + 1).

    Edges are binned on a grid of about one edge per cell, and only edges that share a cell are tested, in
    numpy: a polygon of 20 000 vertices is checked in a fraction of a second."""
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    scale = np.abs(v).max() or 1.0
    a, b = v, np.roll(v, -1, axis=0)
    low, high = np.minimum(a, b), np.maximum(a, b)
    origin = low.min(axis=0)
    cell = max(float(np.ptp(v, axis=0).max()) / max(np.sqrt(n), 1.0), 1e-12 * scale)
    first, last = np.floor((low - origin) / cell).astype(np.int64), np.floor((high - origin) / cell).astype(np.int64)
    edges, keys = [], []
    for e in range(n):  # the grid cells each edge's box covers (an edge longer than a cell covers several)
        xs, ys = np.arange(first[e, 0], last[e, 0] + 1), np.arange(first[e, 1], last[e, 1] + 1)
        if len(xs) * len(ys) > 4 * n:  # a huge edge: every cell of its box would be too many; test it with all
            xs, ys = np.array([-1]), np.array([-1])
        gx, gy = np.meshgrid(xs, ys)
        keys.append(gx.ravel() * 1_000_003 + gy.ravel())
        edges.append(np.full(gx.size, e))
    keys, edges = np.concatenate(keys), np.concatenate(edges)
    everywhere = edges[keys == -1 * 1_000_003 - 1]
    order = np.argsort(keys, kind="stable")
    keys, edges = keys[order], edges[order]
    starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    pairs = set()
    for s, e in zip(starts, np.r_[starts[1:], len(keys)]):
        group = edges[s:e]
        if len(group) > 1:
            i, j = np.triu_indices(len(group), 1)
            pairs.update(zip(group[i].tolist(), group[j].tolist()))
    pairs.update((min(x, y), max(x, y)) for x in everywhere.tolist() for y in range(n) if x != y)
    pairs = np.array(sorted((i, j) if i < j else (j, i) for i, j in pairs), dtype=np.int64).reshape(-1, 2)
    if not len(pairs):
        return None
    i, j = pairs[:, 0], pairs[:, 1]
    neighbours = (j == i + 1) | ((i == 0) & (j == n - 1))
    i, j = i[~neighbours], j[~neighbours]
    boxes = np.all(low[i] <= high[j] + 1e-12 * scale, axis=1) & np.all(low[j] <= high[i] + 1e-12 * scale, axis=1)
    i, j = i[boxes], j[boxes]
    p1, p2, q1, q2 = a[i], b[i], a[j], b[j]

    def orientation(p, q, r):
        value = (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])
        return np.where(np.abs(value) <= 1e-12 * scale**2, 0, np.sign(value))

    def on_segment(p, q, r):  # r on segment pq, given collinear
        return np.all((np.minimum(p, q) - 1e-12 * scale <= r) & (r <= np.maximum(p, q) + 1e-12 * scale), axis=1)

    o1, o2, o3, o4 = orientation(p1, p2, q1), orientation(p1, p2, q2), orientation(q1, q2, p1), orientation(q1, q2, p2)
    hit = ((o1 != o2) & (o3 != o4)) | ((o1 == 0) & on_segment(p1, p2, q1)) | ((o2 == 0) & on_segment(p1, p2, q2)) \
        | ((o3 == 0) & on_segment(q1, q2, p1)) | ((o4 == 0) & on_segment(q1, q2, p2))
    if not hit.any():
        return None
    k = np.lexsort((j[hit], i[hit]))[0]
    return int(i[hit][k]), int(j[hit][k])


def smallest_angle(vertices) -> tuple[float, int]:
    """The smallest interior angle of a polygon (degrees) and the vertex it is at."""
    v = np.asarray(vertices, dtype=float)
    before, after = np.roll(v, 1, axis=0) - v, np.roll(v, -1, axis=0) - v
    cosine = np.einsum("ij,ij->i", before, after) / (np.linalg.norm(before, axis=1) * np.linalg.norm(after, axis=1))
    angles = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
    k = int(np.argmin(angles))
    return float(angles[k]), k


def without_collinear(vertices) -> tuple[tuple[float, float], ...]:
    """The polygon's corners: vertices on a straight run between their neighbours dropped (the same outline)."""
    v = np.asarray(vertices, dtype=float)
    scale = np.abs(v).max() or 1.0
    keep = np.ones(len(v), dtype=bool)
    while True:
        w = v[keep]
        before, after = np.roll(w, 1, axis=0) - w, np.roll(w, -1, axis=0) - w
        cross = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
        straight = (np.abs(cross) <= 1e-12 * scale**2) & (np.einsum("ij,ij->i", before, after) < 0)
        if not straight.any() or len(w) - straight.sum() < 3:
            return tuple((float(x), float(y)) for x, y in w)
        keep[np.flatnonzero(keep)[straight]] = False


def _polygon_area(vertices) -> float:
    return 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(vertices, vertices[1:] + vertices[:1]))


def thickness_from_value(value, path: str, along: float | None = None) -> Thickness:
    """The thickness a scene gives (``along``: a ring's strip length, its linear taper's default ``from`` and
    ``to`` the strip's ends)."""
    from .schema import field_name, read_scalars  # it imports this module's dataclasses

    if isinstance(value, (int, float)) and not isinstance(value, bool):
        positive(value, path)
        return Thickness(kind="uniform", value=float(value))
    section = "geometry.thickness"
    kwargs = read_scalars(value, section, path)
    kind = kwargs.pop("kind", "uniform")
    for key in ("from", "to", "center"):
        if key in value:
            kwargs[field_name(section, key)] = point(value[key], f"{path}.{key}")
    if along is not None and kind == "linear":
        kwargs.setdefault("start_point", (0.0, 0.0))
        kwargs.setdefault("end_point", (float(along), 0.0))
    linear = ("start", "end") if along is not None else ("start", "end", "from", "to")
    required = {"uniform": ("value",), "linear": linear, "radial": ("inner", "outer", "radius")}.get(kind, ())
    for key in required:
        require(key in value, f"{path}.{key}", f"required for kind = {kind!r}")
    return Thickness(kind=kind, **kwargs)


def geometry_from_dict(data: dict) -> Geometry:
    from .schema import read_scalars

    p = "geometry"
    kwargs = read_scalars(data, p)
    if "vertices" in data:
        require(isinstance(data["vertices"], list), f"{p}.vertices", "expected a list of [x, y]")
        kwargs["vertices"] = tuple(point(v, f"{p}.vertices[{i}]") for i, v in enumerate(data["vertices"]))
    require("thickness" in data, f"{p}.thickness", "required: a number (mm) or a thickness table")
    ring = kwargs.get("shape") == "ring"
    kwargs["thickness"] = thickness_from_value(data["thickness"], f"{p}.thickness",
                                               along=kwargs.get("length", Geometry.length) if ring else None)
    return Geometry(**kwargs)
