"""Energy budget of a DEM run by the work of each force channel (docs/agglomerates.md).

``EnergyBudget`` is a force callback (it sees each step's contact forces before the gather) and
an output callback (it writes a frame every ``every`` steps). At each step it splits every
contact's force into channels and adds the work the particles do against each channel,
D_c = -sum_steps sum_i dt (F_i^c . v_i + T_i^c . omega_i), with v_i, omega_i the full-step
velocities of the velocity-Verlet scheme (v_{k-1/2} + dt/2 F_k/m): for forces F_k held over the
two half kicks around step k that product is exactly the change of kinetic energy from
k-1/2 to k+1/2, so KE(t) + sum_c D_c(t) = KE(0) holds to round-off when contact forces are
all the forces (no gravity, no external or fluid force, fixed walls; checked at attach).

Channels (J, all relative to the start):
- ``kinetic``: translational + rotational kinetic energy now.
- ``elastic``: change of the stored normal energy ``sim.elastic_energy()`` (for ``jkr`` it is
  elastic plus surface energy relative to first touch, so a neck at rest is negative).
- ``adhesion`` (cohesive normal laws) / ``capillary`` (liquid bridges): the work against the
  conservative normal force less the change of ``elastic``: the energy lost when necks break
  (JKR: 0.935 N_c alpha_f per separation) or, for bridges, the work against the capillary force
  (bridge potential of the stretched live bridges plus the whole potential of the ruptured ones,
  which no approach gives back: a bridge forms only at contact).
- ``normal_damping``: work against the damping law's force (the normal force less its value at
  zero relative velocity, less the bridge's viscous force).
- ``viscous``: work against the liquid bridge's normal (6 pi eta R*^2 v_n / S) and tangential
  (Goldman, Cox & Brenner) lubrication forces, evaluated from the same expressions as the law
  at the velocities the kernel used.
- ``friction``: the rest of the tangential work (includes the small recoverable energy of the
  tangential springs).
``closure`` = KE(0) - KE(t) - (elastic + adhesion/capillary + damping + viscous + friction),
reported relative to KE(0).

Cost: one serial numba pass each step (``budget_step``: over the contacts within reach, with
the channel work summed in the kernel) and, only when some pair model damps (damping law not
``none``), one more force evaluation at zero velocity. A scene that does not attach the budget
pays nothing, and the engine's states are unchanged by it (it reads the buffers, never writes
them). ``EnergyBudget(reference=True)`` runs the first implementation of the pass instead
(``channel_powers`` over every listed row, the sums in Python): the same numbers bit for bit,
kept as the peer of tests/test_energy_budget.py and of the ``agglomerate-step`` benchmark.
"""
from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from dem.analysis._energy_kernel import budget_step, channel_powers

CHANNELS = ("elastic", "adhesion", "capillary", "normal_damping", "viscous", "friction")
# the work accumulators, in the order of the kernels' channel index
WORK = ("normal_conservative", "normal_damping", "viscous", "friction")


class EnergyBudget:
    """Force channel work and energy terms of ``sim`` (module doc). Attach with
    ``budget.attach(sim)`` before the first run; pass it in ``sim.run(..., callbacks=[budget])``
    to record a frame every ``every`` steps (or call ``budget.frame(sim)``)."""

    def __init__(self, every: int = 1000, path=None, reference: bool = False):
        if int(every) != every or every < 1:
            raise ValueError(f"EnergyBudget every must be an integer >= 1, got {every}")
        self.every = int(every)
        self.path = Path(path) if path is not None else None
        # reference: the first implementation's per-step pass (channel_powers and the sums in
        # Python), kept as the peer of budget_step, which gives the same numbers bit for bit
        self.reference = bool(reference)
        # channel work so far [J] (WORK order) and the half step owed to the next call [J]
        self._work = np.zeros(len(WORK))
        self._pending = np.zeros(len(WORK))
        self._last_step = None
        self.frames: list[dict] = []
        self.ke0 = None
        self.el0 = None
        self._attached = False

    # ------------------------------------------------------------------ set-up
    def attach(self, sim) -> None:
        if np.any(np.asarray(sim.gravity) != 0.0):
            raise ValueError("EnergyBudget needs gravity (0, 0, 0): the budget holds contact "
                             "forces only")
        sim._prepare()
        self._bind(sim)
        self.ke0 = sim.kinetic_energy()
        self.el0 = sim.elastic_energy()
        sim.add_force_callback(self._on_forces)
        self._attached = True
        # the initial forces of the coming run are those at the current positions: the callback
        # takes them from a fresh evaluation at the run's start
        sim._prepared = False

    def _bind(self, sim) -> None:
        """The scene's laws and history layout the per-step pass reads (sim prepared)."""
        if np.any(sim._wall_vel != 0.0):
            raise ValueError("EnergyBudget needs fixed walls (a moving wall does work)")
        km = sim._cc.km
        self._damped = any(m.damping != "none" for m in km.models)
        self._bridge = any(m.bridge != "none" for m in km.models)
        self._cohesive_name = "capillary" if self._bridge else "adhesion"
        names = km.param_names
        self._ip = {k: names.index(k) for k in ("viscosity", "bridge_min_gap",
                                                "bridge_min_gap_ratio") if k in names}
        self._ih = km.history_names.index("lb_on") if "lb_on" in km.history_names else None
        self._no_fnc = np.zeros(0)

    # ------------------------------------------------------------------ checkpoints
    def state(self) -> dict:
        """What a stopped run needs to continue the budget bit for bit: ``{"meta": JSON-able,
        "arrays": {...}}`` (the channel work, the half step owed to the next call, the step
        of the last force call, KE(0), the stored energy at the start, the frames)."""
        if not self._attached:
            raise RuntimeError("EnergyBudget: state() before attach(sim)")
        return {"meta": {"every": self.every, "last_step": self._last_step, "frames": self.frames},
                "arrays": {"work": self._work.copy(), "pending": self._pending.copy(),
                           "ke0_el0": np.array([self.ke0, self.el0])}}

    @classmethod
    def restore(cls, sim, state: dict, path=None, reference: bool = False) -> "EnergyBudget":
        """The budget of :meth:`state`, attached to ``sim`` (loaded from the restart of the same
        step, dem.io.restart): no fresh force evaluation (the force call of the saved step is
        done; the next one is the next step's)."""
        meta, arr = state["meta"], state["arrays"]
        b = cls(every=meta["every"], path=path, reference=reference)
        sim._prepare()
        b._bind(sim)
        b._work[:] = arr["work"]
        b._pending[:] = arr["pending"]
        b.ke0, b.el0 = (float(v) for v in arr["ke0_el0"])
        b._last_step = None if meta["last_step"] is None else int(meta["last_step"])
        b.frames = list(meta["frames"])
        sim.add_force_callback(b._on_forces)
        b._attached = True
        return b

    # ------------------------------------------------------------------ per step
    def _conservative_normal(self, sim):
        """Normal force of each pair and wall row at zero velocity (copies of the history):
        what a damping law adds is the actual normal force less this one."""
        st, nb, cc = sim.state, sim.neighbours, sim._cc
        mod = cc.km.module
        z = np.zeros_like(st.v)
        out = np.zeros_like(nb.out)
        mod.pair_forces(st.x, z, z, st.radius, st.mass, st.material, nb.p1, nb.p2, cc.matpair,
                        cc.pair_params, cc.pair_model, nb.hist.copy(), out, nb.live.copy(),
                        nb.slack, sim._disp, sim.periodic, 0.0)
        wout = np.zeros_like(nb.wout)
        mod.wall_forces(st.x, z, z, st.radius, st.mass, st.material, nb.wp, nb.ww,
                        sim._wall_point, sim._wall_normal, np.zeros_like(sim._wall_vel),
                        sim._wall_mat, cc.matpair, cc.pair_params, cc.pair_model,
                        nb.whist.copy(), wout, nb.wlive.copy(), 0.0)
        dx, d = sim._pair_vectors()
        e = dx / np.where(d > 0, d, 1.0)[:, None]
        return (np.einsum("ij,ij->i", out[:, :3], e),
                np.einsum("ij,ij->i", wout[:, :3], sim._wall_normal[nb.ww]))

    def _on_forces(self, sim) -> None:
        st, nb, cc = sim.state, sim.neighbours, sim._cc
        step = sim.stats.steps
        if step == self._last_step:
            return                        # the same forces again (a repeated set-up)
        initial = self._last_step is None
        self._last_step = step
        h = 0.5 * sim.integrator.dt
        if self._damped:
            fnc, wfnc = self._conservative_normal(sim)
        else:
            fnc = wfnc = self._no_fnc
        ip = self._ip
        visc = self._bridge and "viscosity" in ip
        if not self.reference:
            budget_step(
                st.x, st.v, st.omega, st.radius, st.mass, st.inertia, st.material, cc.matpair,
                nb.p1, nb.p2, sim.periodic, nb.out, nb.live, nb.hist, nb.wp, nb.ww,
                sim._wall_point, sim._wall_normal, sim._wall_mat, nb.wout, nb.wlive, nb.whist,
                -1 if self._ih is None else self._ih, cc.pair_params, ip.get("viscosity", 0),
                ip.get("bridge_min_gap", 0), ip.get("bridge_min_gap_ratio", 0), visc,
                self._damped, fnc, wfnc, h, initial, self._work, self._pending)
            return
        if not self._damped:
            fnc, wfnc = np.zeros(len(nb.p1)), np.zeros(len(nb.wp))
        if self._ih is not None:
            lb, wlb = nb.hist[:, self._ih], nb.whist[:, self._ih]
        else:
            lb, wlb = np.zeros(len(nb.p1)), np.zeros(len(nb.wp))
        mp = cc.matpair[st.material[nb.p1], st.material[nb.p2]]
        wmp = cc.matpair[st.material[nb.wp], sim._wall_mat[nb.ww]]
        pa, pb = channel_powers(
            st.x, st.v, st.omega, st.radius, st.mass, st.inertia, nb.p1, nb.p2, sim.periodic,
            nb.out, nb.live, lb, mp, nb.wp, nb.ww, sim._wall_point, sim._wall_normal, nb.wout,
            nb.wlive, wlb, wmp, cc.pair_params, ip.get("viscosity", 0),
            ip.get("bridge_min_gap", 0), ip.get("bridge_min_gap_ratio", 0), visc,
            self._damped, fnc, wfnc, h, initial)
        for c in range(len(WORK)):
            first = -h * float(pb[c])
            if initial:
                # full-step velocities: only the half step after this one
                self._pending[c] = first
            else:
                # v is v_{k-1/2}: the half step to k now, the one after k at the next call
                self._work[c] += self._pending[c] + first
                self._pending[c] = -2.0 * h * float(pa[c]) - first

    @property
    def work(self) -> dict:
        """Work against each force channel so far [J] (WORK names)."""
        return {name: float(self._work[c]) for c, name in enumerate(WORK)}

    # ------------------------------------------------------------------ frames
    def terms(self, sim) -> dict:
        """The energy terms now [J] (module doc), with ``closure`` relative to KE(0)."""
        st = sim.state
        ke_t = float(0.5 * np.sum(st.mass * np.einsum("ij,ij->i", st.v, st.v)))
        ke_r = float(0.5 * np.sum(st.inertia * np.einsum("ij,ij->i", st.omega, st.omega)))
        d_el = sim.elastic_energy() - self.el0
        work = self.work
        t = {"time": float(sim.stats.time), "step": int(sim.stats.steps),
             "kinetic_translational": ke_t, "kinetic_rotational": ke_r,
             "kinetic": ke_t + ke_r, "elastic": d_el,
             "adhesion": 0.0, "capillary": 0.0,
             "normal_damping": work["normal_damping"], "viscous": work["viscous"],
             "friction": work["friction"]}
        t[self._cohesive_name] = work["normal_conservative"] - d_el
        spent = sum(t[c] for c in CHANNELS)
        t["initial_kinetic"] = self.ke0
        t["closure"] = (self.ke0 - t["kinetic"] - spent) / self.ke0 if self.ke0 > 0 else 0.0
        return t

    def frame(self, sim) -> dict:
        t = self.terms(sim)
        self.frames.append(t)
        if self.path is not None:
            write_json_atomic(self.path, {"frames": self.frames})
        return t

    def start(self, sim) -> None:
        if not self._attached:
            raise RuntimeError("EnergyBudget: call attach(sim) before the run")
        if not self.frames:
            self.frame(sim)

    def __call__(self, sim) -> None:
        self.frame(sim)


def write_json_atomic(path, obj) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(obj, f, indent=1)
    os.replace(tmp, path)
