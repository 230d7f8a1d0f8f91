"""Momentum-exchange cell fields from the per-particle drag coefficients beta_i.

The fluid's momentum source is -Ksl (u - Us) + f (the solver treats the Ksl part implicitly).
With the particles of cell c (the cell of their centre), V_c its volume, u_c the cell's fluid
velocity and u_i the fluid velocity the particle's drag used (interpolated or cell value):

    Ksl_c = sum_i beta_i / V_c                              [kg m^-3 s^-1]
    Us_c  = sum_i beta_i v_i / sum_i beta_i                 [m/s]   (0 where sum beta = 0)
    f_c   = (-sum_i beta_i (u_i - u_c) - sum_i R_i) / V_c   [N m^-3]

R_i is any non-drag force on the particle whose reaction the solver does not already hold
(ParticleForces.reaction). Then sum_c V_c (-Ksl_c (u_c - Us_c) + f_c) = -sum_i (F_drag,i + R_i)
exactly up to rounding: momentum leaves the particles and enters the fluid in equal amounts,
whatever the interpolation. The coefficients are the same beta_i the particles use, never
|sum F| / |u - Us|.

Sums run sequentially in particle order (np.bincount): deterministic, no races.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ExchangeFields:
    """Ksl (n_cells,) [kg m^-3 s^-1], Us (n_cells,3) [m/s], f (n_cells,3) [N m^-3];
    n_outside: particles outside the mesh (their drag is not exchanged)."""

    Ksl: np.ndarray
    Us: np.ndarray
    f: np.ndarray
    n_outside: int

    def as_bridge_fields(self, eps) -> dict:
        return {"eps": np.asarray(eps, float), "Ksl": self.Ksl, "Us": self.Us, "f": self.f}


def exchange_fields(cell_volumes, cells, beta, v, u_particle, u_cell, reaction=None) -> ExchangeFields:
    """Cell fields from particles. cell_volumes (n_cells,) [m^3]; cells (n,) int (-1 outside);
    beta (n,) [kg/s] >= 0; v, u_particle (n,3) [m/s]; u_cell (n_cells,3) [m/s];
    reaction (n,3) [N] or None."""
    vol = np.asarray(cell_volumes, float)
    nc = vol.shape[0]
    cells = np.asarray(cells, np.int64)
    beta = np.asarray(beta, float)
    if np.any(~np.isfinite(beta)) or np.any(beta < 0):
        raise ValueError("drag coefficients beta must be finite and >= 0 [kg/s]")
    v = np.asarray(v, float).reshape(-1, 3)
    up = np.asarray(u_particle, float).reshape(-1, 3)
    uc = np.asarray(u_cell, float).reshape(nc, 3)
    inside = cells >= 0
    c, b = cells[inside], beta[inside]
    sb = np.bincount(c, b, nc)
    sbv = np.stack([np.bincount(c, b * v[inside, a], nc) for a in range(3)], axis=1)
    rem = b[:, None] * (up[inside] - uc[c])
    if reaction is not None:
        rem = rem + np.asarray(reaction, float).reshape(-1, 3)[inside]
    srem = np.stack([np.bincount(c, rem[:, a], nc) for a in range(3)], axis=1)
    ksl = sb / vol
    has = sb > 0
    us = np.zeros((nc, 3))
    us[has] = sbv[has] / sb[has, None]
    return ExchangeFields(Ksl=ksl, Us=us, f=-srem / vol[:, None], n_outside=int(np.count_nonzero(~inside)))


def momentum_balance(ex: ExchangeFields, cell_volumes, u_cell, particle_forces) -> float:
    """Relative imbalance |sum_c V_c (-Ksl (u_c - Us) + f) + sum_i F_i| / sum_i |F_i| [-],
    F_i (n,3) [N] the exchanged forces on the particles inside the mesh (drag + reaction)."""
    vol = np.asarray(cell_volumes, float)
    fluid = np.sum(vol[:, None] * (-ex.Ksl[:, None] * (np.asarray(u_cell, float) - ex.Us) + ex.f), axis=0)
    F = np.asarray(particle_forces, float).reshape(-1, 3)
    scale = float(np.sum(np.linalg.norm(F, axis=1)))
    return float(np.linalg.norm(fluid + F.sum(axis=0)) / scale) if scale > 0 else float(np.linalg.norm(fluid))
