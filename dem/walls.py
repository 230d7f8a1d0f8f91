"""Plane walls and boxes. A wall meets particles with R* = R, m* = m and its own material."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class PlaneWall:
    """Infinite plane through ``point`` [m]; ``normal`` points into the particle side.

    velocity [m/s]: constant translation of the plane (a moving lid); material: a name."""
    point: tuple
    normal: tuple
    material: str
    velocity: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        p = np.asarray(self.point, float).reshape(-1)
        nrm = np.asarray(self.normal, float).reshape(-1)
        vel = np.asarray(self.velocity, float).reshape(-1)
        if p.shape != (3,) or nrm.shape != (3,) or vel.shape != (3,):
            raise ValueError("PlaneWall point, normal and velocity must have 3 components")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(nrm)) and np.all(np.isfinite(vel))):
            raise ValueError("PlaneWall point, normal and velocity must be finite")
        ln = float(np.linalg.norm(nrm))
        if ln == 0.0:
            raise ValueError("PlaneWall normal must be non-zero")
        self.point = tuple(float(c) for c in p)
        self.normal = tuple(float(c) for c in nrm / ln)
        self.velocity = tuple(float(c) for c in vel)

    def to_dict(self) -> dict:
        return {"type": "plane", "point": list(self.point), "normal": list(self.normal),
                "material": self.material, "velocity": list(self.velocity)}


def box_walls(lo, hi, material: str, skip_axes=()) -> list[PlaneWall]:
    """Six inward-facing planes of the box [lo, hi] (minus the axes in skip_axes)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
        raise ValueError(f"box needs lo < hi on every axis, got lo={lo}, hi={hi}")
    walls = []
    for a in range(3):
        if a in skip_axes:
            continue
        n = np.zeros(3)
        n[a] = 1.0
        walls.append(PlaneWall(tuple(lo), tuple(n), material))
        walls.append(PlaneWall(tuple(hi), tuple(-n), material))
    return walls
