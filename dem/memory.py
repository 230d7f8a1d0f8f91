"""Returning freed neighbour tables to the system: glibc's fixed mmap threshold.

glibc serves a large malloc from its own mapping and raises its threshold for that after each
such block is freed (up to 32 MB), so the next rebuild's lists (p1, p2, incidence, slack: 0.1-10
MB each) come from the heap, whose freed holes stay resident. In a dense bed that kept about
140 B per particle more resident than the lists need (measured: docs/benchmarks.md, "Rebuild
tables in place"). A fixed threshold keeps every block of 128 kB and more in its own mapping,
given back when freed; the price, a page fault per fresh page, is under 1 % of a rebuild.

Applied once, when the engine is imported. DEMFOAM_MMAP_THRESHOLD [bytes] sets another
threshold; 0 leaves glibc's dynamic one alone.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os

M_MMAP_THRESHOLD = -3          # mallopt parameter number (glibc malloc.h)
DEFAULT_THRESHOLD = 128 * 1024


def fix_mmap_threshold(threshold: int | None = None) -> bool:
    """mallopt(M_MMAP_THRESHOLD, threshold) where the C library is glibc; True if applied."""
    if threshold is None:
        raw = os.environ.get("DEMFOAM_MMAP_THRESHOLD", str(DEFAULT_THRESHOLD))
        try:
            threshold = int(raw)
        except ValueError:
            raise ValueError(f"DEMFOAM_MMAP_THRESHOLD must be an integer number of bytes "
                             f"(0 to leave glibc's own), got {raw!r}") from None
    if threshold <= 0:
        return False
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name)
        mallopt = libc.mallopt
    except (OSError, AttributeError, TypeError):
        return False               # not glibc (musl, macOS): nothing to fix
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    return bool(mallopt(M_MMAP_THRESHOLD, int(threshold)))
