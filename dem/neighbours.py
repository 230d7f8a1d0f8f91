"""Verlet lists of particle pairs and particle-wall pairs, with their force buffers and history.

A pair (p1[k], p2[k]) is listed while its gap is below the skin plus the largest interaction
reach; p1 holds the particle with the smaller persistent id. Per listed pair: one history row
(``hist``, fields named by the compiled contact module), one force-buffer row (``out``, columns
in ``dem.kernels.layout``) and a live flag (0 once the pair is out of reach and its rows are
zeroed). ``ptr``/``idx`` list each particle's pairs in the order of the partner's persistent id,
which fixes the order of every force sum (results do not depend on threads, rows or skin).
Walls have the same per-contact arrays with a ``w`` prefix; ``wptr`` indexes them per particle.
A rebuild reorders the particle rows by cell and carries every history row by persistent ids,
moving the rows inside their tables (one history table at the peak, not two).
"""
from __future__ import annotations

import numpy as np

from dem.kernels import neighbours as knb
from dem.kernels.layout import BUF_TC, BUF_WIDTH

# the rebuild zeroes a buffer's force columns as one slice, before the carried t_c
assert BUF_TC == BUF_WIDTH - 1

#: the arrays of a list set, as saved in restart files (with an ``nb_`` prefix)
ARRAYS = ("p1", "p2", "hist", "out", "live", "ptr", "idx", "wp", "ww", "whist", "wout", "wlive",
          "wptr")


class NeighbourLists:
    """The listed pairs of one scene; see the module docstring for the arrays."""

    def __init__(self, width: int):
        e32 = np.empty(0, np.int32)
        self.p1, self.p2 = e32, e32.copy()
        self.hist, self.out = np.zeros((0, width)), np.zeros((0, 8))
        self.live = np.zeros(0, np.uint8)
        # per pair: the gap beyond its reach at the rebuild, less a margin [m] (set_slack; -inf:
        # not known, e.g. lists read from a restart; see pair_forces in the generated kernels);
        # float32 rounded down (4 B a pair): the skip test only needs a lower bound
        self.slack = np.zeros(0, np.float32)
        self.ptr, self.idx = np.zeros(1, np.int64), np.empty(0, np.int32)
        self.wp, self.ww = e32.copy(), e32.copy()
        self.whist, self.wout = np.zeros((0, width)), np.zeros((0, 8))
        self.wlive = np.zeros(0, np.uint8)
        self.wptr = np.zeros(1, np.int64)
        self.hist_names: tuple = ()
        self._stores: dict = {}         # the tables behind hist and out, with spare rows
        self.slab_width = 16            # partner slots per particle of the pair search

    # ------------------------------------------------------------------ persistence
    def arrays(self) -> dict:
        return {k: getattr(self, k) for k in ARRAYS}

    @classmethod
    def from_arrays(cls, arrays: dict, hist_names: tuple) -> "NeighbourLists":
        """Lists from saved arrays; restarts written before the live flags get all 1 (see
        ``_release`` in the generated kernels)."""
        nb = cls(0)
        for k in ARRAYS:
            if k in arrays:
                setattr(nb, k, np.ascontiguousarray(arrays[k]))
        for k, rows in (("live", "out"), ("wlive", "wout")):
            if k not in arrays:
                setattr(nb, k, np.ones(getattr(nb, rows).shape[0], np.uint8))
        nb.slack = np.full(nb.p1.shape[0], -np.inf, np.float32)
        nb.hist_names = tuple(hist_names)
        return nb

    def remap_history(self, names: tuple) -> None:
        """The set of laws changed (set_contact after a run): keep history fields by name."""
        for key in ("hist", "whist"):
            old = getattr(self, key)
            new = np.zeros((old.shape[0], len(names)))
            for q, name in enumerate(names):
                if name in self.hist_names:
                    new[:, q] = old[:, self.hist_names.index(name)]
            setattr(self, key, new)
        self.hist_names = tuple(names)

    # ------------------------------------------------------------------ geometry
    def pair_vectors(self, x, periodic, rows=slice(None)):
        """Centre-to-centre vectors x[p1] - x[p2] (minimum image) [m] and their lengths, of the
        listed pairs ``rows`` (a slice; all by default)."""
        dx = x[self.p1[rows]] - x[self.p2[rows]]
        for a in range(3):
            L = periodic[a]
            if L > 0:
                dx[:, a] -= L * np.floor(dx[:, a] / L + 0.5)
        return dx, np.sqrt(np.einsum("ij,ij->i", dx, dx))

    def wall_distances(self, x, wall_point, wall_normal):
        """Signed distance [m] of each listed particle's centre from its wall."""
        return np.einsum("ij,ij->i", x[self.wp] - wall_point[self.ww], wall_normal[self.ww])

    def min_contact_time(self) -> float:
        """Shortest contact-time estimate [s] the buffers hold (inf if none)."""
        t = np.inf
        for buf in (self.out, self.wout):
            if buf.shape[0]:
                t = min(t, float(buf[:, BUF_TC].min()))
        return t

    def set_slack(self, x, radius, material, periodic, matpair, reach) -> None:
        """Each pair's slack at the positions x of the rebuild just done (knb.pair_slack);
        reach (rows,) [m] per parameter row."""
        self.slack = None           # the old slack goes first: it is not read here
        self.slack = np.empty(self.p1.shape[0], np.float32)
        knb.pair_slack(x, radius, material, self.p1, self.p2, periodic, matpair,
                       np.ascontiguousarray(reach, dtype=np.float64), self.slack)

    # ------------------------------------------------------------------ rebuild
    def _table(self, key: str, n_old: int, rows: int, width: int) -> np.ndarray:
        """The table behind self.<key> (its first n_old rows those of self.<key>) with at least
        max(n_old, rows) rows; grown by a quarter when short. Spare rows that are never written
        take no memory (the pages of a fresh large array are mapped on first touch)."""
        cur = getattr(self, key)
        if cur.shape[1] != width:
            raise ValueError(f"{key} has {cur.shape[1]} columns, the contact laws need {width}")
        store = self._stores.get(key)
        if store is None or cur.base is not store or not cur.flags.c_contiguous:
            store = cur
        if store.shape[0] < max(n_old, rows):
            grown = np.empty((rows + rows // 4 + 16, width))
            grown[:n_old] = cur[:n_old]
            store = grown
        self._stores[key] = store
        return store

    def rebuild(self, st, next_pid: int, cut_extra: float, periodic, periodic_lo, wall_point,
                wall_normal, width: int, hist_names: tuple) -> None:
        """New lists for the state st (its rows are reordered by cell here): pairs closer than
        r1 + r2 + cut_extra [m], particle-wall pairs closer than r + cut_extra; histories of
        pairs listed before are carried over by persistent id."""
        n = st.n
        # the old slack and live flags are not read here: gone before the peak
        self.slack, self.live = None, None
        # the old order's pids (rows are permuted below) and pid -> old row
        old_pid = st.pid.copy()
        old_row = np.full(next_pid, -1, np.int64)
        old_row[old_pid] = np.arange(n)
        if self.ptr.shape[0] != n + 1:
            old_row[:] = -1          # particles were added: lists from before do not index them
            old_row[old_pid[:self.ptr.shape[0] - 1]] = np.arange(self.ptr.shape[0] - 1)
        cs0 = 2.0 * float(st.radius.max()) + cut_extra
        lo, cs, Ls = np.empty(3), np.empty(3), np.empty(3)
        nc = np.empty(3, np.int64)
        for a in range(3):
            if periodic[a] > 0:
                lo[a], Ls[a] = periodic_lo[a], periodic[a]
            else:
                lo[a] = float(st.x[:, a].min())
                Ls[a] = float(st.x[:, a].max()) - lo[a]
            nc[a] = max(1, int(Ls[a] // cs0))
        while nc.prod() > max(8 * n, 27):
            shrink = [a for a in range(3) if periodic[a] == 0 and nc[a] > 1]
            if not shrink:
                break
            for a in shrink:
                nc[a] = max(1, nc[a] // 2)
        for a in range(3):
            cs[a] = Ls[a] / nc[a] if nc[a] > 1 else max(Ls[a], cs0) * (1.0 + 1e-12) + 1e-300
        order, cell_start = knb.cell_sort(st.x, lo, cs, nc)
        st.permute(order)
        del order
        counts = np.empty(n, np.int64)
        # the slab holds slab_width partners per row, the rows with more are searched again
        # into a second, short table: a width for the fullest row would set the rebuild's
        # peak memory (with the new pair ids) for the sake of a few rows
        slab = np.empty((n, self.slab_width), np.int32)
        knb.search_pairs(st.x, st.radius, cell_start, lo, cs, nc, periodic, cut_extra, slab,
                         counts)
        most = int(counts.max()) if n else 0
        rows = np.flatnonzero(counts > self.slab_width).astype(np.int32)
        wide = np.empty((rows.shape[0], most), np.int32)
        # called with no rows too: compiled at the first build, not in the middle of a run
        knb.search_rows(rows, st.x, st.radius, cell_start, lo, cs, nc, periodic, cut_extra, wide)
        P = int(counts.sum())
        p1 = np.empty(P, np.int32)
        p2 = np.empty(P, np.int32)
        knb.pairs_from_slab(slab, counts, st.pid, rows, wide, p1, p2)
        del slab, wide, rows
        self.slab_width = slab_width_for(counts)
        del counts
        # the history and buffer rows move inside their tables (gather_rows_in_place): a second
        # table would double the lists' share of the peak memory at every rebuild
        src = np.empty(P, np.int32)
        knb.pair_sources(self.ptr, self.idx, self.p1, self.p2, old_pid, old_row, st.pid, p1, p2,
                         src)
        n_old = self.p1.shape[0]
        hist = self._table("hist", n_old, P, width)
        knb.gather_rows_in_place(hist, src, n_old, np.zeros(width))
        out = self._table("out", n_old, P, BUF_WIDTH)
        empty_row = np.zeros(BUF_WIDTH)
        empty_row[BUF_TC] = np.inf         # no contact time seen yet
        knb.gather_rows_in_place(out, src, n_old, empty_row)
        del src
        woff = np.zeros(n + 1, np.int64)
        knb.search_walls(st.x, st.radius, wall_point, wall_normal, cut_extra, True, woff,
                         self.wp, self.ww)
        knb.prefix_sum(woff)
        W = int(woff[n])
        wp = np.empty(W, np.int32)
        ww = np.empty(W, np.int32)
        knb.search_walls(st.x, st.radius, wall_point, wall_normal, cut_extra, False, woff, wp,
                         ww)
        whist = np.empty((W, width))
        wout = np.zeros((W, 8))
        wlive = np.ones(W, np.uint8)
        wtc = np.empty(W)
        knb.transfer_walls(self.wptr, self.ww, old_row, self.whist,
                           self.wout[:, BUF_TC].copy(), st.pid, wp, ww, whist, wtc)
        wout[:, BUF_TC] = wtc
        del old_row, old_pid, wtc
        self.wp, self.ww, self.whist, self.wout, self.wlive, self.wptr = wp, ww, whist, wout, wlive, woff
        # the old pairs are done with: released before the incidence rows are built
        self.p1, self.p2, self.ptr, self.idx = p1, p2, None, None
        hist, out = hist[:P], out[:P]
        out[:, :BUF_TC] = 0.0              # the forces are the next step's; t_c is history
        live = np.ones(P, np.uint8)          # carried history rows may be touching
        ptr, idx = knb.incidence(n, p1, p2, st.pid)
        self.p1, self.p2, self.hist, self.out, self.live = p1, p2, hist, out, live
        self.ptr, self.idx = ptr, idx
        self.hist_names = tuple(hist_names)


def slab_width_for(counts) -> int:
    """The pair search's slab width for the next build, from this build's partner counts per
    row: the width that minimises the slab plus the second table of the rows beyond it
    (n w + rows(w) most, in slots), with at most 1/16 of the rows searched twice."""
    n = counts.shape[0]
    if n == 0:
        return 1
    hist = np.bincount(counts)
    most = hist.shape[0] - 1
    over = n - np.cumsum(hist)              # over[w]: rows with more than w partners
    w = np.arange(hist.shape[0])
    cost = np.where(over <= n // 16, n * w + over * most, np.iinfo(np.int64).max)
    return max(1, int(np.argmin(cost)))


def adapted_skin(skin: float, skin_min: float, skin_max: float | None, interval: int,
                 grow_below: int, shrink_above: int, rc0: float, periodic, floor: float) -> float:
    """The adaptive skin [m] after a list that lasted ``interval`` steps: x 1.25 (up to
    skin_max) below ``grow_below`` steps, x 0.8 (down to skin_min) above ``shrink_above``; a
    periodic axis caps the cut-off rc0 + skin below half its length (not below ``floor``)."""
    if skin_max is None or interval <= 0:
        return skin
    if interval < grow_below:
        skin = min(1.25 * skin, skin_max)
    elif interval > shrink_above:
        skin = max(0.8 * skin, skin_min)
    for a in range(3):
        if periodic[a] > 0:
            skin = min(skin, max(0.5 * periodic[a] / (1.0 + 1e-9) - rc0, floor))
    return skin
