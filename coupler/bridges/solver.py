"""What the file and MPI bridges to demfoamSolver share: the layout of the solver's hello and
fluid messages (the same numbers in a file or an MPI buffer) and ``SolverBridge``, the
launch settings, failure reporting and handshake check of a bridge that starts the solver.

Around every launch (``_begin`` ... ``_end``): the case is checked (casecheck.py), the case
lock is taken (lock.py) and, in the main thread, SIGTERM raises KeyboardInterrupt, so that
``kill <pid>`` of the Python side aborts the run the way Ctrl-C does (the solver is stopped).
"""
from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np

from .base import Bridge, BridgeError, log_has_fatal
from .casecheck import check_case
from .lock import CaseLock, pid_alive, process_start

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


_SIGTERM = {"holders": 0, "saved": None}


def _sigterm_interrupts(signum, frame):
    raise KeyboardInterrupt("SIGTERM")


def interrupt_in(exc: BaseException):
    """The KeyboardInterrupt behind exc (exc itself, or one in its chain of causes), else None.

    A signal's handler runs at the next Python bytecode, and compiled numba code runs Python
    when it returns an array (it unpickles the array's type there). A SIGTERM that lands then
    raises its KeyboardInterrupt inside numba's call, which reports it as a SystemError
    ("returned a result with an exception set") caused by the interrupt: a stop all the same."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _hold_sigterm() -> bool:
    """While a solver runs, SIGTERM raises KeyboardInterrupt (only from the main thread, and
    only where nobody else has set a handler)."""
    if threading.current_thread() is not threading.main_thread():
        return False
    if _SIGTERM["holders"] == 0:
        if signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
            return False
        _SIGTERM["saved"] = signal.signal(signal.SIGTERM, _sigterm_interrupts)
    _SIGTERM["holders"] += 1
    return True


def _release_sigterm() -> None:
    _SIGTERM["holders"] -= 1
    if _SIGTERM["holders"] == 0 and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _SIGTERM["saved"])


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
        self._pids: list[int] = []
        self._starts: dict[int, int | None] = {}
        self._lock = None
        self._sigterm = False

    # -- around a launch -----------------------------------------------------------
    def _begin(self) -> None:
        """Check the case, take its lock, let SIGTERM abort; raises before anything runs."""
        check_case(self.case, self.nprocs_requested)
        lock = CaseLock(self.case, self.run_id)
        lock.acquire()
        self._lock = lock
        self._sigterm = _hold_sigterm()

    def _track(self, pids) -> None:
        """Solver processes to watch, to kill on abort and to record in the lock."""
        new = [int(p) for p in pids if int(p) not in self._pids]
        self._pids += new
        for pid in new:
            self._starts[pid] = process_start(pid)
        if self._lock is not None and new:
            self._lock.add_solvers(new)

    def _kill_tracked(self) -> None:
        """SIGKILL every tracked solver process that still runs (a reused pid is left alone)."""
        for pid in self._pids:
            start = self._starts.get(pid)
            if start is not None and process_start(pid) == start:
                try:
                    os.kill(pid, 9)
                except OSError:
                    pass

    def _end(self) -> None:
        """Release what _begin took (idempotent)."""
        if self._lock is not None:
            self._lock.release()
            self._lock = None
        if self._sigterm:
            self._sigterm = False
            _release_sigterm()

    def _log_paths(self) -> list[Path]:
        return []

    def _settle(self, limit: float = 1.0) -> None:
        """A solver that is stopping on its own (a FatalError, an exit) gets up to ``limit`` s
        to finish, so that its log is complete before it is read (and nothing is killed
        half-way through writing it)."""
        if not self._pids:
            return
        if not (log_has_fatal(self._log_paths()) or not all(pid_alive(p) for p in self._pids)):
            return
        t0 = time.monotonic()
        while any(pid_alive(p) for p in self._pids) and time.monotonic() - t0 < limit:
            time.sleep(0.01)

    def _solver_args(self) -> list[str]:
        """The run id and this process's pid for the solver (bridgeStartup.H)."""
        return ["-runId", str(self.run_id), "-partnerPid", str(os.getpid())]

    def _check_run_id(self, got: int, what: str) -> None:
        if int(got) != self.run_id:
            self._fail(f"{what} carries run id {int(got)}, this run is {self.run_id}: another solver "
                       f"is using {self.case} (or the message is stale)")

    def _fail(self, msg: str):
        self._settle()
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
