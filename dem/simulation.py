"""Simulation: the public entry point of the DEM engine.

Step order (velocity Verlet, ``Simulation.run``):
  1. half kick  v += dt/2 F/m (the implicit linear force, see dem/kernels/integrate.py),
     omega += dt/2 T/I;
  2. drift  x += dt v, periodic wrap, walls move; if the largest displacement since the last
     neighbour build (plus the walls' travel) exceeds skin/2: rebuild (reorders rows by cell,
     carries every pair's history by persistent ids);
  3. forces at the new positions with the half-step velocities: pair and wall contacts,
     gravity, external_force, force callbacks;
  4. second half kick; step += 1; callbacks.
"""
from __future__ import annotations

import math
import numbers
import sys
import time as _time
import warnings
from dataclasses import dataclass, field

import numpy as np

from dem.contacts import ContactTable
from dem.integrator import VelocityVerlet
from dem.kernels.layout import BUF_S
from dem.kernels import overlap as koverlap
from dem.neighbours import NeighbourLists, adapted_skin
from dem.materials import Material, effective_modulus
from dem.schema import RADIUS_RANGE
from dem.state import State, StateError, check_memory
from dem.timestep import hertz_contact_time, rayleigh_time
from dem.walls import PlaneWall, box_walls

MIN_STEPS_PER_CONTACT = 20


def _round_down(x: float, digits: int = 3) -> float:
    """x > 0 rounded down to `digits` significant digits (19.99 -> 19.9, not 20)."""
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.floor(x / scale * (1 + 1e-12)) * scale
# accepted particle radii [m] and speeds [m/s]: outside them masses underflow or the contact
# time estimates overflow, and no contact law here applies
MAX_SPEED = 1e4
# a contact overlap above this fraction of the smaller radius is warned about (once per
# simulation): Hertz theory assumes overlaps small against the radius
OVERLAP_WARN_FRACTION = 0.2
# a step in which a particle at the impact speed travels more than this fraction of the
# smallest radius is warned about before the run (once per simulation)
TRAVEL_WARN_FRACTION = 0.5


@dataclass
class Stats:
    """Run statistics. min_contact_time [s]: shortest contact duration estimated at first touch
    of any contact (from its approach speed, by the normal law); steps_per_contact: that / dt;
    max_overlap_fraction: largest contact overlap / smaller radius seen (at neighbour rebuilds
    and at the end of each run)."""
    steps: int = 0
    time: float = 0.0
    rebuilds: int = 0
    min_contact_time: float = math.inf
    steps_per_contact: float = math.inf
    max_overlap_fraction: float = 0.0
    warnings: list = field(default_factory=list)


class Simulation:
    """A DEM scene: materials, particles, walls, contact models; ``run`` advances it.

    gravity (3,) [m/s^2]; skin [m] Verlet skin (default 0.1 mean diameter); skin_max [m]: when
    given (> skin), the skin adapts between skin and skin_max to the rebuild interval (see
    ``_adapt_skin``); results do not depend on the skin, only the cost does;
    overlap_tolerance [-]: largest initial overlap accepted, as a fraction of the smaller radius.
    """

    def __init__(self, gravity=(0.0, 0.0, 0.0), skin: float | None = None,
                 overlap_tolerance: float = 0.01, skin_max: float | None = None):
        try:
            g = np.asarray(gravity, float).reshape(-1)
        except (TypeError, ValueError):
            g = np.full(1, np.nan)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be 3 finite numbers [m/s^2], got {gravity!r}")
        self.gravity = g
        if skin is not None and (isinstance(skin, bool) or not isinstance(skin, numbers.Real)
                                 or not (math.isfinite(skin) and skin > 0)):
            raise ValueError(f"skin must be a number > 0 m, got {skin!r}")
        self.skin = skin
        if isinstance(overlap_tolerance, bool) or not isinstance(overlap_tolerance, numbers.Real) \
                or not 0 <= overlap_tolerance < 1:
            raise ValueError(f"overlap_tolerance must be a number in [0, 1), got {overlap_tolerance!r}")
        if skin_max is not None and not (math.isfinite(skin_max) and skin_max > 0
                                         and (skin is None or skin_max >= skin)):
            raise ValueError(f"skin_max must be finite, > 0 m and >= skin, got {skin_max}")
        self.skin_max = skin_max
        self._skin0 = skin             # the skin asked for (self.skin adapts when skin_max)
        self._build_step = 0           # step count at the last neighbour build
        self.overlap_tolerance = float(overlap_tolerance)
        self.materials: list[Material] = []
        self._mat_index: dict[str, int] = {}
        self.contact_table = ContactTable()
        self.walls: list[PlaneWall] = []
        self.periodic = np.zeros(3)        # periodic length per axis [m], 0 = not periodic
        self.periodic_lo = np.zeros(3)
        self.state = State()
        self.stats = Stats()
        self.integrator = VelocityVerlet()
        self.writers: list = []          # output callbacks every run() calls, before its own
        self._next_pid = 0
        self._has_implicit = False
        self._prepared = False
        self.neighbours: NeighbourLists | None = None
        self._cc = None                # the compiled contact table (dem.contacts)
        self._pid_checked = 0          # pids below this passed the initial-overlap check

    # ------------------------------------------------------------------ scene building
    def add_material(self, material: Material) -> int:
        if not isinstance(material, Material):
            raise ValueError("add_material needs a dem.Material")
        if material.name in self._mat_index:
            raise ValueError(f"material {material.name!r} already added")
        self._mat_index[material.name] = len(self.materials)
        self.materials.append(material)
        self._prepared = False
        return self._mat_index[material.name]

    def material_id(self, name: str) -> int:
        try:
            return self._mat_index[name]
        except KeyError:
            raise ValueError(f"unknown material {name!r}; add it with add_material") from None

    def set_contact(self, mat_a: str, mat_b: str, law: str | None = None, *, normal=None,
                    damping=None, tangential=None, bridge=None, **params) -> None:
        """Contact model of a material pair; see docs/dem-api.md and docs/contact-laws.md."""
        self.contact_table.set(self.material_id(mat_a), self.material_id(mat_b), (mat_a, mat_b),
                               law, normal=normal, damping=damping, tangential=tangential,
                               bridge=bridge, **params)
        self._prepared = False

    def add_particles(self, x, radius, material: str, v=None, omega=None) -> np.ndarray:
        """Add particles; x (n,3) [m], radius (n,) or scalar [m], v, omega (n,3). Returns pids."""
        try:
            if np.asarray(x).dtype.kind not in "iuf" or np.asarray(radius).dtype.kind not in "iuf":
                raise TypeError("not numbers")
            x = np.array(x, float, ndmin=2)
            radius = np.asarray(radius, float)
        except (TypeError, ValueError):
            raise ValueError(f"add_particles: x (n, 3) [m] and radius [m] must be numbers, got "
                             f"x = {str(x)[:60]}, radius = {str(radius)[:60]}") from None
        if x.ndim != 2 or x.shape[1] != 3:
            raise ValueError(f"x must have shape (n, 3), got {x.shape}")
        n = x.shape[0]
        r = np.broadcast_to(np.asarray(radius, float), (n,)).copy()
        if not np.all(np.isfinite(x)):
            raise ValueError("particle positions x must be finite (no NaN/inf)")
        if n and not (np.all(np.isfinite(r)) and RADIUS_RANGE[0] <= r.min() and r.max() <= RADIUS_RANGE[1]):
            bad = r[~(np.isfinite(r) & (r >= RADIUS_RANGE[0]) & (r <= RADIUS_RANGE[1]))][0]
            raise ValueError(f"radius = {bad} m: must be in [{RADIUS_RANGE[0]:g}, {RADIUS_RANGE[1]:g}] m")
        mid = self.material_id(material)
        mat = self.materials[mid]
        vel = np.zeros((n, 3)) if v is None else np.array(np.broadcast_to(np.asarray(v, float), (n, 3)))
        om = np.zeros((n, 3)) if omega is None else np.array(np.broadcast_to(np.asarray(omega, float), (n, 3)))
        if not (np.all(np.isfinite(vel)) and np.all(np.isfinite(om))):
            raise ValueError("particle velocities v and omega must be finite")
        if n and np.abs(vel).max() > MAX_SPEED:
            raise ValueError(f"particle velocity v = {np.abs(vel).max():g} m/s: each component must be "
                             f"<= {MAX_SPEED:g} m/s")
        if n and np.max(np.abs(om) * r[:, None]) > MAX_SPEED:
            raise ValueError(f"particle angular velocity omega: |omega| radius = "
                             f"{np.max(np.abs(om) * r[:, None]):g} m/s must be <= {MAX_SPEED:g} m/s")
        check_memory(self.state.n + n, "add_particles")
        mass = mat.density * 4.0 / 3.0 * np.pi * r ** 3
        pid = np.arange(self._next_pid, self._next_pid + n, dtype=np.int64)
        self._next_pid += n
        self.state.append(x=x, v=vel, omega=om, radius=r, mass=mass, inertia=0.4 * mass * r * r,
                          material=np.full(n, mid, np.int32), pid=pid, x_build=x)
        self._prepared = False
        return pid

    def add_wall(self, wall: PlaneWall) -> int:
        self.material_id(wall.material)
        self.walls.append(wall)
        self._prepared = False
        return len(self.walls) - 1

    def add_box(self, lo, hi, material: str) -> list[int]:
        """Six inward planes of the box [lo, hi] (none along periodic axes). Returns wall ids."""
        skip = tuple(a for a in range(3) if self.periodic[a] > 0)
        return [self.add_wall(w) for w in box_walls(lo, hi, material, skip)]

    def set_periodic(self, axis: int, lo: float, hi: float) -> None:
        if axis not in (0, 1, 2):
            raise ValueError(f"periodic axis must be 0, 1 or 2, got {axis}")
        if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
            raise ValueError(f"periodic bounds need lo < hi, got {lo}, {hi}")
        self.periodic[axis] = hi - lo
        self.periodic_lo[axis] = lo
        self._prepared = False

    # ------------------------------------------------------------------ time step
    @property
    def dt(self) -> float | None:
        """Time step [s] (``sim.integrator.dt``)."""
        return self.integrator.dt

    @dt.setter
    def dt(self, value: float) -> None:
        self.integrator.set_dt(value, self.stats)

    def _impact_velocity(self, impact_velocity):
        if impact_velocity is not None:
            if isinstance(impact_velocity, bool) or not isinstance(impact_velocity, numbers.Real) \
                    or not 0 < impact_velocity <= MAX_SPEED:
                raise ValueError(f"impact_velocity = {impact_velocity!r}: must be a number in "
                                 f"(0, {MAX_SPEED:g}] m/s")
            return float(impact_velocity)
        v = self.state.v
        vmax = float(np.max(np.linalg.norm(v, axis=1))) if self.state.n else 0.0
        if not vmax <= math.sqrt(3.0) * MAX_SPEED:
            k = int(np.argmax(np.linalg.norm(v, axis=1)))
            raise StateError(f"particle {int(self.state.pid[k])}: v = {v[k].tolist()} m/s: each "
                             f"component must be finite and <= {MAX_SPEED:g} m/s")
        drop = math.sqrt(vmax * vmax + 2.0 * float(np.linalg.norm(self.gravity)) * self.drop_height())
        return max(1.0, 2.0 * vmax, drop)

    def drop_height(self) -> float:
        """Height [m] the highest particle can fall along gravity: down to the highest floor
        wall (a plane facing against gravity) below the lowest particle, else to the lowest
        particle. Gives the impact speed sqrt(v^2 + 2 g h) the time step is chosen for."""
        g = float(np.linalg.norm(self.gravity))
        if g == 0.0 or self.state.n == 0:
            return 0.0
        up = -self.gravity / g
        z = self.state.x @ up
        floor = float(np.min(z - self.state.radius))
        floors = [float(np.dot(w.point, up)) for w in self.walls if np.dot(w.normal, up) > 0.5]
        below = [f for f in floors if f <= floor]
        if below:
            floor = max(below)
        return max(0.0, float(z.max()) - floor)

    def critical_times(self, impact_velocity=None) -> tuple[float, float]:
        """(Rayleigh time, shortest Hertz contact time) [s] over the scene's materials. The
        default impact velocity is max(1 m/s, twice the largest particle speed, the speed of a
        fall through :meth:`drop_height` under gravity)."""
        if self.state.n == 0:
            raise ValueError("no particles: add particles before choosing the time step")
        v = self._impact_velocity(impact_velocity)
        st = self.state
        t_r, t_h = math.inf, math.inf
        wall_mats = {self.material_id(w.material) for w in self.walls}
        for m in np.unique(st.material):
            sel = st.material == m
            mat = self.materials[m]
            rmin = float(st.radius[sel].min())
            mmin = float(st.mass[sel].min())
            t_r = min(t_r, rayleigh_time(rmin, mat.density, mat.E, mat.nu))
            others = [(o, False) for o in np.unique(st.material)] + [(w, True) for w in wall_mats]
            for o, is_wall in others:
                E = effective_modulus(mat, self.materials[o])
                if is_wall:
                    t_h = min(t_h, hertz_contact_time(rmin, mmin, E, v))
                else:
                    sel2 = st.material == o
                    r2, m2 = float(st.radius[sel2].min()), float(st.mass[sel2].min())
                    t_h = min(t_h, hertz_contact_time(rmin * r2 / (rmin + r2),
                                                      mmin * m2 / (mmin + m2), E, v))
        return t_r, t_h

    def set_timestep(self, fraction: float = 0.2, impact_velocity=None) -> float:
        """dt = min(fraction * min(t_Rayleigh, t_Hertz), t_Hertz / MIN_STEPS_PER_CONTACT):
        the Hertz contact time at ``impact_velocity`` [m/s] (default: the scene's, see
        :meth:`critical_times`) is always resolved by at least 20 steps, which for soft
        materials is the binding limit (Rayleigh's is for stiff ones)."""
        if isinstance(fraction, bool) or not isinstance(fraction, numbers.Real) or not 0 < fraction <= 1:
            raise ValueError(f"time-step fraction = {fraction!r}: must be a number in (0, 1]")
        t_r, t_h = self.critical_times(impact_velocity)
        self.dt = min(fraction * min(t_r, t_h), t_h / MIN_STEPS_PER_CONTACT)
        return self.integrator.dt

    # ------------------------------------------------------------------ coupling hooks
    @property
    def external_force(self) -> np.ndarray:
        """(n,3) [N] force added to every particle each step (kept until changed)."""
        return self.state.external_force

    @external_force.setter
    def external_force(self, value) -> None:
        self.state.external_force[...] = value

    @property
    def wall_points(self) -> np.ndarray:
        """(n_walls, 3) [m] the current point of every wall (moved by its velocity so far)."""
        if getattr(self, "_wall_point", None) is None or len(self._wall_point) != len(self.walls):
            return np.array([w.point for w in self.walls], float).reshape(len(self.walls), 3)
        return self._wall_point.copy()

    def add_force_callback(self, fn) -> None:
        """fn(sim) runs every step after the contact forces, before the second half kick."""
        self.integrator.force_callbacks.append(fn)

    def set_implicit_force(self, beta, u_ref) -> None:
        """A linear force beta (u_ref - v) on each particle, integrated implicitly in the kicks
        (dem/kernels/integrate.py): beta (n,) [kg/s] >= 0, u_ref (n,3) [m/s] (kept until
        changed). A coupler sets the fluid drag this way; beta = 0 is no force."""
        beta = np.broadcast_to(np.asarray(beta, float), (self.state.n,))
        u = np.broadcast_to(np.asarray(u_ref, float), (self.state.n, 3))
        if not np.all(np.isfinite(beta)) or np.any(beta < 0):
            raise ValueError("implicit force: beta must be finite and >= 0 kg/s")
        if not np.all(np.isfinite(u)):
            raise ValueError("implicit force: u_ref must be finite [m/s]")
        self.state.implicit_beta[...] = beta
        self.state.implicit_u[...] = u
        self._has_implicit = True

    def implicit_force(self) -> np.ndarray:
        """beta (u_ref - v) [N] (n,3) at the current velocities."""
        return self.state.implicit_beta[:, None] * (self.state.implicit_u - self.state.v)

    def implicit_impulse(self) -> np.ndarray:
        """Momentum [N s] (n,3) the implicit force gave each particle since the last
        :meth:`set_implicit_impulse`: the sum over the half kicks of h beta (u_ref - v'), v' the
        velocity after the kick (exact for the discrete update, see dem/kernels/integrate.py),
        on top of the value set there. Saved with restarts."""
        return self.state.implicit_impulse.copy()

    def set_implicit_impulse(self, value=0.0) -> None:
        """Restart the implicit-impulse sum at ``value`` (n,3) [N s] (default 0)."""
        value = np.broadcast_to(np.asarray(value, float), (self.state.n, 3))
        if not np.all(np.isfinite(value)):
            raise ValueError("implicit impulse must be finite [N s]")
        self.state.implicit_impulse[...] = value

    # ------------------------------------------------------------------ set-up
    def _setup_contacts(self) -> None:
        self._cc = self.contact_table.compile(self.materials, self.state,
                                              [self.material_id(w.material) for w in self.walls])

    def _wall_arrays(self):
        nw = len(self.walls)
        # walls keep the position they have travelled to (a re-preparation after add_particles
        # or set_contact must not move a lid back to its start); new walls start at their point
        old = getattr(self, "_wall_point", None)
        self._wall_point = np.array([w.point for w in self.walls], float).reshape(nw, 3)
        if old is not None and self.neighbours is not None:
            k = min(len(old), nw)
            self._wall_point[:k] = old[:k]
        self._wall_normal = np.array([w.normal for w in self.walls], float).reshape(nw, 3)
        self._wall_vel = np.array([w.velocity for w in self.walls], float).reshape(nw, 3)
        self._wall_mat = np.array([self._cc.wall_column(self.material_id(w.material))
                                   for w in self.walls],
                                  np.int32).reshape(nw)
        self._wall_speed = float(np.linalg.norm(self._wall_vel, axis=1).max()) if nw else 0.0

    def _validate(self) -> None:
        st = self.state
        if st.n == 0:
            raise ValueError("no particles in the simulation")
        st.check("at the start of the run")
        if self.integrator.dt is None:
            raise ValueError("dt is not set: call sim.set_timestep(fraction) or set sim.dt [s]")
        if self.skin is None:
            self.skin = 0.2 * float(st.radius.mean())
        if self._skin0 is None:
            self._skin0 = self.skin
        if self.skin_max is not None and self.skin_max < self.skin:
            raise ValueError(f"skin_max ({self.skin_max} m) is below the skin ({self.skin} m)")
        self._check_dt(self.integrator.dt)

    def _check_dt(self, dt: float) -> None:
        _, t_h = self.critical_times()
        if not t_h > 0:
            raise ValueError(f"the shortest Hertz contact time is {t_h:.3g} s: check the materials' E "
                             f"and density and the particle radii and speeds")
        if dt > 0.5 * t_h:
            raise ValueError(f"dt = {dt:.3g} s resolves no contact: the shortest Hertz "
                             f"contact time is {t_h:.3g} s; dt must be < {0.5 * t_h:.3g} s "
                             "(aim for < 1/20 of it)")
        self.integrator.dt_checked = True

    def law_contact_time(self, impact_velocity=None) -> tuple[float, str]:
        """(shortest contact time [s] by the scene's own normal laws, which pair) at
        ``impact_velocity`` [m/s] (default as :meth:`critical_times`), for the smallest particles
        of each material pair; needs the compiled contacts (after the first run's set-up).
        Differs from the Hertz time of :meth:`critical_times` where a law is stiffer than
        Hertz from E: a linear spring given its stiffness or contact time, a plastic
        unloading."""
        v = self._impact_velocity(impact_velocity)
        cc, st, nm = self._cc, self.state, len(self.materials)
        pmats = [int(m) for m in np.unique(st.material)]
        wmats = sorted({self.material_id(w.material) for w in self.walls})
        best, which = math.inf, ""
        for a in pmats:
            sa = st.material == a
            ra, ma = float(st.radius[sa].min()), float(st.mass[sa].min())
            for b, is_wall in [(b, False) for b in pmats if b >= a] + [(w, True) for w in wmats]:
                if is_wall:
                    rs, ms, row = ra, ma, int(cc.matpair[a, cc.wall_column(b)])
                else:
                    sb = st.material == b
                    rb, mb = float(st.radius[sb].min()), float(st.mass[sb].min())
                    rs, ms, row = ra * rb / (ra + rb), ma * mb / (ma + mb), int(cc.matpair[a, b])
                law = cc.km.models[int(cc.pair_model[row])].laws()["normal"]
                if law.contact_time is None:
                    continue
                t = float(getattr(cc.km.module, law.contact_time.__name__)(v, rs, ms,
                                                                            cc.pair_params, row))
                if t < best:
                    best = t
                    which = (f"{law.name} between {self.materials[a].name!r} and "
                             f"{'wall ' if is_wall else ''}{self.materials[b].name!r}")
        return best, which

    def _check_law_dt(self, dt: float) -> None:
        """dt against the contact time of the scene's own normal laws (the Hertz check of
        :meth:`_check_dt` does not see a linear spring stiffer than Hertz from E: a contact
        shorter than a step makes velocity Verlet create energy without bound)."""
        t, which = self.law_contact_time()
        if dt > 0.5 * t:
            raise ValueError(f"dt = {dt:.3g} s resolves no contact: the contact time of {which} is "
                             f"{t:.3g} s; dt must be < {0.5 * t:.3g} s (aim for < 1/20 of it)")
        # a step longer than the time to cross half the smallest radius at the impact speed
        # lets two spheres jump through each other between force evaluations (the Hertz time
        # of a very soft material at a high speed allows it): nothing else would report it
        # (the approach speed without the time step's 1 m/s floor; two spheres at least: a
        # plane wall is a half-space, nothing passes it)
        st = self.state
        vmax = float(np.max(np.linalg.norm(st.v, axis=1)))
        g = float(np.linalg.norm(self.gravity))
        v = max(2.0 * vmax, math.sqrt(vmax * vmax + 2.0 * g * self.drop_height()))
        r_min = float(st.radius.min())
        head = "dt x impact speed"
        if st.n > 1 and v * dt > TRAVEL_WARN_FRACTION * r_min and not all(
                m.normal == "none" for m in self._cc.km.models) \
                and not any(w.startswith(head) for w in self.stats.warnings):
            msg = (f"{head} = {v * dt:.3g} m is above {TRAVEL_WARN_FRACTION} of the smallest "
                   f"radius ({r_min:.3g} m): particles at {v:.3g} m/s can pass through each other "
                   f"between steps without a contact; dt must be <= "
                   f"{_round_down(TRAVEL_WARN_FRACTION * r_min / v):.3g} s for this speed (the "
                   f"material is also too soft for it if Hertz's overlap exceeds the radius)")
            self.stats.warnings.append(msg)
            warnings.warn(msg, RuntimeWarning, stacklevel=4)

    def _prepare(self) -> None:
        if self._prepared:
            return
        self._validate()
        self._setup_contacts()
        self._check_law_dt(self.integrator.dt)
        self._wall_arrays()
        rc = 2.0 * float(self.state.radius.max()) + self.skin + self._cc.reach_max
        for a in range(3):
            L = self.periodic[a]
            if L > 0:
                if L <= 2.0 * rc:
                    raise ValueError(f"periodic length along axis {a} ({L} m) must exceed twice "
                                     f"the neighbour cut-off ({2 * rc} m)")
                xa = self.state.x[:, a]
                xa -= L * np.floor((xa - self.periodic_lo[a]) / L)
        check_memory(self.state.n, "the neighbour build")
        if self.neighbours is None:
            self.neighbours = NeighbourLists(self._cc.km.width)
        elif self.neighbours.hist_names != tuple(self._cc.km.history_names):
            self.neighbours.remap_history(tuple(self._cc.km.history_names))
        self._build_step = self.stats.steps
        self._rebuild()
        # particles added after a run are checked like those of the start; the overlaps of
        # the others are the run's own
        if self._pid_checked < self._next_pid:
            self._check_overlaps(self._pid_checked)
            self._pid_checked = self._next_pid
        # prepared before the force callbacks run: a callback may ask for sim.contacts()
        self._prepared = True
        try:
            self.integrator.initial_forces(self)
        except BaseException:
            self._prepared = False
            raise

    OVERLAP_CHUNK = 1 << 13       # pairs per chunk of the initial-overlap check

    def _check_overlaps(self, new_from: int = 0) -> None:
        """Initial overlaps of the particles with pid >= new_from (with anything)."""
        nb, st = self.neighbours, self.state
        tol = self.overlap_tolerance
        worst, k = -np.inf, -1
        # in chunks: whole-list temporaries would set the run's peak memory (about 250 B per
        # particle in a dense bed, more than a rebuild needs)
        for c0 in range(0, nb.p1.size, self.OVERLAP_CHUNK):
            rows = slice(c0, c0 + self.OVERLAP_CHUNK)
            p1, p2 = nb.p1[rows], nb.p2[rows]
            d = nb.pair_vectors(st.x, self.periodic, rows)[1]
            r1, r2 = st.radius[p1], st.radius[p2]
            rel = (r1 + r2 - d) / np.minimum(r1, r2)
            if new_from:
                rel = np.where(np.maximum(st.pid[p1], st.pid[p2]) >= new_from, rel, -np.inf)
            q = int(rel.argmax())
            if rel[q] > worst:
                worst, k = float(rel[q]), c0 + q
        if worst > tol:
            raise ValueError(f"initial overlap of particles {st.pid[nb.p1[k]]} and "
                             f"{st.pid[nb.p2[k]]} is {worst:.3g} of the smaller radius; "
                             f"allowed <= overlap_tolerance = {tol}")
        if nb.wp.size:
            dw = self._wall_distances()
            rel = (st.radius[nb.wp] - dw) / st.radius[nb.wp]
            if new_from:
                rel = np.where(st.pid[nb.wp] >= new_from, rel, -np.inf)
            if rel.max() > tol:
                k = int(rel.argmax())
                raise ValueError(f"initial overlap of particle {st.pid[nb.wp[k]]} with wall "
                                 f"{nb.ww[k]} is {rel[k]:.3g} of its radius; allowed <= "
                                 f"overlap_tolerance = {tol}")

    def _pair_vectors(self):
        return self.neighbours.pair_vectors(self.state.x, self.periodic)

    def _wall_distances(self):
        return self.neighbours.wall_distances(self.state.x, self._wall_point, self._wall_normal)

    # ------------------------------------------------------------------ neighbour list
    def _fold_contact_time(self) -> None:
        self.stats.min_contact_time = min(self.stats.min_contact_time,
                                          self.neighbours.min_contact_time())

    # rebuild intervals [steps] outside which the adaptive skin grows or shrinks; a rebuild
    # costs a few steps' worth of force work, an extra listed pair apart a fifth of a touching
    # one, so a list that lasts 25-200 steps is near the cheapest for dense and dilute beds
    SKIN_GROW_BELOW = 25
    SKIN_SHRINK_ABOVE = 200

    def _adapt_skin(self, step: int) -> None:
        """With skin_max: skin x 1.25 (up to skin_max) after a list that lasted fewer than
        SKIN_GROW_BELOW steps, x 0.8 (down to the skin asked for) after one that lasted more
        than SKIN_SHRINK_ABOVE; a periodic axis caps the cut-off below half its length."""
        interval = step - self._build_step
        self._build_step = step
        rc0 = 2.0 * float(self.state.radius.max()) + self._cc.reach_max
        self.skin = adapted_skin(self.skin, self._skin0, self.skin_max, interval,
                                 self.SKIN_GROW_BELOW, self.SKIN_SHRINK_ABOVE, rc0, self.periodic,
                                 self.skin)

    def _rebuild(self) -> None:
        st = self.state
        # a NaN would otherwise sort into no cell and spread silently through the contacts
        st.check(f"at a neighbour rebuild (after step {self.stats.steps} of the previous run() call)"
                 if self._prepared else "at the start of the run")
        self._fold_contact_time()
        self._note_overlaps()
        km = self._cc.km
        self.neighbours.rebuild(st, self._next_pid, self.skin + self._cc.reach_max,
                                self.periodic, self.periodic_lo, self._wall_point,
                                self._wall_normal, km.width, tuple(km.history_names))
        st.x_build[...] = st.x
        # zero, not empty: the force loop reads it (with the slack) before the next drift
        self._disp = np.zeros(st.n)
        self.neighbours.set_slack(st.x, st.radius, st.material, self.periodic, self._cc.matpair,
                                  self._cc.pair_params[:, km.pindex("reach")])
        self._wall_travel = np.zeros(1)
        self.stats.rebuilds += 1

    def _note_overlaps(self) -> None:
        """Track the largest overlap / smaller radius of the contacts at the last force
        evaluation (stats). Read from the force buffers' lever-arm factor s (pairs: 1 -
        alpha/(r1 + r2), walls: d/r; 0 where out of reach), so a monodisperse scene costs one
        pass over a column; others gather radii only when the bound could raise the maximum."""
        nb, st = self.neighbours, self.state
        if nb is None or any(m.normal == "none" for m in self._cc.km.models):
            return              # particles without a normal law may pass through each other
        worst = self.stats.max_overlap_fraction
        s = nb.out[:, BUF_S]
        fmax, any_on = koverlap.largest_gap_fraction(s)
        if any_on:
            rmin, rmax = float(st.radius.min()), float(st.radius.max())
            bound = fmax * (1.0 + rmax / rmin)
            if rmax == rmin:
                worst = max(worst, bound)
            elif bound > worst:
                worst = max(worst, koverlap.largest_overlap_fraction(s, nb.p1, nb.p2,
                                                                      st.radius))
        # walls from the geometry, not the lever-arm factor: a centre that has crossed the
        # plane (the deepest overlaps, alpha > r) has s = 0 there and would be missed
        if nb.wp.size:
            walpha = 1.0 - self._wall_distances() / st.radius[nb.wp]
            worst = max(worst, float(walpha.max()))
        self.stats.max_overlap_fraction = worst

    # ------------------------------------------------------------------ stepping
    def run(self, steps: int, callbacks=(), progress: bool = False) -> None:
        """Advance ``steps`` velocity-Verlet steps; ``sim.writers`` and then ``callbacks`` run
        after steps (each every ``cb.every`` steps; see the module doc)."""
        if int(steps) != steps or steps < 0:
            raise ValueError(f"steps must be an integer >= 0, got {steps}")
        steps = int(steps)
        self._prepare()
        self.state.check("at the start of the run")
        if not self.integrator.dt_checked:        # a dt set after the first run is checked like the first
            self._check_dt(self.integrator.dt)
            self._check_law_dt(self.integrator.dt)
        cbs = [*self.writers, *callbacks]
        for cb in cbs:
            if hasattr(cb, "start"):
                cb.start(self)
        t0 = _time.perf_counter()
        remaining = steps
        while remaining > 0:
            chunk = remaining
            for cb in cbs:
                every = getattr(cb, "every", 1)
                chunk = min(chunk, every - self.stats.steps % every)
            self.integrator.advance(self, chunk)
            remaining -= chunk
            for cb in cbs:
                if self.stats.steps % getattr(cb, "every", 1) == 0:
                    cb(self)
            if progress:
                rate = (steps - remaining) / max(_time.perf_counter() - t0, 1e-9)
                print(f"\rstep {self.stats.steps}  t = {self.stats.time:.6g} s  "
                      f"{rate:.0f} steps/s", end="", file=sys.stderr)
        if progress:
            print(file=sys.stderr)
        for cb in cbs:
            if hasattr(cb, "finish"):
                cb.finish(self)
        self._update_stats()

    def _update_stats(self) -> None:
        self._fold_contact_time()
        self._note_overlaps()
        s = self.stats
        if s.max_overlap_fraction > OVERLAP_WARN_FRACTION and not any(
                w.startswith("contact overlaps reach") for w in s.warnings):
            msg = (f"contact overlaps reach {s.max_overlap_fraction:.3g} of the smaller radius "
                   f"(> {OVERLAP_WARN_FRACTION}): the material is too soft for its load or impact "
                   f"speed, Hertz theory no longer applies; raise E or lower the speeds")
            s.warnings.append(msg)
            warnings.warn(msg, RuntimeWarning, stacklevel=3)
        s.steps_per_contact = s.min_contact_time / self.integrator.dt
        if s.steps_per_contact < MIN_STEPS_PER_CONTACT:
            head = "dt = "
            # rounded down, so that neither reads as the limit it misses
            steps = _round_down(s.steps_per_contact)
            dt_max = _round_down(s.min_contact_time / MIN_STEPS_PER_CONTACT)
            msg = (f"{head}{self.integrator.dt:.3g} s resolves the shortest contact ({s.min_contact_time:.3g} s)"
                   f" with only {steps:.3g} steps (< {MIN_STEPS_PER_CONTACT}): the "
                   f"impacts are faster than dt was chosen for; use dt <= {dt_max:.3g} s, or "
                   "set_timestep(fraction, impact_velocity=the fastest approach speed)")
            # once per simulation: a settling bed shortens its shortest contact at every
            # check, and one line per check buries the run's output; stats.warnings keeps
            # the worst
            old = [k for k, w in enumerate(s.warnings) if w.startswith(head) and "resolves the shortest" in w]
            if old:
                s.warnings[old[0]] = msg
            else:
                s.warnings.append(msg)
                warnings.warn(msg, RuntimeWarning, stacklevel=3)

    # ------------------------------------------------------------------ analysis
    def contacts(self, touching_only: bool = True) -> dict:
        """Per-contact data (see docs/dem-api.md): i, j, pid_i, pid_j, normal, overlap,
        normal_force, tangential_force, history, history_names."""
        self._prepare()
        nb, st = self.neighbours, self.state
        ht = self._cc.km.hindex("touched")
        dx, d = self._pair_vectors()
        n = dx / np.where(d > 0, d, 1.0)[:, None]
        alpha = st.radius[nb.p1] + st.radius[nb.p2] - d
        F = nb.out[:, :3]
        dw = self._wall_distances()
        wn = self._wall_normal[nb.ww]
        walpha = st.radius[nb.wp] - dw
        WF = nb.wout[:, :3]
        i = np.concatenate([nb.p1, nb.wp]).astype(np.int64)
        j = np.concatenate([nb.p2, -1 - nb.ww.astype(np.int64)])
        normal = np.concatenate([n, wn])
        force = np.concatenate([F, WF])
        fn = np.einsum("ij,ij->i", force, normal)
        hist = np.concatenate([nb.hist, nb.whist])
        keep = hist[:, ht] != 0 if touching_only else np.ones(len(i), bool)
        pid_j = np.where(j >= 0, st.pid[np.maximum(j, 0)], j)
        return {"i": i[keep], "j": j[keep], "pid_i": st.pid[i][keep], "pid_j": pid_j[keep],
                "normal": normal[keep], "overlap": np.concatenate([alpha, walpha])[keep],
                "normal_force": fn[keep],
                "tangential_force": (force - fn[:, None] * normal)[keep],
                "history": hist[keep], "history_names": self._cc.km.history_names}

    def coordination(self) -> np.ndarray:
        """Number of touching contacts (particles and walls) of each particle (n,) int."""
        c = self.contacts()
        j = c["j"]
        return (np.bincount(c["i"], minlength=self.state.n)
                + np.bincount(j[j >= 0], minlength=self.state.n))

    def kinetic_energy(self) -> float:
        """Translational + rotational kinetic energy [J]."""
        st = self.state
        return float(0.5 * np.sum(st.mass * np.einsum("ij,ij->i", st.v, st.v))
                     + 0.5 * np.sum(st.inertia * np.einsum("ij,ij->i", st.omega, st.omega)))

    def elastic_energy(self) -> float:
        """Normal elastic energy stored in the contacts [J] (laws that define it)."""
        self._prepare()
        st, nb, mod = self.state, self.neighbours, self._cc.km.module
        e = mod.pair_energy(st.x, st.radius, st.material, nb.p1, nb.p2, self._cc.matpair,
                            self._cc.pair_params, self._cc.pair_model, nb.hist, self.periodic)
        e += mod.wall_energy(st.x, st.radius, st.material, nb.wp, nb.ww, self._wall_point,
                             self._wall_normal, self._wall_mat, self._cc.matpair,
                             self._cc.pair_params, self._cc.pair_model, nb.whist)
        return float(e)

    def potential_energy(self) -> float:
        """Gravitational potential energy -sum m g.x [J] (zero at the origin)."""
        return float(-np.sum(self.state.mass * (self.state.x @ self.gravity)))

    # ------------------------------------------------------------------ persistence
    def to_config(self) -> dict:
        return {"gravity": self.gravity.tolist(), "skin": self._skin0,
                **({"skin_max": self.skin_max} if self.skin_max is not None else {}),
                "overlap_tolerance": self.overlap_tolerance,
                "materials": [m.to_dict() for m in self.materials],
                "contacts": self.contact_table.to_config(self.materials),
                "walls": [w.to_dict() for w in self.walls],
                "periodic": [{"axis": a, "lo": float(self.periodic_lo[a]),
                              "hi": float(self.periodic_lo[a] + self.periodic[a])}
                             for a in range(3) if self.periodic[a] > 0],
                "dt": self.integrator.dt}

    def save_restart(self, path) -> None:
        """Atomic npz restart (dem.io.restart): the whole scene and state; it continues bit for bit
        after ``dem.io.restart.load_restart(path)``."""
        from dem.io.restart import save_restart
        save_restart(self, path)


