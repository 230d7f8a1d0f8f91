"""sim.integrator: velocity Verlet with the implicit linear force, over the compiled kernels.

One step (the kernels in the scene's generated module, dem/contact/compose.py ``advance``):
half kick, drift (walls move), a neighbour rebuild when the largest displacement plus the walls'
travel exceeds skin/2, contact forces, force callbacks, gather and the second half kick. The
integrator holds the time step and the clock: time = t_base + (steps - steps_base) dt, so the
time does not depend on how runs are chunked, and the stage of a step interrupted by a rebuild.
"""
from __future__ import annotations

import math
import numbers
import os

import numba

from dem.kernels import args as kargs

# particles below which runs use one thread (thread start-up dominates small scenes); results
# do not depend on the thread count
SMALL_SCENE = int(os.environ.get("DEMFOAM_SERIAL_BELOW", "2000"))


class VelocityVerlet:
    """The stepping of one Simulation (``sim.integrator``)."""

    def __init__(self):
        self.dt: float | None = None
        self.t_base, self.steps_base = 0.0, 0
        self.stage = 0                    # 1: resume a step after a rebuild (drift done)
        self.force_callbacks: list = []
        self.dt_checked = False

    def set_dt(self, value, stats) -> None:
        """Time step [s] from the current clock on (``stats``: the simulation's Stats)."""
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError(f"dt must be a number > 0 [s], got {value!r}")
        value = float(value)
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"dt must be > 0 s and finite, got {value}")
        self.dt_checked = False        # checked against the contact time at the next run
        self.t_base, self.steps_base = stats.time, stats.steps
        self.dt = value

    def set_clock(self, stats, steps: int) -> None:
        stats.steps = steps
        stats.time = self.t_base + (steps - self.steps_base) * self.dt

    # ------------------------------------------------------------------ kernel calls
    @staticmethod
    def _args(sim):
        st, nb, cc = sim.state, sim.neighbours, sim._cc
        return (kargs.Bodies(st.x, st.v, st.omega, st.force, st.torque, st.radius, st.mass, st.inertia,
                             st.material, st.liquid),
                kargs.Loads(st.implicit_beta, st.implicit_u, sim._has_implicit, st.implicit_impulse,
                            st.external_force, sim.gravity),
                kargs.Motion(sim.integrator.dt, st.x_build, sim.periodic_lo, sim.periodic, sim._disp,
                             0.5 * sim.skin, sim._wall_travel, sim._wall_speed),
                kargs.Laws(cc.matpair, cc.pair_params, cc.pair_model),
                kargs.Pairs(nb.p1, nb.p2, nb.hist, nb.out, nb.live, nb.slack, nb.ptr, nb.idx),
                kargs.Walls(nb.wp, nb.ww, sim._wall_point, sim._wall_normal, sim._wall_vel, sim._wall_mat,
                            nb.whist, nb.wout, nb.wlive, nb.wptr))

    @staticmethod
    def _loop(sim, name: str):
        """The kernel ``name`` of the scene's module, its serial twin below SMALL_SCENE
        particles (dem/contact/compose.py PARALLEL_LOOPS: same bits, no dispatch cost)."""
        mod = sim._cc.km.module
        return getattr(mod, name + "_serial" if sim.state.n < SMALL_SCENE else name)

    def gather(self, sim, do_kick: bool) -> None:
        st, nb = sim.state, sim.neighbours
        gather_kick = self._loop(sim, "gather_kick")
        gather_kick(st.force, st.torque, st.v, st.omega, st.mass, st.inertia, st.radius,
                    nb.ptr, nb.idx, nb.out, nb.wptr, nb.wout, sim.gravity,
                    st.external_force, st.implicit_beta, st.implicit_u, sim._has_implicit,
                    st.implicit_impulse, 0.5 * self.dt, do_kick)

    def initial_forces(self, sim) -> None:
        """Forces at the start positions; dt = 0, so no tangential displacement is counted."""
        st, nb, cc = sim.state, sim.neighbours, sim._cc
        pair_forces, wall_forces = self._loop(sim, "pair_forces"), self._loop(sim, "wall_forces")
        pair_forces(st.x, st.v, st.omega, st.radius, st.mass, st.material, nb.p1, nb.p2,
                    cc.matpair, cc.pair_params, cc.pair_model, nb.hist, nb.out, nb.live,
                    nb.slack, sim._disp, sim.periodic, 0.0)
        wall_forces(st.x, st.v, st.omega, st.radius, st.mass, st.material, nb.wp, nb.ww,
                    sim._wall_point, sim._wall_normal, sim._wall_vel, sim._wall_mat,
                    cc.matpair, cc.pair_params, cc.pair_model, nb.whist, nb.wout, nb.wlive,
                    0.0)
        for fcb in self.force_callbacks:
            fcb(sim)
        self.gather(sim, False)

    def advance(self, sim, nsteps: int) -> None:
        """nsteps steps of sim (rebuilding its lists when needed)."""
        if sim.state.n < SMALL_SCENE and numba.get_num_threads() > 1:
            saved = numba.get_num_threads()
            numba.set_num_threads(1)
            try:
                self._advance_steps(sim, nsteps)
            finally:
                numba.set_num_threads(saved)
        else:
            self._advance_steps(sim, nsteps)

    def _advance_steps(self, sim, nsteps: int) -> None:
        advance = self._loop(sim, "advance")
        split = bool(self.force_callbacks)
        base = sim.stats.steps
        done = 0
        while done < nsteps:
            k, code = advance(nsteps - done, self.stage, split, *self._args(sim))
            done += k
            if code == 1:
                sim._adapt_skin(base + done)
                sim._rebuild()
                self.stage = 1
            elif code == 2:
                # a force callback sees the clock of the step whose forces it adds
                self.set_clock(sim.stats, base + done + 1)
                for fcb in self.force_callbacks:
                    fcb(sim)
                self.gather(sim, True)
                done += 1
                self.stage = 0
            else:
                self.stage = 0
        self.set_clock(sim.stats, base + nsteps)
