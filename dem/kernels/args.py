"""The array groups the generated ``advance`` kernel takes (one namedtuple per kind of data).

numba passes a namedtuple of arrays like the arrays themselves (no copy, no reference-count
traffic in the loop: ``advance`` unpacks each group once, at its top), so grouping costs nothing
at run time and keeps the kernel's interface readable. Units: SI (positions [m], velocities
[m/s], forces [N], masses [kg], times [s]).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Bodies(NamedTuple):
    """Per-particle state, rows in the current (rebuild) order."""
    x: np.ndarray           # (n, 3) positions [m]
    v: np.ndarray           # (n, 3) velocities [m/s]
    omega: np.ndarray       # (n, 3) angular velocities [rad/s]
    force: np.ndarray       # (n, 3) [N]
    torque: np.ndarray      # (n, 3) [N m]
    radius: np.ndarray      # (n,) [m]
    mass: np.ndarray        # (n,) [kg]
    inertia: np.ndarray     # (n,) [kg m^2]
    material: np.ndarray    # (n,) material index
    liquid: np.ndarray      # (n,) carried liquid volume [m^3]


class Loads(NamedTuple):
    """Forces besides the contacts: the implicit linear force beta (u - v), external, gravity."""
    beta: np.ndarray        # (n,) [kg/s]
    u: np.ndarray           # (n, 3) reference velocity [m/s]
    has_implicit: bool
    impulse: np.ndarray     # (n, 3) implicit force's impulse summed since its reset [N s]
    external: np.ndarray    # (n, 3) [N]
    gravity: np.ndarray     # (3,) [m/s^2]


class Motion(NamedTuple):
    """The step and what decides when the neighbour lists must be rebuilt."""
    dt: float               # [s]
    x_build: np.ndarray     # (n, 3) positions at the last rebuild [m]
    lo: np.ndarray          # (3,) periodic box origin [m]
    per: np.ndarray         # (3,) periodic lengths [m] (0: not periodic)
    disp: np.ndarray        # (n,) displacement since the rebuild [m]
    limit: float            # half the skin [m]
    wall_travel: np.ndarray  # (1,) walls' travel since the rebuild [m]
    wall_speed: float       # fastest wall [m/s]


class Laws(NamedTuple):
    """Contact laws per material pair."""
    matpair: np.ndarray     # (n_mat, n_mat + walls) parameter row of a material pair
    pair_params: np.ndarray  # (rows, n_params)
    pair_model: np.ndarray  # (rows,) compiled model index


class Pairs(NamedTuple):
    """The particle-particle list, its history and force buffer (dem/kernels/layout.py)."""
    p1: np.ndarray
    p2: np.ndarray
    hist: np.ndarray
    out: np.ndarray
    live: np.ndarray
    slack: np.ndarray    # (pairs,) gap beyond reach at the rebuild, less a margin [m]
    ptr: np.ndarray
    idx: np.ndarray


class Walls(NamedTuple):
    """The plane walls and the particle-wall list."""
    wp: np.ndarray
    ww: np.ndarray
    point: np.ndarray       # (walls, 3) [m]
    normal: np.ndarray      # (walls, 3)
    vel: np.ndarray         # (walls, 3) [m/s]
    mat: np.ndarray         # (walls,) material index
    hist: np.ndarray
    out: np.ndarray
    live: np.ndarray
    ptr: np.ndarray
