"""What the file and MPI bridges to demfoamSolver share: the layout of the solver's hello and
fluid messages (the same numbers in a file or an MPI buffer) and ``SolverBridge``, the
launch settings, failure reporting and handshake check of a bridge that starts the solver."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .base import Bridge, BridgeError

MAGIC = 0x31424644  # "DFB1"
HELLO_INTS = 8


def new_run_id() -> int:
    """A random 63-bit run id (> 0): the int64 every bridge message of one run carries."""
    return int.from_bytes(os.urandom(8), "little") & 0x7FFF_FFFF_FFFF_FFFF or 1


def parse_hello(ints: np.ndarray, reals: np.ndarray) -> dict:
    """Decode a hello message (int64 header + addressing, float64 [deltaT, rho])."""
    if ints.size < HELLO_INTS or ints[0] != MAGIC:
        raise BridgeError("malformed hello message from the solver")
    n_local = int(ints[3])
    return {"nprocs": int(ints[1]), "rank": int(ints[2]), "n_local": n_local, "n_global": int(ints[4]),
            "pid": int(ints[5]), "formulation": "PGF" if ints[6] == 0 else "FDB", "run_id": int(ints[7]),
            "cells": ints[HELLO_INTS:HELLO_INTS + n_local].astype(np.int64),
            "dt": float(reals[0]), "rho": float(reals[1])}


def assemble_hello(hellos: list[dict]):
    """Check the ranks' hellos against each other; return (n_global, nprocs, dt, rho, form)."""
    h0 = hellos[0]
    n = h0["n_global"]
    seen = np.zeros(n, dtype=np.int64)
    for h in hellos:
        if (h["n_global"], h["nprocs"], h["dt"], h["formulation"]) != \
                (n, h0["nprocs"], h0["dt"], h0["formulation"]):
            raise BridgeError("solver ranks disagree in their hello messages")
        np.add.at(seen, h["cells"], 1)
    if not (seen == 1).all():
        raise BridgeError("the solver ranks' cell addressing does not cover every cell exactly once")
    return n, h0["nprocs"], h0["dt"], h0["rho"], h0["formulation"]


def unpack_fluid(body: np.ndarray, m: int) -> dict:
    """Split a fluid message body (10*m values) into U, p, gradp, divTau."""
    return {"U": body[:3 * m].reshape(m, 3), "p": body[3 * m:4 * m],
            "gradp": body[4 * m:7 * m].reshape(m, 3), "divTau": body[7 * m:10 * m].reshape(m, 3)}


class SolverBridge(Bridge):
    """Base of the bridges that launch ``demfoamSolver`` on ``case`` (``nprocs`` ranks) and
    wait at most ``timeout`` [s] for any one answer. Subclasses define ``log_tail()`` and
    ``_kill()``."""

    def __init__(self, case, *, nprocs: int = 1, dt: float | None = None, timeout: float = 60.0,
                 solver=None, check_fields: bool = True):
        super().__init__(dt=dt, check_fields=check_fields)
        if int(nprocs) < 1:
            raise ValueError(f"nprocs = {nprocs!r}: must be >= 1")
        if not (timeout > 0):
            raise ValueError(f"timeout = {timeout!r} s: must be > 0")
        self.case = Path(case).resolve()
        self.nprocs_requested = int(nprocs)
        self.timeout = float(timeout)
        self._solver = solver
        #: this run's id: passed to the solver, carried by every message both ways
        self.run_id = new_run_id()

    def _solver_args(self) -> list[str]:
        """The run id and this process's pid for the solver (bridgeStartup.H)."""
        return ["-runId", str(self.run_id), "-partnerPid", str(os.getpid())]

    def _check_run_id(self, got: int, what: str) -> None:
        if int(got) != self.run_id:
            self._fail(f"{what} carries run id {int(got)}, this run is {self.run_id}: another solver "
                       f"is using {self.case} (or the message is stale)")

    def _fail(self, msg: str):
        self._kill()
        raise BridgeError(f"{msg}\n{self.log_tail()}")

    def _adopt_hellos(self, hellos: list[dict]) -> None:
        """Take n_cells, nprocs, dt, rho, formulation and the ranks' cells from the hellos;
        a disagreement, a wrong rank count or a dt mismatch stops the solver."""
        for h in hellos:
            self._check_run_id(h["run_id"], f"the hello of solver rank {h['rank']}")
        try:
            self.n_cells, self.nprocs, self.dt, self.rho, self.formulation = assemble_hello(hellos)
            if self.nprocs != self.nprocs_requested:
                raise BridgeError(f"asked for {self.nprocs_requested} solver ranks, got {self.nprocs}")
            self._check_dt(self.dt)
        except BridgeError as exc:
            self._fail(str(exc))
        self._cells = [h["cells"] for h in hellos]
