"""A coupled case directory and its end-to-end run (what scripts/run_case.sh calls).

A case holds the ordinary OpenFOAM dictionaries (0/, constant/, system/) and one settings file,
``coupling.json``::

    {"coupling":  {CouplingSettings entries: formulation, drag, void_fraction, eps_min,
                   smoothing_length, interpolation, coupling_interval, dem_dt, bridge, nprocs,
                   end_time, frozen, progress_every},
     "particles": {"material": "glass", "diameter": 5e-5,            # [m]
                   "region": {"lo": [..], "hi": [..]},              # [m] where the bed is built
                   "packing": "cubic" | "random",
                   "spacing_over_d": 1.0,                           # cubic: lattice spacing / d
                   "solid_fraction": 0.3, "seed": 0,                # random: fill fraction
                   "n_particles": 10000},                           # optional count (particle_positions)
     "scene":     {a DEM scene without particles (dem/scene.py): gravity, materials,
                   contacts, walls, periodic},
     "settle":    {"time": 0.05},                                   # optional [s]: DEM alone, gas off
     "inlet":     {"patch": "inlet", "schedule": [[0, 0], [0.01, 0.002]],   # optional [s, m/s]
                   "interpolation": "step" | "linear", "direction": [0, 0, 1]}}  # coupler/inlet.py

Changing ``particles.diameter`` is enough to run another particle size: the lattice spacing
scales with it. ``coupling.dem_dt`` x ``coupling.coupling_interval`` must equal the fluid step;
run_case writes deltaT, endTime and the couplingProperties entries from coupling.json, so the
two sides cannot disagree.

Outputs: the fluid's time directories (and VTK/ from foamToVTK), ``dem/particles.pvd`` with a
``.vtp`` per fluid write time (same times), ``dem/restart_<time>.npz`` for restarts,
``postProcessing/pressureDrop.dat`` (the solver's) and ``coupling_summary.json`` (with the
total and the frictional pressure drop, coupler/pressure.py).
"""
from __future__ import annotations

import json
import math
import os
import re
import sys
from pathlib import Path

import numpy as np

from .coupling import (CouplingSettings, CoupledRun, check_schedule, read_case_settings, read_transport,
                       write_every_from_control)
from .foamcase import (discard_after, exact_start_time, latest_restart, prepare_mesh, read_pressure_log, run_utility,
                       set_entry, time_folder, write_schedule)
from .mesh import load_mesh


def particle_positions(spec: dict) -> tuple[np.ndarray, float]:
    """Centres (n,3) [m] and radius [m] of the bed described by ``particles``.

    cubic: the lattice points of spacing spacing_over_d x d in the region (centred in it), or
    with ``n_particles`` the lowest n of them (layer by layer from region.lo[2] up).
    random (dem.insertion.random_fill, seeded by ``seed``): ``solid_fraction`` alone fills
    the region to that fraction; ``n_particles`` alone puts n spheres in the region;
    both: n spheres at that fraction in a region whose top, lo[2] + n V_p / (phi A), is
    computed (region.hi[2] is then the highest it may reach). The fill reaches a solid
    fraction of dem.insertion.RANDOM_FILL_MAX_FRACTION (0.50)."""
    from dem import insertion
    from dem.state import check_memory

    d = float(spec["diameter"])
    if not (d > 0 and math.isfinite(d)):
        raise ValueError(f"particles.diameter = {d} must be finite and > 0 [m]")
    lo = np.asarray(spec["region"]["lo"], float)
    hi = np.asarray(spec["region"]["hi"], float)
    if lo.shape != (3,) or hi.shape != (3,) or np.any(hi - lo < d):
        raise ValueError(f"particles.region lo {lo} / hi {hi} must span at least one diameter [m]")
    n_want = spec.get("n_particles")
    if n_want is not None:
        if isinstance(n_want, bool) or int(n_want) != n_want or n_want < 1:
            raise ValueError(f"particles.n_particles = {n_want!r} must be an integer >= 1")
        n_want = int(n_want)
    v_p = math.pi * d**3 / 6
    kind = spec.get("packing", "cubic")
    if kind == "cubic":
        s = float(spec.get("spacing_over_d", 1.0)) * d
        if s < d * (1 - 1e-12):
            raise ValueError(f"particles.spacing_over_d = {s / d} must be >= 1 (no overlaps)")
        n = np.floor((hi - lo) / s + 1e-9).astype(int)
        if np.any(n < 1):
            raise ValueError("particles.region holds no lattice point")
        check_memory(n_want if n_want is not None else int(np.prod(n.astype(float))), "particles (cubic lattice)")
        axes = [lo[a] + (hi[a] - lo[a] - n[a] * s) / 2 + s * (np.arange(n[a]) + 0.5) for a in range(3)]
        g = np.meshgrid(*axes, indexing="ij")
        x = np.stack([c.ravel(order="F") for c in g], axis=1)
        if n_want is not None:
            if n_want > len(x):
                layers = -(-n_want // int(n[0] * n[1]))
                raise ValueError(f"particles.n_particles = {n_want}: the region holds only {len(x)} lattice "
                                 f"points at spacing {s:.4g} m ({n[0]} x {n[1]} per layer); raise region.hi[2] "
                                 f"to at least {lo[2] + layers * s:.6g} m")
            x = x[:n_want]
    elif kind == "random":
        phi = spec.get("solid_fraction")
        limit = insertion.RANDOM_FILL_MAX_FRACTION
        if phi is None and n_want is None:
            raise ValueError("particles: a random packing needs solid_fraction, n_particles or both")
        if phi is not None:
            phi = float(phi)
            if not 0 < phi <= limit:
                raise ValueError(f"particles.solid_fraction = {phi} must lie in (0, {limit}] for a random "
                                 "fill (the fraction it reaches)")
        if phi is not None and n_want is not None:
            area = (hi[0] - lo[0]) * (hi[1] - lo[1])
            top = lo[2] + n_want * v_p / (phi * area)
            if top > hi[2] * (1 + 1e-12):
                raise ValueError(f"particles: {n_want} particles of {d:g} m at solid fraction {phi} need the "
                                 f"region up to z = {top:.6g} m, above region.hi[2] = {hi[2]:g} m")
            if top - lo[2] < d:
                raise ValueError(f"particles: {n_want} particles at solid fraction {phi} make a region "
                                 f"{top - lo[2]:.3g} m high, less than one diameter")
            hi = np.array([hi[0], hi[1], top])
            n = n_want
        elif n_want is not None:
            n = n_want
            frac = n * v_p / float(np.prod(hi - lo))
            if frac > limit:
                raise ValueError(f"particles.n_particles = {n} in particles.region is a solid fraction "
                                 f"{frac:.3g}, above the {limit} the random fill reaches: enlarge the region "
                                 "or give solid_fraction too (the region's height then follows)")
        else:
            n = int(phi * np.prod(hi - lo) / v_p)
            if n < 1:
                raise ValueError(f"particles.solid_fraction = {phi} of the region is less than one particle")
        check_memory(n, "particles (random fill)")
        x = insertion.random_fill(lo, hi, n, 0.5 * d, seed=int(spec.get("seed", 0)))
    else:
        raise ValueError(f"particles.packing {kind!r} unknown; allowed: cubic, random")
    return x, 0.5 * d


def build_simulation(cfg: dict, x=None, radius=None):
    """The DEM simulation of the case: scene + particles (generated unless x given)."""
    from dem.scene import simulation_from_config

    scene = dict(cfg.get("scene", {}))
    scene.pop("particles", None)
    sim = simulation_from_config(scene)
    if x is None:
        x, radius = particle_positions(cfg["particles"])
    sim.add_particles(x, radius, cfg["particles"].get("material", sim.materials[0].name))
    sim.dt = float(cfg["coupling"]["dem_dt"])
    return sim


def make_bridge(kind: str, case, nprocs: int, dt: float, timeout: float = 60.0, **stub):
    from . import bridges

    if kind == "file":
        return bridges.FileBridge(case, nprocs=nprocs, dt=dt, timeout=timeout)
    if kind == "mpi":
        return bridges.MPIBridge(case, nprocs=nprocs, dt=dt, timeout=timeout)
    if kind == "stub":
        return bridges.StubBridge(expected_dt=dt, dt=dt, **stub)
    raise ValueError(f"bridge {kind!r} unknown; allowed: file, mpi, stub")


class _Writer:
    """Particles (VTK) and a DEM restart at each fluid write time."""

    def __init__(self, case, every: int):
        self.dir = Path(case) / "dem"
        self.dir.mkdir(exist_ok=True)
        self.every = every
        pvd = self.dir / "particles.pvd"
        self.frames = []
        if pvd.exists():  # a restart appends to the existing series
            self.frames = [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd.read_text())]

    def __call__(self, run: CoupledRun) -> None:
        from dem.io.vtk import write_pvd, write_vtp

        sim, t = run.sim, run.time
        st = sim.state
        order = st.sorted_by_pid()
        name = f"particles_{t:.10g}.vtp"
        drag = st.implicit_beta[:, None] * (st.implicit_u - st.v)
        write_vtp(self.dir / name, st.x[order], {
            "id": st.pid[order], "radius": st.radius[order], "velocity": st.v[order],
            "drag_force": drag[order], "fluid_force": st.external_force[order]})
        self.frames = [f for f in self.frames if f[0] < t - 1e-12] + [(t, name)]
        write_pvd(self.dir / "particles.pvd", self.frames)
        sim.save_restart(self.dir / f"restart_{t:.10g}.npz")


def setup_inlet(case, cfg: dict, s: CouplingSettings, t0: float = 0.0, out=sys.stdout):
    """The ``inlet`` block of coupling.json made what the solver applies (None without one).

    Writes constant/inletVelocityTable for the fluid step and makes the patch of 0/U (and of
    every processor*/0/U) a uniformFixedValue reading it, with its value at t = 0. On a
    restart (t0 > 0) the patch of the restart time's U is pointed at the same table with the
    value the solver wrote kept, so the restarted run follows this coupling.json, not the
    table of the run that wrote the folder."""
    from .inlet import InletSchedule, point_patch_at_table, write_table

    if cfg.get("inlet") is None:
        return None
    case = Path(case)
    sched = InletSchedule.from_config(cfg["inlet"], name=f"{case / 'coupling.json'}: inlet")
    table = write_table(case, sched, s.fluid_dt)
    procs = sorted(case.glob("processor[0-9]*"))
    for root in [case] + procs:
        if (root / "0" / "U").is_file() or root == case:
            point_patch_at_table(root / "0" / "U", sched.patch, value=sched.vector(0.0))
    if t0 > 0:
        for root in procs or [case]:
            d = time_folder(root, t0)
            if d is not None and (d / "U").is_file():
                point_patch_at_table(d / "U", sched.patch, value=None)
    T = sched.times
    print(f"[run_case] inlet {sched.patch!r}: {sched.interpolation} schedule of {len(T)} points, "
          f"U = {sched.velocity(0.0):.6g} m/s at t = 0 s, {sched.velocity(T[-1]):.6g} m/s from {T[-1]:.6g} s "
          f"({table.relative_to(case)})", file=out)
    return sched


def settle_particles(sim, cfg: dict, out=sys.stdout) -> dict | None:
    """The ``settle`` block: the DEM alone under gravity, gas off, for settle.time [s] before the
    coupled run (whose fluid clock then starts at 0). Returns what it did, or None."""
    import time as _time

    t_settle = float((cfg.get("settle") or {}).get("time", 0.0))
    if t_settle <= 0.0:
        return None
    steps = int(round(t_settle / sim.dt))
    print(f"[run_case] settling {t_settle:g} s ({steps} DEM steps of {sim.dt:g} s), gas off", file=out, flush=True)
    every = float(cfg.get("coupling", {}).get("progress_every", 10.0))
    wall0 = last = _time.perf_counter()
    done = 0
    while done < steps:
        k = min(1000, steps - done)
        sim.run(k)
        done += k
        now = _time.perf_counter()
        if every and now - last >= every and done < steps:
            print(f"[run_case] settling: {done}/{steps} steps, ETA {(steps - done) * (now - wall0) / done:.0f} s",
                  file=out, flush=True)
            last = now
    n = max(sim.state.n, 1)
    info = {"time_s": steps * sim.dt, "dem_steps": steps, "ke_per_particle_J": sim.kinetic_energy() / n,
            "bed_top_m": float(np.max(sim.state.x[:, 2] + sim.state.radius)) if sim.state.n else None}
    print(f"[run_case] settled: kinetic energy {info['ke_per_particle_J']:.3g} J per particle, bed top "
          f"z = {info['bed_top_m']:.6g} m", file=out)
    return info


def _pressure_summary(dp_total: float, weight: float) -> dict:
    """The last step's inlet-outlet difference, named: total (what the solver logs, the gas
    column's weight included) and frictional (coupler.pressure)."""
    from .pressure import frictional_pressure_drop

    dp_total = float(dp_total)
    return {"pressure_drop_total_Pa": dp_total, "gas_column_weight_Pa": float(weight),
            "pressure_drop_frictional_Pa": float(frictional_pressure_drop(dp_total, weight))}


def run_case(case, *, bridge: str | None = None, nprocs: int | None = None, end_time: float | None = None,
             restart: bool = False, timeout: float = 60.0, out=sys.stdout) -> dict:
    """Mesh, particles, the coupled run, outputs. Returns the summary (also written to
    ``coupling_summary.json``)."""
    case = Path(case).resolve()
    cfg = read_case_settings(case)
    cset = dict(cfg["coupling"])
    if bridge is not None:
        cset["bridge"] = bridge
    if nprocs is not None:
        cset["nprocs"] = int(nprocs)
    if end_time is not None:
        cset["end_time"] = float(end_time)
    s = CouplingSettings.from_dict(cset)
    if s.bridge == "stub":
        raise ValueError("run_case needs a real solver: bridge 'file' or 'mpi'")
    write_every = write_every_from_control(case, s)
    write_schedule(case, s, out=out)
    prepare_mesh(case, s.nprocs)
    check_schedule(s, case)
    t0 = 0.0
    settled = None
    cd = case / "system" / "controlDict"
    if restart and (found := latest_restart(case, out=out)) is not None:
        import dem

        t0, path = found
        sim = dem.load_restart(path)
        discard_after(case, t0, out=out)
        set_entry(cd, "startFrom", "startTime")
        set_entry(cd, "startTime", exact_start_time(case, t0))
        print(f"[run_case] restarting from t = {t0} s ({path.name})", file=out)
    else:
        if restart:
            print("[run_case] no common fluid/DEM restart time found: starting from t = 0", file=out)
        set_entry(cd, "startFrom", "startTime")
        set_entry(cd, "startTime", "0")
        sim = build_simulation(cfg)
        settled = settle_particles(sim, cfg, out=out)
    inlet = setup_inlet(case, cfg, s, t0, out=out)
    rho, mu = read_transport(case)
    mesh = load_mesh(case)
    from .pressure import case_gas_column_weight

    column = case_gas_column_weight(case)
    n_steps = int(round((s.end_time - t0) / s.fluid_dt))
    if n_steps < 1:
        raise ValueError(f"nothing to run: end_time {s.end_time} s <= start {t0} s")
    br = make_bridge(s.bridge, case, s.nprocs, s.fluid_dt, timeout)
    writer = _Writer(case, write_every)
    grav = np.asarray(cfg.get("scene", {}).get("gravity", (0, 0, -9.81)), float)
    try:
        br.start()
        if abs(br.rho - rho) > 1e-12 * rho:
            raise ValueError(f"fluid density: solver {br.rho} vs transportProperties {rho}")
        from .forces import check_formulation

        check_formulation(s.formulation, br.formulation)
        run = CoupledRun(sim, br, mesh, s, rho, mu, gravity=grav, t0=t0, out=out, on_write=writer)
        run.handshake()
        if t0 == 0.0:
            writer(run)
        run.run(n_steps, write_every=write_every)
        if write_every and round(run.time / s.fluid_dt) % write_every != 0:
            writer(run)  # end_time off the write grid: the solver writes its last state on close too
        br.close()
    except BaseException:
        br._abort()
        raise
    summary = {"case": case.name, "end_time": run.time, "nprocs": s.nprocs, "bridge": s.bridge, "coupling_steps": run.timings.steps,
               "timings_per_step_s": run.timings.per_step(), "eps_clips": run.clips,
               "clipped_volume_m3": run.clipped_volume, "last_momentum_balance": run.last_balance,
               "last_solid_volume_error": run.last_vf.conservation_error if run.last_vf else None,
               **_pressure_summary(run.fluid.get("dp", float("nan")), column["weight_Pa"])}
    if inlet is not None:
        summary["inlet"] = {"patch": inlet.patch, "interpolation": inlet.interpolation,
                            "velocity_at_end_m_per_s": inlet.velocity(run.time)}
    summary["settle"] = settled if t0 == 0.0 else "before the restart"
    print(f"[run_case] t = {run.time:.6g} s: inlet-outlet pressure difference (total) "
          f"{summary['pressure_drop_total_Pa']:.6g} Pa = gas column weight {column['weight_Pa']:.6g} Pa + "
          f"frictional {summary['pressure_drop_frictional_Pa']:.6g} Pa", file=out)
    (case / "coupling_summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def post_process(case, nprocs: int = 1, out=sys.stdout) -> dict:
    """Fluid VTK (foamToVTK, after reconstructPar for a decomposed case) at the written times,
    the pressure-drop history as a PNG, and the list of outputs."""
    case = Path(case).resolve()
    if nprocs > 1 and (case / "processor0").is_dir():
        run_utility(case, "reconstructPar", "-newTimes", timeout=600)
    run_utility(case, "foamToVTK", timeout=600)
    res = {"fluid_vtk": str(case / "VTK"), "particles_pvd": str(case / "dem" / "particles.pvd")}
    dpf = case / "postProcessing" / "pressureDrop.dat"
    if dpf.is_file():
        t_dp, dp = read_pressure_log(dpf)
        if t_dp.size:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            from .pressure import case_gas_column_weight, frictional_pressure_drop

            weight = case_gas_column_weight(case)["weight_Pa"]
            fig, ax = plt.subplots(figsize=(6, 3.6))
            ax.plot(t_dp, dp, label="total: p_in - p_out (gas column's weight included)")
            ax.plot(t_dp, frictional_pressure_drop(dp, weight),
                    label=f"frictional: total - rho_f g H ({weight:.4g} Pa)")
            ax.set_xlabel("time [s]")
            ax.set_ylabel("pressure drop [Pa]")
            ax.set_title(f"{case.name}: inlet-outlet pressure drop")
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(case / "postProcessing" / "pressureDrop.png", dpi=120)
            plt.close(fig)
            res["pressure_drop_png"] = str(case / "postProcessing" / "pressureDrop.png")
            res["final_pressure_drop_total_Pa"] = float(dp[-1])
            res["final_pressure_drop_frictional_Pa"] = float(frictional_pressure_drop(dp[-1], weight))
    print(f"[run_case] ParaView: open {res['fluid_vtk']}/*.vtm (fluid) and {res['particles_pvd']} "
          "(particles, same times)", file=out)
    return res


def _leave(rc: int) -> int:
    """The exit status, or an immediate exit with it where an MPI partner was killed (see
    coupler.bridges.mpi.partner_killed: finalizing MPI could then hang)."""
    from .bridges.mpi import partner_killed

    if partner_killed():
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)
    return rc


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="scripts/run_case.sh", description="run a coupled CFD-DEM case")
    ap.add_argument("case")
    ap.add_argument("--bridge", choices=("file", "mpi"))
    ap.add_argument("--np", type=int, dest="nprocs", help="solver ranks (decomposes the case)")
    ap.add_argument("--end-time", type=float, help="[s] overrides coupling.end_time")
    ap.add_argument("--restart", action="store_true", help="continue from the last written time")
    ap.add_argument("--timeout", type=float, default=60.0, help="[s] bridge timeout")
    ap.add_argument("--no-post", action="store_true", help="skip foamToVTK and the plots")
    a = ap.parse_args(argv)
    try:
        summary = run_case(a.case, bridge=a.bridge, nprocs=a.nprocs, end_time=a.end_time, restart=a.restart,
                           timeout=a.timeout)
    except (KeyboardInterrupt, SystemError) as exc:  # Ctrl-C, or SIGTERM while the solver runs
        from .bridges.solver import interrupt_in

        stop = interrupt_in(exc)               # a SystemError: the interrupt came inside numba
        if stop is None:
            raise
        sig = "SIGTERM" if "SIGTERM" in str(stop) else "interrupt"
        print(f"[run_case] stopped by {sig}: the solver was stopped; continue with --restart", file=sys.stderr,
              flush=True)
        return _leave(143 if sig == "SIGTERM" else 130)
    except (ValueError, RuntimeError, OSError, MemoryError) as exc:
        # a user's mistake or a failed partner: the message names the entry; the traceback only
        # helps a developer (DEMFOAM_DEBUG=1 shows it)
        if os.environ.get("DEMFOAM_DEBUG"):
            raise
        print(f"[run_case] error: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        return _leave(1)
    if not a.no_post:
        summary["post"] = post_process(a.case, summary["nprocs"])
        (Path(a.case) / "coupling_summary.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
