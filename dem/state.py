"""Structure-of-arrays particle state (float64, SI), its finiteness check and memory estimate."""
from __future__ import annotations

import math

import numpy as np

# per-particle arrays and their trailing shape; all travel together when rows are reordered
FIELDS = {"x": (3,), "v": (3,), "omega": (3,), "force": (3,), "torque": (3,),
          "external_force": (3,), "implicit_u": (3,), "implicit_impulse": (3,), "x_build": (3,),
          "radius": (), "mass": (), "inertia": (), "implicit_beta": (),
          "liquid": (), "material": (), "pid": ()}
INT_FIELDS = {"material": np.int32, "pid": np.int64}
# fields that many scenes never set (no fluid, no external force, dry): while all their bits are
# zero they are kept as fresh zero pages, which take no memory, and are not reordered
OFTEN_ZERO_FIELDS = ("external_force", "implicit_u", "implicit_impulse", "implicit_beta", "liquid")
# the inputs of a step: a NaN/inf in any of them spreads to every neighbour within a few steps
CHECKED_FIELDS = ("x", "v", "omega", "external_force", "implicit_u", "implicit_beta", "radius", "mass",
                  "inertia")
# peak memory per particle of the first neighbour build (state + lists + history + the
# build's temporaries), measured: 1.1 kB at 1e6 particles in a dense bed
PEAK_BYTES_PER_PARTICLE = 1100


def all_bits_zero(a: np.ndarray) -> bool:
    """True where every element of a is +0 bit for bit (a -0.0 counts as set). Reading the
    untouched pages of a fresh zero array maps the kernel's zero page: no memory is used."""
    if a.size == 0:
        return True
    a = np.ascontiguousarray(a)
    return not a.view(np.dtype(f"u{a.dtype.itemsize}")).any()


class StateError(ValueError):
    """A particle state that cannot be advanced (NaN/inf, non-positive mass); names the
    particle (persistent id) and the field."""


def available_memory() -> float | None:
    """MemAvailable of /proc/meminfo [bytes], None where it cannot be read."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        return None
    return None


def check_memory(n: int, what: str = "the simulation", available=None) -> float:
    """Estimated peak bytes for ``n`` particles; MemoryError when it exceeds MemAvailable."""
    need = float(n) * PEAK_BYTES_PER_PARTICLE
    avail = available_memory() if available is None else float(available)
    if avail is not None and need > avail:
        raise MemoryError(f"{what}: {n} particles need about {need / 1e9:.3g} GB at the first "
                          f"neighbour build ({PEAK_BYTES_PER_PARTICLE} bytes per particle, measured), "
                          f"but only {avail / 1e9:.3g} GB are available (MemAvailable of /proc/meminfo); "
                          f"use fewer particles or a larger machine")
    return need


class State:
    """Particle arrays. Rows are reordered by cell at neighbour rebuilds; ``pid`` is persistent.

    x (n,3) [m]; v (n,3) [m/s]; omega (n,3) [rad/s]; force, torque (n,3) [N], [N m] (last
    computed, contacts + gravity + external); external_force (n,3) [N] added every step;
    implicit_beta (n,) [kg/s] and implicit_u (n,3) [m/s] of the implicit linear force
    beta (u - v) (the coupler's drag), implicit_impulse (n,3) [N s] its momentum since it was
    reset; radius (n,) [m];
    mass (n,) [kg]; inertia (n,) [kg m^2]; liquid (n,) [m^3] the liquid a particle carries on
    its surface (used by the bridge law liquid-bridge-film; zero and unused otherwise);
    material (n,) int32; pid (n,) int64.
    """

    def __init__(self):
        for name, shape in FIELDS.items():
            setattr(self, name, np.zeros((0, *shape), INT_FIELDS.get(name, np.float64)))

    @property
    def n(self) -> int:
        return self.x.shape[0]

    def append(self, **arrays) -> None:
        n_new = arrays["x"].shape[0]
        for name, shape in FIELDS.items():
            old = getattr(self, name)
            add = arrays.get(name)
            if name in OFTEN_ZERO_FIELDS and all_bits_zero(old) and (
                    add is None or all_bits_zero(np.asarray(add, old.dtype))):
                setattr(self, name, np.zeros((old.shape[0] + n_new, *shape), old.dtype))
                continue
            if add is None:
                add = np.zeros((n_new, *shape), old.dtype)
            setattr(self, name, np.ascontiguousarray(np.concatenate([old, add.astype(old.dtype)])))

    def untouch_zero_fields(self) -> None:
        """Replace each of OFTEN_ZERO_FIELDS whose bits are all zero by fresh zeros (read from
        a file, say), so that it takes no memory until something writes it."""
        for name in OFTEN_ZERO_FIELDS:
            a = getattr(self, name)
            if all_bits_zero(a):
                setattr(self, name, np.zeros(a.shape, a.dtype))

    def permute(self, order: np.ndarray) -> None:
        """Reorder rows in place (new row r = old row order[r]); array identities are kept."""
        from dem.kernels.neighbours import permute_rows
        # one float64 buffer for the widest field; the integer fields (8 and 4 B items) use it
        # through a view. Not kept: it would add 24 B per particle to a rebuild's peak, which
        # comes later, at the pair search
        scratch = np.empty(3 * self.n, np.float64)
        for name in FIELDS:
            a = getattr(self, name)
            # all zero bits (-0.0 counts as set): the reordered array would be the same, and
            # writing it would make its pages resident
            if name in OFTEN_ZERO_FIELDS and all_bits_zero(a):
                continue
            permute_rows(a, order, scratch.view(a.dtype))

    def index_of(self, pid) -> np.ndarray:
        """Current rows of the given persistent ids."""
        inv = np.full(int(self.pid.max()) + 1 if self.n else 0, -1, np.int64)
        inv[self.pid] = np.arange(self.n)
        return inv[np.asarray(pid, np.int64)]

    def sorted_by_pid(self) -> np.ndarray:
        """Permutation of rows that sorts them by persistent id."""
        return np.argsort(self.pid, kind="stable")

    def check(self, when: str = "") -> None:
        """StateError naming the first particle whose step inputs are not finite, or whose
        radius, mass or inertia is not > 0. A sum over each array is the fast path: NaN and
        inf propagate into it, so the per-particle search runs only when something is wrong."""
        for name in CHECKED_FIELDS:
            a = getattr(self, name)
            if a.size == 0 or math.isfinite(float(np.sum(a))):
                continue
            bad = ~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1)
            if bad.any():
                k = int(np.argmax(bad))
                raise StateError(f"particle {int(self.pid[k])}: {name} = {a[k].tolist()} is not finite"
                                 f"{' ' + when if when else ''}; the state cannot be advanced")
        for name in ("radius", "mass", "inertia"):
            a = getattr(self, name)
            if a.size and not float(a.min()) > 0.0:
                k = int(np.argmin(a))
                raise StateError(f"particle {int(self.pid[k])}: {name} = {float(a[k])} must be > 0"
                                 f"{' ' + when if when else ''}")

    def arrays(self) -> dict:
        return {name: getattr(self, name) for name in FIELDS}
