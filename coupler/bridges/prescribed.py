"""A particle-side partner that sends prescribed fields: enough to drive the solver alone."""
from __future__ import annotations

from typing import Callable

from .base import Bridge


def run_prescribed(bridge: Bridge, fields_at: Callable, nsteps: int) -> list[dict]:
    """Start ``bridge``, send ``fields_at(step, time, n_cells)`` for steps 0..nsteps, close.

    fields_at returns the particle fields dict (eps, Ksl, Us, f) of a step; time = step*dt [s].
    Returns the fluid dicts of all steps (index = step).  The bridge is closed on error too.
    """
    if int(nsteps) < 0:
        raise ValueError(f"nsteps = {nsteps!r}: must be >= 0")
    out = []
    with bridge:
        for k in range(int(nsteps) + 1):
            out.append(bridge.exchange(k, fields_at(k, k * bridge.dt, bridge.n_cells)))
    return out
