"""Director fields: through-thickness profile × in-plane pattern → n⊗n per cell (DG0)."""

from __future__ import annotations

import numpy as np

from ..scene import Director, InPlane, Ply


def in_plane_angle(pattern: InPlane, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """γ(x, y) in radians, counter-clockwise from the x axis."""
    offset = np.radians(pattern.angle)
    if pattern.pattern == "uniform":
        return np.full_like(np.asarray(x, dtype=float), offset)
    if pattern.pattern == "callable":
        return np.asarray(pattern.function(x, y), dtype=float) + offset
    polar = np.arctan2(y - pattern.center[1], x - pattern.center[0])
    if pattern.pattern == "radial":
        return polar + offset
    return polar + 0.5 * np.pi + offset  # azimuthal: along circles about the centre


def tilt_and_twist(director: Director, zeta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(θ, φ) in radians of a continuous profile at thickness fractions ζ."""
    zeta = np.asarray(zeta, dtype=float)
    if director.profile == "uniform":
        theta = np.full_like(zeta, director.tilt)
        phi = np.full_like(zeta, director.angle)
    elif director.profile == "splay":
        theta = director.tilt_bottom + (director.tilt_top - director.tilt_bottom) * zeta
        phi = np.full_like(zeta, director.angle)
    elif director.profile == "twist":
        theta = np.full_like(zeta, director.tilt)
        phi = director.angle_bottom + (director.angle_top - director.angle_bottom) * zeta
    else:
        raise ValueError(f"director.profile: {director.profile!r} is not a continuous profile")
    return np.radians(theta), np.radians(phi)


def director_vectors(theta: np.ndarray, phi: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """n = (cos θ cos(γ+φ), cos θ sin(γ+φ), sin θ), shape (N, 3)."""
    return np.stack([np.cos(theta) * np.cos(gamma + phi), np.cos(theta) * np.sin(gamma + phi), np.sin(theta)],
                    axis=-1)


def cell_directors(director: Director, plies: tuple[Ply, ...], ply_index: np.ndarray, midpoints: np.ndarray,
                   zeta: np.ndarray) -> np.ndarray:
    """Director per cell from its midpoint (x, y) and thickness fraction ζ."""
    gamma = in_plane_angle(director.in_plane, midpoints[:, 0], midpoints[:, 1])
    if director.profile == "layers":
        tilt = np.radians(np.array([p.tilt for p in plies]))[ply_index]
        twist = np.radians(np.array([p.angle for p in plies]))[ply_index]
    else:
        tilt, twist = tilt_and_twist(director, zeta)
    return director_vectors(tilt, twist, gamma)
