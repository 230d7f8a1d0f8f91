"""Kernels of the random non-overlapping fill (dem.insertion.random_fill).

Serial on purpose: the fill must give bit-identical positions for a seed on any machine and
thread count. Spheres are kept in linked cells of edge >= the largest diameter, so every
overlapping pair lies in neighbouring cells.
"""
import math

import numpy as np
from numba import njit


@njit(cache=True)
def _cell_of(p, lo, cs, nc):
    c = np.empty(3, np.int64)
    for a in range(3):
        q = int(math.floor((p[a] - lo[a]) / cs))
        c[a] = min(max(q, 0), nc[a] - 1)
    return c


@njit(cache=True)
def _neighbour_cells(c, nc, out):
    """The linear indices of cell c and its in-range neighbours (at most 27) into out, in a
    fixed order; returns how many."""
    m = 0
    for dx in range(-1, 2):
        cx = c[0] + dx
        if cx < 0 or cx >= nc[0]:
            continue
        for dy in range(-1, 2):
            cy = c[1] + dy
            if cy < 0 or cy >= nc[1]:
                continue
            for dz in range(-1, 2):
                cz = c[2] + dz
                if cz < 0 or cz >= nc[2]:
                    continue
                out[m] = (cx * nc[1] + cy) * nc[2] + cz
                m += 1
    return m


@njit(cache=True)
def _overlap(p, ri, x, r, head, nxt, c, nc, deepest, cells):
    """Largest overlap depth [m] of a sphere (p, ri) with the stored ones (0 if none).
    deepest=False returns at the first overlap found (for the accept/reject test); cells: a
    scratch buffer of 27 int64."""
    worst = 0.0
    for q_ in range(_neighbour_cells(c, nc, cells)):
        j = head[cells[q_]]
        while j >= 0:
            d0 = x[j, 0] - p[0]
            d1 = x[j, 1] - p[1]
            d2 = x[j, 2] - p[2]
            s = ri + r[j]
            q = d0 * d0 + d1 * d1 + d2 * d2
            if q < s * s:
                if not deepest:
                    return s
                worst = max(worst, s - math.sqrt(q))
            j = nxt[j]
    return worst


@njit(cache=True)
def _store(i, p, x, lo, cs, nc, head, nxt):
    for a in range(3):
        x[i, a] = p[a]
    c = _cell_of(p, lo, cs, nc)
    k = (c[0] * nc[1] + c[1]) * nc[2] + c[2]
    nxt[i] = head[k]
    head[k] = i


@njit(cache=True)
def rsa(lo, hi, r, u, cs, nc, max_tries, x, head, nxt, i, tries):
    """Random sequential addition from sphere i on, one candidate per row of u (uniform [0,1)).

    Candidate p = lo + r_i + u (hi - lo - 2 r_i), accepted when it overlaps no stored sphere.
    Returns (i, tries, rows used, status): status 0 all placed, 1 rows used up (call again
    with fresh rows), 2 sphere i rejected max_tries times."""
    n = r.shape[0]
    k = 0
    p = np.empty(3)
    cells = np.empty(27, np.int64)
    while i < n:
        if tries >= max_tries:
            return i, tries, k, 2
        if k >= u.shape[0]:
            return i, tries, k, 1
        for a in range(3):
            p[a] = lo[a] + r[i] + u[k, a] * (hi[a] - lo[a] - 2.0 * r[i])
        k += 1
        tries += 1
        c = _cell_of(p, lo, cs, nc)
        if _overlap(p, r[i], x, r, head, nxt, c, nc, False, cells) == 0.0:
            _store(i, p, x, lo, cs, nc, head, nxt)
            i += 1
            tries = 0
    return i, tries, k, 0


@njit(cache=True)
def place_least_overlap(lo, hi, r, u, cs, nc, tries, x, head, nxt, i0):
    """Spheres i0.. each at the shallowest-overlapping of `tries` candidates (rows of u)."""
    n = r.shape[0]
    p = np.empty(3)
    best = np.empty(3)
    cells = np.empty(27, np.int64)
    k = 0
    for i in range(i0, n):
        depth = np.inf
        for _ in range(tries):
            for a in range(3):
                p[a] = lo[a] + r[i] + u[k, a] * (hi[a] - lo[a] - 2.0 * r[i])
            k += 1
            dd = _overlap(p, r[i], x, r, head, nxt, _cell_of(p, lo, cs, nc), nc, True, cells)
            if dd < depth:
                depth = dd
                best[:] = p
        _store(i, best, x, lo, cs, nc, head, nxt)


@njit(cache=True)
def relax(lo, hi, r, x, cs, nc, max_sweeps, margin):
    """Push overlapping pairs apart (each sphere by half the overlap, plus `margin` x the contact
    distance), sphere by sphere, keeping centres in [lo + r, hi - r], until a sweep finds no
    overlap. Returns (sweeps, overlapping pairs in the last sweep): 0 pairs = done."""
    n = r.shape[0]
    ncell = nc[0] * nc[1] * nc[2]
    head = np.empty(ncell, np.int64)
    nxt = np.empty(n, np.int64)
    cells = np.empty(27, np.int64)
    found = 0
    for sweep in range(max_sweeps):
        head[:] = -1
        for i in range(n):
            _store(i, x[i].copy(), x, lo, cs, nc, head, nxt)
        found = 0
        for i in range(n):
            c = _cell_of(x[i], lo, cs, nc)
            for q_ in range(_neighbour_cells(c, nc, cells)):
                j = head[cells[q_]]
                while j >= 0:
                    if j > i:
                        d0 = x[i, 0] - x[j, 0]
                        d1 = x[i, 1] - x[j, 1]
                        d2 = x[i, 2] - x[j, 2]
                        s = r[i] + r[j]
                        q = d0 * d0 + d1 * d1 + d2 * d2
                        if q < s * s:
                            found += 1
                            dist = math.sqrt(q)
                            if dist > 0.0:
                                e0, e1, e2 = d0 / dist, d1 / dist, d2 / dist
                            else:  # coincident centres: a fixed direction keeps it reproducible
                                e0, e1, e2 = 1.0, 0.0, 0.0
                            h = 0.5 * (s * (1.0 + margin) - dist)
                            x[i, 0] += h * e0
                            x[i, 1] += h * e1
                            x[i, 2] += h * e2
                            x[j, 0] -= h * e0
                            x[j, 1] -= h * e1
                            x[j, 2] -= h * e2
                            for a in range(3):
                                for m in (i, j):
                                    x[m, a] = min(max(x[m, a], lo[a] + r[m]), hi[a] - r[m])
                    j = nxt[j]
        if found == 0:
            return sweep + 1, 0
    return max_sweeps, found
