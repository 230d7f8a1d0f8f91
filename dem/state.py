"""Structure-of-arrays particle state (float64, SI)."""
from __future__ import annotations

import numpy as np

# per-particle arrays and their trailing shape; all travel together when rows are reordered
FIELDS = {"x": (3,), "v": (3,), "omega": (3,), "force": (3,), "torque": (3,),
          "external_force": (3,), "u_fluid": (3,), "x_build": (3,),
          "radius": (), "mass": (), "inertia": (), "drag_beta": (),
          "material": (), "pid": ()}
INT_FIELDS = {"material": np.int32, "pid": np.int64}


class State:
    """Particle arrays. Rows are reordered by cell at neighbour rebuilds; ``pid`` is persistent.

    x (n,3) [m]; v (n,3) [m/s]; omega (n,3) [rad/s]; force, torque (n,3) [N], [N m] (last
    computed, contacts + gravity + external); external_force (n,3) [N] added every step;
    drag_beta (n,) [kg/s] and u_fluid (n,3) [m/s] of the implicit fluid drag; radius (n,) [m];
    mass (n,) [kg]; inertia (n,) [kg m^2]; material (n,) int32; pid (n,) int64.
    """

    def __init__(self):
        self._scratch = None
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
            if add is None:
                add = np.zeros((n_new, *shape), old.dtype)
            setattr(self, name, np.ascontiguousarray(np.concatenate([old, add.astype(old.dtype)])))

    def permute(self, order: np.ndarray) -> None:
        """Reorder rows in place (new row r = old row order[r]); array identities are kept."""
        from dem.kernels.neighbours import permute_rows
        need = 3 * self.n
        if self._scratch is None or self._scratch.shape[0] < need:
            # one float64 buffer for the widest field, kept between rebuilds; the integer
            # fields (8 and 4 B items) use it through a view
            self._scratch = np.empty(need, np.float64)
        for name in FIELDS:
            a = getattr(self, name)
            permute_rows(a, order, self._scratch.view(a.dtype))

    def index_of(self, pid) -> np.ndarray:
        """Current rows of the given persistent ids."""
        inv = np.full(int(self.pid.max()) + 1 if self.n else 0, -1, np.int64)
        inv[self.pid] = np.arange(self.n)
        return inv[np.asarray(pid, np.int64)]

    def sorted_by_pid(self) -> np.ndarray:
        """Permutation of rows that sorts them by persistent id."""
        return np.argsort(self.pid, kind="stable")

    def arrays(self) -> dict:
        return {name: getattr(self, name) for name in FIELDS}
