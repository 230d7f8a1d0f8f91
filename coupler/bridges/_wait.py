"""Short adaptive polling shared by the file and MPI bridges (no busy spin, no long sleeps)."""
from __future__ import annotations

import time


class Poller:
    """Sleep 0.2 ms growing to 2 ms between checks; ``alive()`` is checked every ~20 ms."""

    def __init__(self, timeout: float, alive, what: str, fail):
        self.t0 = time.monotonic()
        self.timeout = timeout
        self.alive = alive
        self.what = what
        self.fail = fail
        self.nap = 2e-4
        self.next_check = self.t0

    def wait(self) -> None:
        now = time.monotonic()
        if now >= self.next_check:
            self.next_check = now + 0.02
            reason = self.alive()
            if reason:
                self.fail(f"{self.what}: {reason}")
        if now - self.t0 > self.timeout:
            self.fail(f"{self.what}: nothing from the solver within {self.timeout} s")
        time.sleep(self.nap)
        self.nap = min(2 * self.nap, 2e-3)
