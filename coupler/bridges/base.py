"""The bridge interface shared by the file, MPI and stub bridges.

A bridge connects the particle side (Python) to a fluid solver.  One coupling step
is one fluid step; cells are identified by the global cell index of the undecomposed
mesh (OpenFOAM's cell order)::

    bridge.start()                                   # launch/attach; checks dt
    fluid = bridge.exchange(step, {"eps": ..., "Ksl": ..., "Us": ..., "f": ...})
    bridge.close()                                   # orderly shutdown, also on error

Step 0 is the handshake (initial fields in, initial fluid out, no advance); step k >= 1
advances the fluid from t_{k-1} to t_k with the particle fields of t_k.

Particle fields (sent): ``eps`` ndarray(float, (n,)) fluid volume fraction in (0, 1];
``Ksl`` (n,) implicit exchange coefficient >= 0 [kg m^-3 s^-1]; ``Us`` (n,3) drag-weighted
particle velocity [m/s]; ``f`` (n,3) explicit momentum source on the fluid [N m^-3].

Fluid fields (returned dict): ``U`` (n,3) interstitial velocity [m/s]; ``p`` (n,)
physical pressure with its hydrostatic part [Pa]; ``gradp`` (n,3) [Pa/m]; ``divTau``
(n,3) viscous stress divergence [N m^-3]; scalars ``dp`` = ``p_in`` - ``p_out``
(area means on the inlet/outlet patches) [Pa], ``time`` [s], ``step``.
"""
from __future__ import annotations

import abc
from pathlib import Path

import numpy as np

#: particle-side fields and their number of components
PARTICLE_FIELDS = {"eps": 1, "Ksl": 1, "Us": 3, "f": 3}
#: fluid fields returned by the solver and their number of components
FLUID_FIELDS = {"U": 3, "p": 1, "gradp": 3, "divTau": 3}


class BridgeError(RuntimeError):
    """The partner died, timed out, sent something malformed, or refused the input."""


class BridgeFieldError(BridgeError, ValueError):
    """A particle-side field is missing, has the wrong shape or an invalid value."""


def check_particle_fields(fields: dict, n_cells: int) -> dict:
    """Validate and normalise the particle fields of one step.

    Returns a dict of C-contiguous float64 arrays, shapes (n,) or (n,3).
    Raises BridgeFieldError naming the field, the allowed range and the first bad cell.
    """
    if not isinstance(fields, dict):
        raise BridgeFieldError(f"particle fields must be a dict with keys {list(PARTICLE_FIELDS)}")
    unknown = set(fields) - set(PARTICLE_FIELDS)
    if unknown:
        raise BridgeFieldError(f"unknown particle field(s) {sorted(unknown)}; allowed: {list(PARTICLE_FIELDS)}")
    out = {}
    for name, ncomp in PARTICLE_FIELDS.items():
        if name not in fields:
            raise BridgeFieldError(f"particle field {name!r} is missing (need {list(PARTICLE_FIELDS)})")
        a = np.ascontiguousarray(fields[name], dtype=np.float64)
        shape = (n_cells,) if ncomp == 1 else (n_cells, 3)
        if a.shape != shape:
            raise BridgeFieldError(f"particle field {name!r} has shape {a.shape}, expected {shape}")
        bad = ~np.isfinite(a) if ncomp == 1 else ~np.isfinite(a).all(axis=1)
        if name == "eps":
            bad |= ~((a > 0.0) & (a <= 1.0))
            rule = "the fluid volume fraction must be in (0, 1]"
        elif name == "Ksl":
            bad |= ~(a >= 0.0)
            rule = "the exchange coefficient must be finite and >= 0 [kg m^-3 s^-1]"
        else:
            rule = "values must be finite"
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise BridgeFieldError(f"particle field {name!r} = {a[i]} in cell {i}: {rule}")
        out[name] = a
    return out


def fatal_block(lines: list[str]) -> tuple[int, int] | None:
    """(first, end) line indices of the last OpenFOAM FatalError block in ``lines``: from its
    ``--> FOAM FATAL`` line to ``FOAM exiting``/``FOAM aborting`` (at most 40 lines), or None."""
    start = None
    for i in range(len(lines) - 1, -1, -1):
        if "FOAM FATAL" in lines[i]:
            start = i
            break
    if start is None:
        return None
    end = min(len(lines), start + 40)
    for j in range(start, end):
        if "FOAM exiting" in lines[j] or "FOAM aborting" in lines[j]:
            end = j + 1
            break
    return start, end


def log_tail(paths, n_lines: int = 25) -> str:
    """The last lines of the partner's log file(s), for error messages. The last FatalError
    block is always shown whole, also when more than ``n_lines`` lines follow it (an MPI
    abort message, the other ranks' output) or the tail would cut it in half."""
    parts = []
    for p in paths:
        p = Path(p)
        if not p.is_file():
            continue
        lines = p.read_text(errors="replace").splitlines()
        first = max(0, len(lines) - n_lines)
        block = fatal_block(lines)
        if block is not None and block[0] < first:
            a, b = block
            head = lines[a:b]
            rest = lines[max(first, b):]
            skipped = max(first, b) - b
            text = "\n".join(head + ([f"[... {skipped} lines ...]"] if skipped else []) + rest)
            parts.append(f"--- {p.name} (its FatalError and the last {len(rest)} lines) ---\n{text}")
        else:
            tail = lines[first:]
            parts.append(f"--- {p.name} (last {len(tail)} lines) ---\n" + "\n".join(tail))
    return "\n".join(parts) if parts else "(no solver log)"


def log_has_fatal(paths) -> bool:
    """True when an OpenFOAM FatalError has been written to one of the logs."""
    for p in paths:
        p = Path(p)
        if p.is_file():
            with open(p, "rb") as fh:
                size = fh.seek(0, 2)
                fh.seek(max(0, size - 20000))
                data = fh.read()
                if b"FOAM FATAL" in data or b"FOAM aborting" in data:
                    return True
    return False


class Bridge(abc.ABC):
    """One interface, three implementations (FileBridge, MPIBridge, StubBridge).

    After ``start()``: ``n_cells`` (global cells), ``dt`` (fluid step = coupling interval
    [s]), ``rho`` (fluid density [kg/m^3]), ``formulation`` ("PGF" or "FDB"),
    ``nprocs`` (solver ranks).
    """

    n_cells: int
    dt: float
    rho: float
    formulation: str
    nprocs: int

    def __init__(self, *, dt: float | None = None, check_fields: bool = True):
        if dt is not None and not (float(dt) > 0):
            raise ValueError(f"dt = {dt!r} s: the coupling interval must be > 0")
        self._expected_dt = None if dt is None else float(dt)
        self._check = bool(check_fields)
        self._next_step = 0
        self._started = False
        self._closed = False

    # -- the interface -------------------------------------------------------------
    @abc.abstractmethod
    def start(self) -> None:
        """Launch or attach the partner; check the coupling interval."""

    def exchange(self, step: int, fields: dict) -> dict:
        """Send the particle fields of ``step``, return the fluid fields after it."""
        if not self._started or self._closed:
            raise BridgeError("exchange() before start() or after close()")
        if step != self._next_step:
            raise BridgeError(f"step {step} out of order: the next step is {self._next_step}")
        if self._check:
            fields = check_particle_fields(fields, self.n_cells)
        else:  # only to test the solver's own checks
            fields = {k: np.ascontiguousarray(v, dtype=np.float64) for k, v in fields.items()}
        try:
            fluid = self._exchange(step, fields)
        except BaseException:
            self._abort()
            raise
        for name, ncomp in FLUID_FIELDS.items():
            if not np.isfinite(fluid[name]).all():
                self._abort()
                raise BridgeError(f"step {step}: the solver returned a non-finite {name!r} field"
                                  f"\n{self.log_tail()}")
        self._next_step = step + 1
        return fluid

    def close(self) -> None:
        """Stop the partner in order (idempotent); kills it if it does not stop."""
        if self._started and not self._closed:
            self._closed = True
            self._close()
        self._closed = True

    # -- for the implementations ----------------------------------------------------
    @abc.abstractmethod
    def _exchange(self, step: int, fields: dict) -> dict: ...

    @abc.abstractmethod
    def _close(self) -> None: ...

    def _abort(self) -> None:
        """Tear down after an error (no orderly stop)."""
        self._closed = True

    def log_tail(self) -> str:
        return ""

    def _check_dt(self, dt_solver: float) -> None:
        if self._expected_dt is not None and abs(dt_solver - self._expected_dt) > 1e-9 * self._expected_dt:
            raise BridgeError(f"coupling interval mismatch: the solver's deltaT is {dt_solver} s, "
                              f"the particle side expects {self._expected_dt} s")

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self._abort()
        return False
