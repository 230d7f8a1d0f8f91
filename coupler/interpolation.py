"""Fluid fields at particle positions: cell value (any mesh), trilinear (CartesianMesh), or
``volume``: the average over the cells the particle's volume lies in, with the void-fraction
model's weights, f_i = sum_c w_ic f_c (coupler/voidfraction.ParticleWeights; any mesh) -- the
same weights its drag is given back to the fluid with, and the cell value for a particle inside
one cell. Next to a jump in eps (the surface of a packed bed, its bottom above a gas-only row)
trilinear interpolation mixes in the open cell's eps for particles up to half a cell away and
lowers their drag; ``cell`` and ``volume`` do not (docs/coupling.md, ``ergun-random-bed``).

Trilinear interpolation uses the 8 cell centres around the point. Within half a cell of a
boundary there is no centre beyond the point; there the field is held constant along that axis
at the value of the nearest centre (zero-gradient rule). That keeps eps inside (0, 1], never
extrapolates grad p or U past the last cell, and agrees with the cell value in a one-cell-thick
direction. (A no-slip wall value for U is not imposed: the cell-averaged fluid velocity next to
a wall is what the particle's drag correlation expects.) Along a periodic (cyclic) axis the
centres beyond the boundary are those of the opposite side.

Fields are ndarray(float, shape=(n_cells,)) or (n_cells, k); the result has the matching shape
(n,) or (n, k). Particles outside the mesh (cell -1) raise ValueError.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .mesh import CartesianMesh

METHODS = ("cell", "trilinear", "volume")


@njit(cache=True, parallel=True)
def _trilinear(x, lo, h, n, per, field, out):
    nx, ny = n[0], n[1]
    for p in prange(x.shape[0]):
        idx = np.empty(3, np.int64)
        t = np.empty(3)
        for a in range(3):
            s = (x[p, a] - lo[a]) / h[a] - 0.5
            if n[a] == 1:
                idx[a] = 0
                t[a] = 0.0
                continue
            i = int(math.floor(s))
            if per[a]:
                idx[a] = i
                t[a] = s - i
                continue
            if i < 0:
                i, w = 0, 0.0
            elif i > n[a] - 2:
                i, w = n[a] - 2, 1.0
            else:
                w = s - i
            idx[a] = i
            t[a] = w
        for k in range(field.shape[1]):
            out[p, k] = 0.0
        for corner in range(8):
            di, dj, dk = corner & 1, (corner >> 1) & 1, (corner >> 2) & 1
            if (di and n[0] == 1) or (dj and n[1] == 1) or (dk and n[2] == 1):
                continue
            w = ((t[0] if di else 1.0 - t[0]) * (t[1] if dj else 1.0 - t[1])
                 * (t[2] if dk else 1.0 - t[2]))
            if w == 0.0:
                continue
            ci, cj, ck = idx[0] + di, idx[1] + dj, idx[2] + dk
            if per[0]:
                ci %= n[0]
            if per[1]:
                cj %= n[1]
            if per[2]:
                ck %= n[2]
            c = ci + nx * (cj + ny * ck)
            for k in range(field.shape[1]):
                out[p, k] += w * field[c, k]


def interpolate(mesh, field, x=None, cells=None, method: str = "trilinear", periodic=None,
                weights=None) -> np.ndarray:
    """``field`` at particle positions ``x`` (n,3) [m] (units of the field).

    method ``cell`` needs ``cells`` (n,) or ``x``; ``trilinear`` needs a CartesianMesh and ``x``;
    ``volume`` needs ``weights`` (ParticleWeights); periodic (3,) [m]: > 0 along the axes where
    the mesh is cyclic (trilinear only; the weights already wrap).
    """
    if method not in METHODS:
        raise ValueError(f"interpolation {method!r} unknown; allowed: {', '.join(METHODS)}")
    f = np.asarray(field, float)
    scalar = f.ndim == 1
    f2 = np.ascontiguousarray(f.reshape(f.shape[0], -1))
    if f2.shape[0] != mesh.n_cells:
        raise ValueError(f"field has {f2.shape[0]} rows, mesh has {mesh.n_cells} cells")
    if method == "volume":
        if weights is None:
            raise ValueError("interpolation 'volume' needs the particles' void-fraction weights")
        n = weights.n_particles
        if np.count_nonzero(weights.inside) != n:
            raise ValueError(f"{n - int(np.count_nonzero(weights.inside))} particles lie outside the mesh")
        out = np.stack([np.bincount(weights.rows, weights.w * f2[weights.cells, k], n)
                        for k in range(f2.shape[1])], axis=1)
        return out[:, 0] if scalar else out.reshape((n,) + f.shape[1:])
    if method == "cell" or not isinstance(mesh, CartesianMesh):
        if method == "trilinear":
            raise ValueError("trilinear interpolation needs a CartesianMesh; use method='cell'")
        c = mesh.locate(x) if cells is None else np.asarray(cells, np.int64)
        if np.any(c < 0):
            raise ValueError(f"{int(np.sum(c < 0))} particles lie outside the mesh")
        out = f2[c]
    else:
        x = np.ascontiguousarray(np.asarray(x, float).reshape(-1, 3))
        c = mesh.locate(x) if cells is None else np.asarray(cells, np.int64)
        if np.any(c < 0):
            raise ValueError(f"{int(np.sum(c < 0))} particles lie outside the mesh")
        out = np.empty((x.shape[0], f2.shape[1]))
        per = np.zeros(3, np.bool_) if periodic is None else np.asarray(periodic, float).reshape(3) > 0
        _trilinear(x, mesh.lo, mesh.h, mesh.shape, per, f2, out)
    return out[:, 0] if scalar else out.reshape((out.shape[0],) + f.shape[1:])
