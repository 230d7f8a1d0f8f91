"""Fluid fields at particle positions: cell value (any mesh) or trilinear (CartesianMesh).

Trilinear interpolation uses the 8 cell centres around the point. Within half a cell of a
boundary there is no centre beyond the point; there the field is held constant along that axis
at the value of the nearest centre (zero-gradient rule). That keeps eps inside (0, 1], never
extrapolates grad p or U past the last cell, and agrees with the cell value in a one-cell-thick
direction. (A no-slip wall value for U is not imposed: the cell-averaged fluid velocity next to
a wall is what the particle's drag correlation expects.)

Fields are ndarray(float, shape=(n_cells,)) or (n_cells, k); the result has the matching shape
(n,) or (n, k). Particles outside the mesh (cell -1) raise ValueError.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .mesh import CartesianMesh

METHODS = ("cell", "trilinear")


@njit(cache=True, parallel=True)
def _trilinear(x, lo, h, n, field, out):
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
            c = (idx[0] + di) + nx * ((idx[1] + dj) + ny * (idx[2] + dk))
            for k in range(field.shape[1]):
                out[p, k] += w * field[c, k]


def interpolate(mesh, field, x=None, cells=None, method: str = "trilinear") -> np.ndarray:
    """``field`` at particle positions ``x`` (n,3) [m] (units of the field).

    method ``cell`` needs ``cells`` (n,) or ``x``; ``trilinear`` needs a CartesianMesh and ``x``.
    """
    if method not in METHODS:
        raise ValueError(f"interpolation {method!r} unknown; allowed: {', '.join(METHODS)}")
    f = np.asarray(field, float)
    scalar = f.ndim == 1
    f2 = np.ascontiguousarray(f.reshape(f.shape[0], -1))
    if f2.shape[0] != mesh.n_cells:
        raise ValueError(f"field has {f2.shape[0]} rows, mesh has {mesh.n_cells} cells")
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
        _trilinear(x, mesh.lo, mesh.h, mesh.shape, f2, out)
    return out[:, 0] if scalar else out.reshape((out.shape[0],) + f.shape[1:])
