"""The case lock: one coupled run per case at a time, and no orphan solver left running.

``<case>/demfoam.lock`` (JSON) names the run that owns the case: its run id, its Python
process and its solver processes, each as (pid, start time in clock ticks since boot) so a
reused pid is never mistaken for the run's process. It is created with O_EXCL when a bridge
starts and removed when the bridge closes or aborts. A lock found at start is

- held by a live Python process: refused (``BridgeError`` naming the run and its pids);
- left by a Python process that has exited: its solver processes that still run (orphans)
  are killed, with a message, and the lock is taken over.
"""
from __future__ import annotations

import json
import os
import signal
import socket
import sys
import time
from pathlib import Path

from .base import BridgeError

LOCK_NAME = "demfoam.lock"


def process_start(pid: int) -> int | None:
    """Start time of a live process [clock ticks since boot]; None if it has exited (or is a
    zombie)."""
    try:
        with open(f"/proc/{int(pid)}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    if fields[0] in ("Z", "X"):
        return None
    return int(fields[19])


def pid_alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie has exited)."""
    return process_start(pid) is not None


def _same_process(entry) -> bool:
    pid, start = entry
    return process_start(pid) == start


def _describe(info: dict) -> str:
    solvers = ", ".join(str(p) for p, _ in info.get("solvers", [])) or "none yet"
    return (f"run {info.get('run_id')} (Python pid {info.get('python', [None])[0]}, solver pid(s) "
            f"{solvers}, started {info.get('started', '?')})")


class CaseLock:
    """The lock of ``case`` for the run ``run_id``."""

    def __init__(self, case, run_id: int):
        self.path = Path(case) / LOCK_NAME
        self.run_id = int(run_id)
        self.solvers: list[list[int]] = []
        self.held = False

    def _info(self) -> dict:
        return {"run_id": self.run_id, "python": [os.getpid(), process_start(os.getpid())],
                "solvers": self.solvers, "host": socket.gethostname(),
                "started": time.strftime("%Y-%m-%d %H:%M:%S")}

    def acquire(self) -> None:
        """Take the lock; clears a stale one (killing its orphan solvers) or refuses."""
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                self._clear_stale()
                continue
            with os.fdopen(fd, "w") as fh:
                json.dump(self._info(), fh)
            self.held = True
            return
        raise BridgeError(f"cannot take the case lock {self.path}: another run keeps creating it")

    def add_solvers(self, pids) -> None:
        """Record solver pids (atomically rewrites the lock)."""
        for pid in pids:
            start = process_start(pid)
            if start is not None and [int(pid), start] not in self.solvers:
                self.solvers.append([int(pid), start])
        if self.held:
            tmp = self.path.with_name(self.path.name + f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps(self._info()))
            os.replace(tmp, self.path)

    def release(self) -> None:
        """Remove the lock if it is still this run's."""
        if not self.held:
            return
        self.held = False
        try:
            if json.loads(self.path.read_text()).get("run_id") == self.run_id:
                self.path.unlink()
        except (OSError, ValueError):
            pass

    def _read(self) -> dict | None:
        for _ in range(20):  # a lock being written right now (O_EXCL, then the JSON)
            try:
                return json.loads(self.path.read_text())
            except FileNotFoundError:
                return None
            except (OSError, ValueError):
                time.sleep(0.05)
        return {}

    def _clear_stale(self) -> None:
        info = self._read()
        if info is None:
            return
        host = info.get("host")
        if host and host != socket.gethostname():
            raise BridgeError(f"{self.path}: the case is in use by {_describe(info)} on host {host}; "
                              "if that run has ended, remove the lock file")
        python = info.get("python") or [None, None]
        owner_alive = python[0] is not None and _same_process(python)
        live = [e for e in info.get("solvers", []) if _same_process(e)]
        if owner_alive and (python[0] != os.getpid() or live):
            raise BridgeError(f"the case {self.path.parent} is in use by {_describe(info)}: wait for that "
                              f"run to end or stop it (kill {python[0]}); if no such run exists, remove "
                              f"{self.path}")
        for pid, _ in live:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        t0 = time.monotonic()
        while any(_same_process(e) for e in live) and time.monotonic() - t0 < 5.0:
            time.sleep(0.02)
        if live:
            print(f"[demfoam] killed the orphan solver process(es) {', '.join(str(p) for p, _ in live)} "
                  f"left in {self.path.parent} by {_describe(info)}: its Python process has exited",
                  file=sys.stderr, flush=True)
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass
