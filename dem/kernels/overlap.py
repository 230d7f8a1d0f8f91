"""The largest overlap of the listed pairs, read from the force buffers' lever-arm factor.

A loop instead of numpy expressions: those make whole-list temporaries (masks, index and
fraction arrays), which at a rebuild added 50-60 B per particle to a dense bed's peak memory.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True)
def largest_gap_fraction(s):
    """max(1 - s) over the pairs with s != 0 (s: lever-arm factor, 1 - alpha/(r1 + r2)), and
    whether any pair has s != 0; (0, False) if none."""
    worst = 0.0
    found = False
    for k in range(s.shape[0]):
        if s[k] != 0.0:
            f = 1.0 - s[k]
            if not found or f > worst:
                worst = f
            found = True
    return worst, found


@njit(cache=True)
def largest_overlap_fraction(s, p1, p2, radius):
    """max over the pairs with s != 0 of alpha / min(r1, r2) = (1 - s)(r1 + r2)/min(r1, r2)."""
    worst = -1.0
    for k in range(s.shape[0]):
        if s[k] != 0.0:
            r1 = radius[p1[k]]
            r2 = radius[p2[k]]
            v = (1.0 - s[k]) * (r1 + r2) / min(r1, r2)
            if v > worst:
                worst = v
    return worst
