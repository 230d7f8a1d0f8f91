"""Linked cells, pair search, history transfer and the per-particle incidence lists.

The pair search, the lookup of each new pair's old row and the sort of the incidence rows run
in parallel (each item writes only its own entries, so threads do not change the result); the
counting passes, the second search of the few rows that overflow the pair search's slab, the
in-place move of the history rows and the row permutation stay serial
(the permutation is compiled for each of the state's array types, and in parallel form that
cost 9 s more of cold compile for 7 % of a rebuild)."""
import math

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def min_image(dx, dy, dz, per):
    """Separation (dx, dy, dz) [m] reduced to its nearest periodic image along each axis with a
    period per[a] > 0 [m] (0: not periodic). Shared with the generated contact kernels."""
    if per[0] > 0.0:
        dx -= per[0] * math.floor(dx / per[0] + 0.5)
    if per[1] > 0.0:
        dy -= per[1] * math.floor(dy / per[1] + 0.5)
    if per[2] > 0.0:
        dz -= per[2] * math.floor(dz / per[2] + 0.5)
    return dx, dy, dz


@njit(cache=True)
def cell_sort(x, lo, cs, nc):
    """Cell index of every particle and a stable counting-sort permutation by cell.

    x (n,3) [m]; lo (3,) [m] grid origin; cs (3,) [m] cell sizes; nc (3,) int64 cells per axis.
    Returns (order (n,) int64: new row -> old row, cell_start (ncells+1,) int64 over the
    sorted rows)."""
    n = x.shape[0]
    ncell = nc[0] * nc[1] * nc[2]
    cell = np.empty(n, np.int64)
    for i in range(n):
        c = np.empty(3, np.int64)
        for a in range(3):
            q = int(math.floor((x[i, a] - lo[a]) / cs[a]))
            if q < 0:
                q = 0
            elif q >= nc[a]:
                q = nc[a] - 1
            c[a] = q
        cell[i] = (c[0] * nc[1] + c[1]) * nc[2] + c[2]
    start = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return order, start


@njit(cache=True)
def _axis_cells(c, n, periodic):
    """Distinct neighbour cell coordinates along one axis (count, c0, c1, c2)."""
    if periodic:
        if n == 1:
            return 1, c, c, c
        if n == 2:
            return 2, c, 1 - c, c
        return 3, (c - 1) % n, c, (c + 1) % n
    lo = c - 1 if c > 0 else c
    hi = c + 1 if c + 1 < n else c
    if hi - lo == 2:
        return 3, lo, lo + 1, hi
    if hi - lo == 1:
        return 2, lo, hi, hi
    return 1, lo, lo, lo


@njit(cache=True)
def _pick(k, c0, c1, c2):
    if k == 0:
        return c0
    if k == 1:
        return c1
    return c2


@njit(cache=True, inline="always")
def _row_partners(i, x, radius, cell_start, lo, cs, nc, per, cut_extra, dest, drow):
    """Partners j > i of row i (rows sorted by cell) closer than r_i + r_j + cut_extra, over
    the 27 cells, in search order: the first dest.shape[1] go to dest[drow, :]. Returns their
    number (all of them, also those that did not fit). per (3,) [m]: periodic lengths."""
    cap = dest.shape[1]
    qx = min(max(int(math.floor((x[i, 0] - lo[0]) / cs[0])), 0), nc[0] - 1)
    qy = min(max(int(math.floor((x[i, 1] - lo[1]) / cs[1])), 0), nc[1] - 1)
    qz = min(max(int(math.floor((x[i, 2] - lo[2]) / cs[2])), 0), nc[2] - 1)
    kx, x0, x1, x2 = _axis_cells(qx, nc[0], per[0] > 0.0)
    ky, y0, y1, y2 = _axis_cells(qy, nc[1], per[1] > 0.0)
    kz, z0, z1, z2 = _axis_cells(qz, nc[2], per[2] > 0.0)
    cnt = 0
    ri = radius[i]
    for ax in range(kx):
        cx = _pick(ax, x0, x1, x2)
        for ay in range(ky):
            cy = _pick(ay, y0, y1, y2)
            for az in range(kz):
                cz = _pick(az, z0, z1, z2)
                c = (cx * nc[1] + cy) * nc[2] + cz
                for j in range(max(cell_start[c], i + 1), cell_start[c + 1]):
                    dx, dy, dz = min_image(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1],
                                           x[i, 2] - x[j, 2], per)
                    rc = ri + radius[j] + cut_extra
                    if dx * dx + dy * dy + dz * dz < rc * rc:
                        if cnt < cap:
                            dest[drow, cnt] = j
                        cnt += 1
    return cnt


@njit(parallel=True, cache=True)
def search_pairs(x, radius, cell_start, lo, cs, nc, per, cut_extra, slab, counts):
    """Every row's partner count in counts[i] and its first slab.shape[1] partners in slab[i]
    (_row_partners); rows with more are searched again by search_rows."""
    for i in prange(x.shape[0]):
        counts[i] = _row_partners(i, x, radius, cell_start, lo, cs, nc, per, cut_extra, slab, i)


@njit(cache=True)
def search_rows(rows, x, radius, cell_start, lo, cs, nc, per, cut_extra, wide):
    """All partners of the rows ``rows`` (those that overflowed the slab) into wide[r, :].
    Serial: a few per cent of the rows, not worth a second parallel kernel's compile."""
    for r in range(rows.shape[0]):
        _row_partners(rows[r], x, radius, cell_start, lo, cs, nc, per, cut_extra, wide, r)


@njit(cache=True)
def pairs_from_slab(slab, counts, pid, rows, wide, p1, p2):
    """Compact the slab into the pair list (row i's pairs in search order, the particle with
    the smaller persistent id first). Rows whose count exceeds the slab's width take their
    partners from wide (row r of wide is row rows[r]; rows ascending)."""
    cap = slab.shape[1]
    w = 0
    r = 0
    for i in range(counts.shape[0]):
        c = counts[i]
        for q in range(c):
            if c > cap:
                j = wide[r, q]
            else:
                j = slab[i, q]
            if pid[i] < pid[j]:
                p1[w] = i
                p2[w] = j
            else:
                p1[w] = j
                p2[w] = i
            w += 1
        if c > cap:
            r += 1


#: the slack's margin over the contact distance r1 + r2 + reach (pair_slack): far above the
#: rounding of the force loop's own reach test (about 1e-16 of the distance)
SLACK_MARGIN = 1e-9


@njit(parallel=True, cache=True)
def pair_slack(x, radius, material, p1, p2, per, matpair, reach, slack):
    """slack[k] = d - (r1 + r2 + reach) - SLACK_MARGIN (r1 + r2 + reach) [m] at the positions x
    of a rebuild (d the centre distance, minimum image; reach (rows,) the reach of each
    parameter row). Both particles together must move more than that before the pair can come
    within reach (triangle inequality), so pair_forces may skip a released pair until they have."""
    for k in prange(p1.shape[0]):
        i = p1[k]
        j = p2[k]
        dx, dy, dz = min_image(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2], per)
        rc = radius[i] + radius[j] + reach[matpair[material[i], material[j]]]
        s = math.sqrt(dx * dx + dy * dy + dz * dz) - rc - SLACK_MARGIN * rc
        # stored in float32, rounded down: a smaller slack only skips fewer pairs
        f = np.float32(s)
        if f > s:
            f = np.nextafter(f, np.float32(-np.inf))
        slack[k] = f


@njit(cache=True)
def permute_rows(a, order, scratch):
    """a[r] = old a[order[r]] in place, through scratch (at least a's size, same dtype)."""
    n = order.shape[0]
    flat = a.reshape(n, -1)
    w = flat.shape[1]
    for r in range(n):
        src = order[r]
        for q in range(w):
            scratch[r * w + q] = flat[src, q]
    for r in range(n):
        for q in range(w):
            flat[r, q] = scratch[r * w + q]


@njit(cache=True)
def search_walls(x, radius, wall_point, wall_normal, cut_extra, count_only, offsets, wp, ww):
    """Particle-wall pairs with signed distance < r + cut_extra, rows by particle then wall."""
    n = x.shape[0]
    nw = wall_point.shape[0]
    for i in range(n):
        cnt = 0
        w = 0 if count_only else offsets[i]
        for q in range(nw):
            d = ((x[i, 0] - wall_point[q, 0]) * wall_normal[q, 0]
                 + (x[i, 1] - wall_point[q, 1]) * wall_normal[q, 1]
                 + (x[i, 2] - wall_point[q, 2]) * wall_normal[q, 2])
            if d < radius[i] + cut_extra:
                if not count_only:
                    wp[w] = i
                    ww[w] = q
                    w += 1
                cnt += 1
        if count_only:
            offsets[i + 1] = cnt


@njit(cache=True)
def prefix_sum(offsets):
    for i in range(offsets.shape[0] - 1):
        offsets[i + 1] += offsets[i]


@njit(cache=True)
def _carry_row(hist, tc, k, old_hist, old_tc, src):
    """Row k of the new list takes old row src's history and t_c record (src < 0: a new pair,
    empty history, no t_c seen)."""
    if src >= 0:
        for q in range(hist.shape[1]):
            hist[k, q] = old_hist[src, q]
        tc[k] = old_tc[src]
    else:
        for q in range(hist.shape[1]):
            hist[k, q] = 0.0
        tc[k] = math.inf


@njit(parallel=True, cache=True)
def pair_sources(old_ptr, old_idx, old_p1, old_p2, old_pid, old_row, pid, p1, p2, src):
    """src[k]: the row pair k had in the old list, -1 if it is new.

    The old pair is found through the old incidence row of particle 1 (rows are sorted by the
    partner's persistent id, so a binary search). old_row maps a persistent id to its row in
    the old order (-1: not present); old_pid is the pid of each old row. Each pair writes only
    its own entry: threads do not change the result."""
    for k in prange(p1.shape[0]):
        a = pid[p1[k]]
        b = pid[p2[k]]
        s = -1
        r = old_row[a] if a < old_row.shape[0] else -1
        if r >= 0 and r + 1 < old_ptr.shape[0]:
            lo = old_ptr[r]
            hi = old_ptr[r + 1]
            while lo < hi:
                mid = (lo + hi) // 2
                e = old_idx[mid]
                q = old_pid[old_p2[e]] if e >= 0 else old_pid[old_p1[-1 - e]]
                if q < b:
                    lo = mid + 1
                else:
                    hi = mid
            if lo < old_ptr[r + 1]:
                e = old_idx[lo]
                # particle 1 of a pair has the smaller pid, so pair k is old pair e only if
                # our particle was particle 1 there too (e >= 0)
                if e >= 0 and old_pid[old_p2[e]] == b:
                    s = e
        src[k] = s


@njit(cache=True)
def _take_row(table, k, src, default):
    if src >= 0:
        for q in range(table.shape[1]):
            table[k, q] = table[src, q]
    else:
        for q in range(table.shape[1]):
            table[k, q] = default[q]


@njit(cache=True)
def gather_rows_in_place(table, src, n_old, default):
    """Rows 0..len(src)-1 of table become its old rows src[k] (default where src[k] < 0),
    in place: no second table, so a rebuild's peak memory holds one history table.

    table holds the n_old old rows at the top and has at least max(n_old, len(src)) rows; src
    is injective. Old row j is wanted by at most one new row; a row is overwritten only once
    its old content has been taken. Chains start at a row whose old content nobody wants and
    follow src back; what is left are cycles, each moved through one saved row. Every new row
    gets exactly the old row's bits, whatever the order of the moves."""
    n_new = src.shape[0]
    wanted = np.zeros(max(n_old, n_new), np.uint8)
    for k in range(n_new):
        if src[k] >= 0:
            wanted[src[k]] = 1
    done = np.zeros(n_new, np.uint8)
    for t in range(n_new):
        if wanted[t] == 0:
            k = t
            while True:
                s = src[k]
                _take_row(table, k, s, default)
                done[k] = 1
                if s < 0 or s >= n_new:
                    break
                k = s
    save = np.empty(table.shape[1])
    for t in range(n_new):
        if done[t] == 0:
            for q in range(table.shape[1]):
                save[q] = table[t, q]
            k = t
            while src[k] != t:
                _take_row(table, k, src[k], default)
                done[k] = 1
                k = src[k]
            for q in range(table.shape[1]):
                table[k, q] = save[q]
            done[k] = 1


@njit(cache=True)
def transfer_walls(old_wptr, old_ww, old_row, old_hist, old_tc, pid, wp, ww, hist, tc):
    """Each new wall pair k takes its old row's history and t_c record (_carry_row): the old
    pair of the same particle (pid) and wall, found in its old rows (each particle's walls in
    order); src -1 where it is new."""
    for k in range(wp.shape[0]):
        a = pid[wp[k]]
        src = -1
        r = old_row[a] if a < old_row.shape[0] else -1
        if r >= 0 and r + 1 < old_wptr.shape[0]:
            for e in range(old_wptr[r], old_wptr[r + 1]):
                if old_ww[e] == ww[k]:
                    src = e
                    break
        _carry_row(hist, tc, k, old_hist, old_tc, src)


@njit(cache=True)
def incidence(n, p1, p2, pid):
    """Per-particle list of its pairs (k for particle 1 of pair k, -1-k for particle 2), each
    row sorted by the partner's persistent id so that force sums have a fixed order."""
    ptr = np.zeros(n + 1, np.int64)
    for k in range(p1.shape[0]):
        ptr[p1[k] + 1] += 1
        ptr[p2[k] + 1] += 1
    for i in range(n):
        ptr[i + 1] += ptr[i]
    fill = ptr[:-1].copy()
    idx = np.empty(ptr[n], np.int32)
    for k in range(p1.shape[0]):
        idx[fill[p1[k]]] = k
        fill[p1[k]] += 1
        idx[fill[p2[k]]] = -1 - k
        fill[p2[k]] += 1
    _sort_rows(ptr, idx, p1, p2, pid)
    return ptr, idx


@njit(parallel=True, cache=True)
def _sort_rows(ptr, idx, p1, p2, pid):
    """Insertion sort of each particle's row by partner pid (rows are independent)."""
    for i in prange(ptr.shape[0] - 1):
        for q in range(ptr[i] + 1, ptr[i + 1]):
            e = idx[q]
            ke = pid[p2[e]] if e >= 0 else pid[p1[-1 - e]]
            r = q - 1
            while r >= ptr[i]:
                f = idx[r]
                kf = pid[p2[f]] if f >= 0 else pid[p1[-1 - f]]
                if kf <= ke:
                    break
                idx[r + 1] = f
                r -= 1
            idx[r + 1] = e
