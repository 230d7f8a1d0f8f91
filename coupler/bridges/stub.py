"""StubBridge: an in-process stand-in for the solver, for tests of the particle side.

It checks the particle fields exactly as the solver's bridge end does and returns
the fluid fields a user function gives (zeros where it gives none).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .base import Bridge, BridgeError, FLUID_FIELDS


class StubBridge(Bridge):
    """A prescribed fluid behind the Bridge interface.

    n_cells: number of cells.  dt: the fluid step = coupling interval [s].
    fluid: ``fluid(step, time, fields) -> dict`` with any of U (n,3) [m/s], p (n,) [Pa],
    gradp (n,3) [Pa/m], divTau (n,3) [N m^-3], dp [Pa]; None returns a fluid at rest.
    rho: fluid density [kg/m^3]; formulation: "PGF" or "FDB".
    ``received`` holds the (checked) particle fields of every step.
    """

    def __init__(self, n_cells: int, dt: float, *, fluid: Callable | None = None, rho: float = 1.205,
                 formulation: str = "PGF", expected_dt: float | None = None, check_fields: bool = True):
        super().__init__(dt=expected_dt, check_fields=check_fields)
        if int(n_cells) < 1:
            raise ValueError(f"n_cells = {n_cells!r}: must be >= 1")
        if not (dt > 0):
            raise ValueError(f"dt = {dt!r} s: must be > 0")
        if not (rho > 0):
            raise ValueError(f"rho = {rho!r} kg/m^3: must be > 0")
        if formulation not in ("PGF", "FDB"):
            raise ValueError(f"formulation = {formulation!r}: allowed PGF or FDB")
        self.n_cells, self.dt, self.rho, self.formulation, self.nprocs = int(n_cells), float(dt), float(rho), \
            formulation, 1
        self._fluid = fluid
        self.received: list[dict] = []

    def start(self) -> None:
        if self._started:
            raise BridgeError("start() called twice")
        self._check_dt(self.dt)
        self._started = True

    def _exchange(self, step: int, fields: dict) -> dict:
        n = self.n_cells
        self.received.append({k: v.copy() for k, v in fields.items()})
        t = step * self.dt
        given = self._fluid(step, t, fields) if self._fluid is not None else {}
        out = {}
        for name, ncomp in FLUID_FIELDS.items():
            shape = (n,) if ncomp == 1 else (n, 3)
            a = np.zeros(shape) if name not in given else np.array(np.broadcast_to(given[name], shape), dtype=float)
            out[name] = a
        out.update(time=t, step=step, dp=float(given.get("dp", 0.0)), p_in=float(given.get("p_in", 0.0)),
                   p_out=float(given.get("p_out", 0.0)))
        return out

    def _close(self) -> None:
        pass
