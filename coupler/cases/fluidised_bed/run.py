"""The fluidised-bed run end to end: case, packing, coupled protocol, post-processing.

``python -m coupler.cases.fluidised_bed.run [--full|--quick] [--out DIR] [--bridge file|mpi] ...``
(what scripts/run_fluidised_bed.sh calls). :func:`run_bed` is the same as a function, for the
verification cases.

Order: copy the template and mesh it; fill and settle the bed with no gas (DEM only) and
measure it; take U_mf,ref = the Di Felice prediction at the measured bulk void fraction and
write the velocity steps into the inlet of 0/U; run the coupled loop (coupler.coupling) for
the whole protocol, recording dP at every fluid step, bed height and cell void fraction every
``protocol.sample_interval``, particles (VTK) at the fluid's write times; then the per-step
table, U_mf, plateau, slopes, bubbles, plots and the ParaView picture.

At each fluid write time the run also writes a checkpoint (checkpoint.py); ``--resume``
continues a stopped run from its latest one, with the numbers of an uninterrupted run.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import analysis, checkpoint, cohesion, packing, post
from coupler.pressure import column_weight, frictional_pressure_drop
from dem.io.atomic import write_npz
from . import theory as th
from .case import TEMPLATE, prepare_case
from .cohesive_records import CohesiveRecorder
from .records import ParticleSeries
from .schedule import Schedule, write_inlet_table
from .settings import _merge, load_settings

ROOT = Path(__file__).resolve().parents[3]


def _set_threads(n: int):
    """numba threads for the run (0 = leave numba's default); returns the previous count."""
    import numba

    before = numba.get_num_threads()
    if n:
        numba.set_num_threads(min(int(n), numba.config.NUMBA_NUM_THREADS))
    return before


def make_schedule(settings, u_ref: float) -> Schedule:
    proto = settings.raw["protocol"]
    up, down = cohesion.protocol_factors(settings, u_ref)   # the dry protocol without a cohesion hold
    return Schedule(up, down, u_ref, proto["hold_fixed"], proto["hold_fluid"], proto["ramp"])


def run_bed(settings, out_dir, bridge: str | None = None, log=print, render: bool = True,
            timeout: float = 60.0, analyse: bool = True, packing_from=None, resume: bool = False,
            stop_after: int | None = None) -> dict:
    """Run one variant into out_dir (replaced if it exists); returns the result dict with
    rows, metrics, reference, packing, cost, series (t, dP) and the output paths.
    packing_from: a ``packing.npz`` of an earlier run with the same settings: the bed starts
    from it (no fill) and settles a further ``packing.settle_time``. Every run writes its
    settled bed to ``out_dir/packing.npz`` for such reuse, and its raw records to
    ``out_dir/records.npz`` (also at every particle write) and ``out_dir/run.json``
    (with the merged settings, so --post-only can redo the analysis).
    With analyse=False only packing, cost and series come back (no per-step analysis, which
    needs at least two velocities on each side of U_mf).

    At every fluid write time the run also writes a checkpoint (checkpoint.py). resume=True
    continues the stopped run in out_dir from its latest one instead of starting anew: the
    settings must equal run.json's (ValueError naming the entry that differs), packing_from is
    then not used; the numbers are those of an uninterrupted run, bit for bit. A run that is
    already complete is only analysed again. stop_after: stop (as a SIGTERM would, with
    KeyboardInterrupt) after coupling step k and its checkpoint, for the tests."""
    from coupler.run_case import make_bridge
    from coupler.coupling import CoupledRun, CouplingSettings, Timings, check_schedule
    from coupler.foamcase import exact_start_time, run_utility, set_entry, write_schedule
    from coupler.mesh import CartesianMesh

    out = Path(out_dir)
    case_dir = out / "case"
    cpl = settings.raw["coupling"]
    bridge = bridge or cpl["bridge"]
    loop = None
    if resume:
        meta = checkpoint.check_resumable(out, settings)
        if meta.get("complete"):
            log(f"[fluidised-bed] {out}: the run is already complete; analysing its records again")
            return _finished_run(out, meta, settings, analyse, render, log)
        t0, sim, loop = checkpoint.find(out, log=log)
        if packing_from is not None:
            log(f"[fluidised-bed] --packing {packing_from} not used: the resumed run has its packing")
        pack, u_ref = meta["packing"], meta["u_ref"]
        resumed = list(meta.get("resumed_from", [])) + [t0]
    else:
        start_sim = packing.load_packing(packing_from, settings) if packing_from is not None else None
        if out.exists():
            shutil.rmtree(out)
        prepare_case(case_dir, settings.column, settings.cells)
        run_utility(case_dir, "blockMesh")
        resumed = []
    threads_before = _set_threads(int(settings.raw["dem"].get("threads", 0)))
    wall0 = time.perf_counter()
    try:
        dt_run = packing.dem_timestep(settings)
        if loop is None:
            # --- the packing: random fill, settle with no gas, measure
            E_pack = packing.packing_modulus(settings) if start_sim is None else settings.raw["stiffness"]["E_run"]
            # the fall of a fresh fill is stepped finer than the run (faster impacts)
            sim = start_sim if start_sim is not None else packing.build_simulation(
                settings, E=E_pack, dt=packing.settle_timestep(settings, E_pack), stage="pack")
        log(f"[fluidised-bed] {settings.variant}: {settings.n_particles} particles, column "
            f"{' x '.join(f'{v * 1e3:g}' for v in settings.column)} mm, cells {settings.cells}, "
            f"E_run = {settings.raw['stiffness']['E_run']:g} Pa, dt = {dt_run:.4g} s"
            + (f" (settling: {sim.dt:.4g} s)" if sim.dt != dt_run else ""))
        if loop is None:
            settle_info = packing.settle(sim, settings)
            settle_clock = float(sim.stats.time)
            # a cohesive bed is always carried over: that is where its adhesion is switched on
            law_pack, law_run = packing.packing_contact_law(settings), packing.run_contact_law(settings)
            if (E_pack != settings.raw["stiffness"]["E_run"] or sim.dt != dt_run or cohesion.is_cohesive(settings)
                    or law_pack != law_run):
                sim = packing.restiffen(sim, settings)
                log(f"[fluidised-bed] packed at E = {E_pack:g} Pa, dt = {settle_info['dt']:.4g} s"
                    + (f", law {law_pack}" if law_pack != law_run else "")
                    + f"; carried over to E_run and dt = {sim.dt:.4g} s" + (f", law {law_run}" if law_pack != law_run else ""))
            pack = packing.measure_packing(sim, settings).as_dict()
            pack.update({"settle_" + k: v for k, v in settle_info.items()})
            pack["settle_total_time"] = settle_clock
            pack["E_pack"] = float(E_pack)
            pack["started_from"] = str(packing_from) if packing_from is not None else "random fill"
            packing.save_packing(sim, out / "packing.npz")
            wall_pack = time.perf_counter() - wall0
            log(f"[fluidised-bed] settled in {settle_info['time']:.4f} s simulated ({wall_pack:.1f} s wall): "
                f"eps core {pack['eps_core']:.3f}, bulk {pack['eps_bulk']:.3f}, coordination "
                f"{pack['coordination_all']:.2f} (core {pack['coordination_core']:.2f}), height {pack['height'] * 1e3:.3f} mm")
            props = settings.props
            u_ref = th.u_mf_di_felice(pack["eps_bulk"], props, cpl["formulation"])
        else:
            lm = loop["meta"]
            wall_pack = lm["wall_packing_s"]
            wall0 -= lm["wall_s"]           # the cost counts the wall time of the earlier parts
            log(f"[fluidised-bed] resuming {out} from its checkpoint at t = {t0:.10g} s (coupling step {lm['k']})")

        # --- the protocol and the coupled run
        props = settings.props
        sched = make_schedule(settings, u_ref)
        # written now so a run still going (or stopped) can be compared; "complete" at the end
        _write_json(out / "run.json", {"variant": settings.variant, "settings": settings.raw,
                                       "u_ref": u_ref, "packing": pack, "complete": False,
                                       **({"resumed_from": resumed} if resumed else {})})
        cs = CouplingSettings(formulation=cpl["formulation"], drag=cpl["drag"],
                              void_fraction=cpl["void_fraction"], interpolation=cpl["interpolation"],
                              coupling_interval=int(cpl["coupling_interval"]), dem_dt=sim.dt,
                              bridge=bridge, end_time=sched.t_end, progress_every=0.0)
        write_schedule(case_dir, cs)
        dt_f = cs.fluid_dt
        write_inlet_table(case_dir, sched, dt_f)
        n_steps = int(np.ceil(sched.t_end / dt_f - 1e-9))
        sample_every = max(1, int(round(settings.raw["protocol"]["sample_interval"] / dt_f)))
        write_every = max(1, int(round(settings.raw["output"]["vtk_interval"] / dt_f)))
        cd = case_dir / "system" / "controlDict"
        set_entry(cd, "writeControl", "timeStep")
        set_entry(cd, "writeInterval", str(write_every))
        set_entry(cd, "endTime", repr(n_steps * dt_f))
        # time folders named to 12 digits: a checkpoint's DEM restart (named to 10) pairs with
        # its folder (coupler.foamcase matches names to 1e-9); the names change no number
        set_entry(cd, "timePrecision", "12")
        # ... and values written as text (the inlet's uniform U) to 17 digits, so that a resumed
        # solver's first fields (its divTau uses the inlet's value) are the uninterrupted run's
        set_entry(cd, "writePrecision", "17")
        if loop is not None:
            # the solver's own clock of the checkpoint, so the inlet's table is read at the same times
            set_entry(cd, "startFrom", "startTime")
            set_entry(cd, "startTime", exact_start_time(case_dir, t0))
        check_schedule(cs, case_dir)
        mesh = CartesianMesh((0.0, 0.0, 0.0), settings.column, settings.cells)
        coh = settings.raw.get("cohesion")
        # a cohesion block (any K) adds the cluster fields to each particle write and the
        # per-step clusters and fluid fields (cohesive_records.py); the dry run has neither
        series = ParticleSeries(case_dir / "particles", every=1, t0=0.0,
                                clusters=coh["criterion"] if coh else None)
        recorder = CohesiveRecorder(settings, sched, dt_f, sample_every, out) if coh else None
        hydro = column_weight(props.rho_f, props.g, settings.column[2])  # the gas column's weight [Pa]
        timings = Timings()
        if loop is None:
            k0 = 0
            t_dp, dp, rec_t, rec_h, rec_eps = [], [], [], [], []
            rec_wall = []   # (side walls, floor) vertical force on the particles [N] per sample
            t_wall = []     # wall clock [s] after each coupling step, from the first (the cost's shape)
            steps0, rebuilds0 = sim.stats.steps, sim.stats.rebuilds
            clips, clipped = 0, 0.0
            wall_c0 = time.perf_counter()
        else:
            lm, la = loop["meta"], loop["arrays"]
            k0 = int(lm["k"])
            t_dp, dp, rec_t, rec_h, rec_eps, rec_wall = _records_until(out, k0, k0 // sample_every, dt_f)
            t_wall = [float(v) for v in la["t_wall"]]
            steps0, rebuilds0 = int(lm["steps0"]), int(lm["rebuilds0"])
            clips, clipped = int(lm["clips"]), float(lm["clipped_volume"])
            for name, v in lm["timings"].items():
                setattr(timings, name, v)
            series.entries = [(float(t), str(f)) for t, f in lm["series"]]
            if recorder is not None:
                recorder.restore(lm["recorder"], la)
            wall_c0 = time.perf_counter() - lm["wall_coupled_s"]

        def save_checkpoint(k, run):
            meta = {"k": k, "steps0": int(steps0), "rebuilds0": int(rebuilds0), "clips": int(run.clips),
                    "clipped_volume": float(run.clipped_volume), "timings": asdict(run.timings),
                    "series": [list(e) for e in series.entries], "wall_packing_s": wall_pack,
                    "wall_s": time.perf_counter() - wall0, "wall_coupled_s": time.perf_counter() - wall_c0}
            arrays = {"t_wall": np.asarray(t_wall, float)}
            if recorder is not None:
                meta["recorder"], rec_arrays = recorder.state()
                arrays.update(rec_arrays)
            checkpoint.write(case_dir, k * dt_f, sim, {"meta": meta, "arrays": arrays})

        run = None
        if k0 < n_steps:
            br = make_bridge(bridge, case_dir, 1, dt_f, timeout)
            try:
                br.start()
                if abs(br.rho - props.rho_f) > 1e-9 * props.rho_f:
                    raise ValueError(f"gas density: solver {br.rho} vs bed.json {props.rho_f} kg/m^3")
                run = CoupledRun(sim, br, mesh, cs, props.rho_f, props.mu, gravity=(0.0, 0.0, -props.g),
                                 t0=k0 * dt_f)
                run.handshake()
                if loop is not None:
                    # the counters go on from the checkpoint (a restart's handshake is no step of the run)
                    run.timings, run.clips, run.clipped_volume = timings, clips, clipped
                else:
                    series.write_at(sim, 0.0)
                last_log = seg0 = time.perf_counter()
                for k in range(k0 + 1, n_steps + 1):
                    fluid = run.advance()
                    t_wall.append(time.perf_counter() - wall_c0)
                    t = k * dt_f
                    t_dp.append(t)
                    dp.append(float(fluid["dp"]))
                    if k % sample_every == 0:
                        x = np.asarray(sim.state.x)
                        rec_t.append(t)
                        rec_h.append(2.0 * float(np.mean(x[:, 2] - settings.floor)))
                        rec_eps.append(np.array(run.last_vf.eps, dtype=float))
                        rec_wall.append(analysis.wall_vertical_forces(sim.contacts()))
                    if recorder is not None:
                        recorder.after_step(k, t, sim, fluid, run.last_vf.eps)
                    if k % write_every == 0 or k == n_steps:
                        # the last step, off the write grid, has no particle frame; the solver
                        # writes its state when it closes, so the end is a checkpoint too
                        if k % write_every == 0:
                            series.write_at(sim, t)
                        _save_records(out, t_dp, dp, rec_t, rec_h, rec_eps, hydro, rec_wall)
                        save_checkpoint(k, run)
                    now = time.perf_counter()
                    if now - last_log > 15.0 or k == n_steps:
                        rate = (k - k0) / max(now - seg0, 1e-9)
                        log(f"[fluidised-bed] t = {t:.4f} / {sched.t_end:.4f} s  U = {sched.velocity(t) * 1e3:.3f} mm/s  "
                            f"dP = {dp[-1]:.3f} Pa  {rate:.1f} steps/s  ETA {(n_steps - k) / rate:.0f} s")
                        last_log = now
                    if stop_after is not None and k >= stop_after:
                        raise KeyboardInterrupt(f"stop_after = {stop_after}")
                br.close()
            except BaseException:
                abort = getattr(br, "_abort", None)
                if abort is not None:
                    abort()
                raise
            clips, clipped, timings = run.clips, run.clipped_volume, run.timings
        wall_c = time.perf_counter() - wall_c0
        dem_steps = sim.stats.steps - steps0
        rebuilds = sim.stats.rebuilds - rebuilds0
    finally:
        _set_threads(threads_before)

    # --- the raw records first, so a failing analysis loses no run (--post-only redoes it)
    cost = {"wall_s": time.perf_counter() - wall0, "wall_packing_s": wall_pack, "wall_coupled_s": wall_c,
            "sim_time_s": sched.t_end, "wall_per_sim_s": wall_c / sched.t_end, "dem_steps": int(dem_steps),
            "rebuilds": int(rebuilds),
            "coupling_steps": int(n_steps), "particle_steps_per_s": settings.n_particles * dem_steps / wall_c,
            "timings_per_coupling_step_s": timings.per_step(), "bridge": bridge,
            "eps_clips": int(clips)}
    if resumed:
        cost["resumed_from_s"] = resumed
    _save_records(out, t_dp, dp, rec_t, rec_h, rec_eps, hydro, rec_wall)
    _write_json(out / "run.json", {"variant": settings.variant, "settings": settings.raw,
                                   "u_ref": u_ref, "packing": pack, "cost": cost, "complete": True,
                                   **({"resumed_from": resumed} if resumed else {})})
    t_dp = np.asarray(t_dp)
    dp = frictional_pressure_drop(dp, hydro)
    if not analyse:
        return {"packing": pack, "cost": cost, "series": {"t": t_dp, "dP": dp, "wall": np.asarray(t_wall)},
                "case_dir": str(case_dir), "schedule": sched}
    return analyse_run(out, settings, sched, pack, cost, t_dp, dp, rec_t, rec_h, np.asarray(rec_eps),
                       render=render, log=log, rec_wall=np.asarray(rec_wall, float).reshape(-1, 2))


def _records_until(out, n_dp: int, n_rec: int, dt_f: float):
    """The record lists of records.npz cut at coupling step n_dp (n_rec samples): what the
    run had recorded at that checkpoint (records.npz, written before it, may reach further)."""
    with np.load(Path(out) / "records.npz") as z:
        t_dp, dp = z["t_dp"], z["dp"]
        rec_t, rec_h, rec_eps, rec_wall = z["rec_t"], z["rec_h"], z["rec_eps"], z["rec_wall"]
        if len(t_dp) < n_dp or len(rec_t) < n_rec or (n_dp and abs(t_dp[n_dp - 1] - n_dp * dt_f) > 1e-9 * n_dp * dt_f):
            raise ValueError(f"{out}/records.npz holds {len(t_dp)} steps and {len(rec_t)} samples, short of "
                             f"the checkpoint's {n_dp} and {n_rec}: start the run again without --resume")
        return ([float(v) for v in t_dp[:n_dp]], [float(v) for v in dp[:n_dp]],
                [float(v) for v in rec_t[:n_rec]], [float(v) for v in rec_h[:n_rec]],
                [np.array(v, dtype=float) for v in rec_eps[:n_rec]],
                [tuple(float(a) for a in v) for v in rec_wall[:n_rec]])


def _finished_run(out, meta, settings, analyse, render, log) -> dict:
    """A complete run's result from its records (resume of a run that needs no more steps)."""
    if analyse:
        return post_only(out, render=render, log=log)
    with np.load(Path(out) / "records.npz") as z:
        t_dp, dp = z["t_dp"], frictional_pressure_drop(z["dp"], float(z["hydro"]))
    return {"packing": meta["packing"], "cost": meta["cost"], "series": {"t": t_dp, "dP": dp},
            "case_dir": str(Path(out) / "case"), "schedule": make_schedule(settings, meta["u_ref"])}


def _write_json(path, obj) -> None:
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1, default=float))
    tmp.replace(path)


def _save_records(out, t_dp, dp, rec_t, rec_h, rec_eps, hydro, rec_wall) -> None:
    """out/records.npz, atomically: t_dp [s], dp [Pa] (as the solver reports it, hydrostatic
    head included), rec_t [s], rec_h [m], rec_eps (samples x cells), hydro [Pa], rec_wall
    (samples x 2: the side walls' and the floor's vertical force on the particles [N])."""
    write_npz(Path(out) / "records.npz",
              {"t_dp": np.asarray(t_dp, float), "dp": np.asarray(dp, float), "rec_t": np.asarray(rec_t, float),
               "rec_h": np.asarray(rec_h, float), "rec_eps": np.asarray(rec_eps, float), "hydro": float(hydro),
               "rec_wall": np.asarray(rec_wall, float).reshape(-1, 2)})


def analyse_run(out, settings, sched, pack, cost, t_dp, dp, rec_t, rec_h, rec_eps, render=True, log=print,
                rec_wall=None) -> dict:
    """The per-step table, U_mf, plateau, slopes, bubbles, plots and the ParaView picture of a
    finished run in `out` (dp here without the hydrostatic head)."""
    out = Path(out)
    case_dir = out / "case"
    result = post.evaluate(t_dp, dp, rec_t, rec_h, rec_eps, sched, settings, pack, rec_wall=rec_wall)
    result["cost"] = cost
    result["series"] = {"t": t_dp, "dP": dp}
    paths = post.write_outputs(result, out / "post", t_dp, dp, rec_t, rec_eps, sched, settings)
    np.savetxt(out / "post" / "pressure_drop_series.csv", np.column_stack((t_dp, dp)), delimiter=",",
               header="t_s,dP_frictional_Pa", comments="", fmt="%.17g")
    summary = json.loads(paths["summary"].read_text())
    summary["cost"] = cost
    summary["settings"] = settings.raw
    paths["summary"].write_text(json.dumps(summary, indent=1, default=float))
    if render:
        # the bubbling bed at the end of the top velocity's hold (on the way up)
        top = max(sched.steps, key=lambda s: s.U)
        png = render_paraview(case_dir, out / "post" / "paraview.png", log=log, u_mf=sched.u_ref,
                              before=top.t_end)
        if png is not None:
            paths["paraview"] = png
            paths["paraview_summary"] = png.with_suffix(".json")
    result["paths"] = {k: str(v) for k, v in paths.items()}
    result["case_dir"] = str(case_dir)
    return result


def post_only(out, render=True, log=print) -> dict:
    """Redo the analysis of the finished run in `out` from its run.json and records.npz."""
    out = Path(out)
    meta = json.loads((out / "run.json").read_text())
    if not meta.get("complete"):
        raise ValueError(f"{out}/run.json: the run did not finish (records end at its last checkpoint)")
    # the recorded settings are the merged ones: merged again over the template they come back
    settings = load_settings(meta["variant"], overrides=meta["settings"])
    sched = make_schedule(settings, meta["u_ref"])
    with np.load(out / "records.npz") as z:
        t_dp, dp, rec_t, rec_h, rec_eps, hydro = (z[k] for k in ("t_dp", "dp", "rec_t", "rec_h", "rec_eps", "hydro"))
        rec_wall = z["rec_wall"] if "rec_wall" in z.files else None     # runs before the wall record
    return analyse_run(out, settings, sched, meta["packing"], meta["cost"], t_dp, frictional_pressure_drop(dp, float(hydro)),
                       list(rec_t), list(rec_h), rec_eps, render=render, log=log, rec_wall=rec_wall)


def run_xvfb(cmd, timeout: float, attempts: int = 3, **kw):
    """Run a pvpython command under xvfb-run, again (up to `attempts`) when the X server was
    not there for it: xvfb-run -a can hand two simultaneous callers the same display, and
    VTK then aborts while creating its window, before any work."""
    for _ in range(attempts):
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, **kw)
        lost_x = "bad X server connection" in proc.stdout + proc.stderr or "CreateAWindow" in proc.stdout + proc.stderr
        if proc.returncode == 0 or not lost_x:
            return proc
        time.sleep(1.0)
    return proc


def render_paraview(case_dir, png, log=print, u_mf=None, before=None):
    """Run render_paraview.py with pvpython under xvfb-run: the picture `png` at the latest
    time both particles and gas hold (not after `before` [s] if given), U labelled in U_mf
    [m/s] if given; its summary (time, counts, ranges) is the JSON file beside it. None when
    ParaView is missing or the render failed."""
    if not (shutil.which("pvpython") and shutil.which("xvfb-run")):
        log("[fluidised-bed] pvpython/xvfb-run not found: skipping the ParaView picture "
            "(apt-get install paraview python3-paraview xvfb fonts-dejavu-core)")
        return None
    case_dir = Path(case_dir)
    # the project's script, not the run's copy: --post-only of an older run draws it anew
    cmd = ["xvfb-run", "-a", "pvpython", str(TEMPLATE / "render_paraview.py"), "--case",
           str(case_dir / "case.foam"), "--particles", str(case_dir / "particles" / "particles.pvd"),
           "--out", str(png)]
    if u_mf is not None:
        cmd += ["--u-mf", repr(float(u_mf))]
    if before is not None:
        cmd += ["--before", repr(float(before))]
    proc = run_xvfb(cmd, timeout=600)
    summary = Path(png).with_suffix(".json")
    # the result travels by the JSON file: pvpython's stdout is lost when not a terminal
    if proc.returncode != 0 or not summary.exists():
        log(f"[fluidised-bed] ParaView render failed ({proc.returncode}):\n{proc.stdout[-1500:]}{proc.stderr[-1500:]}")
        return None
    info = json.loads(summary.read_text())
    u = f", U = {info['u_over_u_mf']:.3g} U_mf" if info.get("u_over_u_mf") else ""
    log(f"[fluidised-bed] ParaView picture at t = {info['time']:.4g} s{u}: {info['n_particles']} particles, "
        f"{info['n_cells']} cells, {info['image_size'][0]} x {info['image_size'][1]} px")
    return Path(png)


def _read_override(text: str) -> dict:
    """--override's argument: JSON text, or @path to a JSON file; must be an object."""
    src = text
    if text.startswith("@"):
        src = Path(text[1:]).read_text()
    try:
        value = json.loads(src)
    except json.JSONDecodeError as exc:
        raise SystemExit(f"--override: not valid JSON ({exc}): {text[:200]!r}")
    if not isinstance(value, dict):
        raise SystemExit(f"--override: must be a JSON object of bed.json entries, got {type(value).__name__}")
    return value


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/run_fluidised_bed.sh",
                                 description="the fluidised bed from fixed bed to bubbling")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--full", action="store_true", help="the 100,000-particle case (hours)")
    g.add_argument("--quick", action="store_true", help="the test-suite variant (about a minute)")
    ap.add_argument("--out", help="output directory (default results/fluidisedBed-<variant>)")
    ap.add_argument("--bridge", choices=("file", "mpi"), help="default: bed.json coupling.bridge")
    ap.add_argument("--formulation", choices=("PGF", "FDB"), help="default: bed.json (PGF)")
    ap.add_argument("--E-run", type=float, dest="E_run", help="Young's modulus of the run [Pa]")
    ap.add_argument("--E-pack", type=float, dest="E_pack",
                    help="Young's modulus the bed is packed at [Pa] (default E_run), then carried over")
    ap.add_argument("--no-render", action="store_true", help="skip the ParaView picture")
    ap.add_argument("--packing", help="start from the packing.npz of an earlier run with the same "
                                      "settings (settles a further packing.settle_time)")
    ap.add_argument("--override", action="append", default=[], metavar="JSON",
                    help="entries merged over the variant, as JSON text or @file.json, e.g. "
                         "'{\"protocol\": {\"hold_fluid\": 0.02}}' (repeatable)")
    ap.add_argument("--post-only", metavar="DIR",
                    help="redo the analysis, plots and picture of the finished run in DIR")
    ap.add_argument("--resume", action="store_true",
                    help="continue the stopped run in --out (default results/fluidisedBed-<variant>) from its "
                         "last checkpoint (a fluid write time), with the options of its first start; "
                         "a complete run is only analysed again")
    a = ap.parse_args(argv)
    if a.resume and a.post_only:
        ap.error("--resume and --post-only exclude each other")
    variant = "full" if a.full else "quick" if a.quick else "small"
    overrides = {}
    if a.formulation:
        overrides["coupling"] = {"formulation": a.formulation}
    if a.E_run:
        overrides["stiffness"] = {"E_run": a.E_run}
    if a.E_pack:
        overrides = _merge(overrides, {"stiffness": {"E_pack": a.E_pack}})
    for text in a.override:
        overrides = _merge(overrides, _read_override(text))
    settings = load_settings(variant, overrides=overrides)
    out = Path(a.out) if a.out else ROOT / "results" / f"fluidisedBed-{variant}"
    if a.post_only:
        res = post_only(a.post_only, render=not a.no_render)
        out = Path(a.post_only)
    else:
        try:
            res = run_bed(settings, out, bridge=a.bridge, render=not a.no_render, packing_from=a.packing,
                          resume=a.resume)
        except (KeyboardInterrupt, SystemError) as exc:  # Ctrl-C, or SIGTERM while the solver runs
            from coupler.bridges.solver import interrupt_in
            from coupler.run_case import _leave

            stop = interrupt_in(exc)           # a SystemError: the interrupt came inside numba
            if stop is None:
                raise
            sig = "SIGTERM" if "SIGTERM" in str(stop) else "interrupt"
            print(f"[fluidised-bed] stopped by {sig}: continue from the last checkpoint with the same "
                  f"options and --resume (--out {out})", file=sys.stderr, flush=True)
            return _leave(143 if sig == "SIGTERM" else 130)
        except ValueError as exc:
            if not a.resume or os.environ.get("DEMFOAM_DEBUG"):
                raise
            print(f"[fluidised-bed] error: {exc}", file=sys.stderr, flush=True)
            return 1
    print()
    print(post.summary_text(res, res["cost"]))
    print(f"\noutputs in {out}:")
    for name, path in sorted(res["paths"].items()):
        print(f"  {name:18s} {path}")
    print(f"  {'case':18s} {res['case_dir']}  (ParaView: case.foam + particles/particles.pvd)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
