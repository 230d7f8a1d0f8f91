"""Benchmark ``fluidised-bed-cost``: what the headline bed costs per simulated second, and what
the whole bed.json protocol would take.

The bed is the ``full`` variant of foam_cases/fluidisedBed/bed.json (100,000 spheres of 50 um,
10 x 10 x 50 cells, its contact law, stiffness, time step and threads). Its packing (random
fill and settling, as a run makes it) is made once and cached under
build/bench-cache/; each timed run starts from it (``packing_from``, a further
``SETTLE_EXTRA`` s of settling). The protocol is two velocity steps, 0.5 U_mf (the fixed bed)
and 4 U_mf (bubbling), with the holds below; the wall clock after every coupling step gives

* the fixed bed's cost: wall seconds per simulated second over the last half of the fixed hold;
* the bubbling bed's cost: the same over the last half of the 4 U_mf hold (the bed has
  lifted and bubbles by then; ``bubbling_check`` reports the bed's expansion);

for the file and the MPI bridge, and (the peer, same run) for the file bridge with the fixed
skin (``dem.skin_max_fraction`` null). The projection of the whole protocol of the ``full``
variant (its factors, holds and ramps) charges every step below U_mf at the fixed-bed cost and
every step at or above U_mf, and every ramp, at the bubbling cost (the 8 U_mf steps cost more,
the 1-1.5 U_mf steps less: the figure is a projection, not a measurement).

``--quick``: the ``quick`` variant (2,250 particles, 2 x 2 x 30 cells), short holds: a smoke
run of the same code path.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from coupler.cases.fluidised_bed import packing
from coupler.cases.fluidised_bed.settings import load_settings

ROOT = Path(__file__).resolve().parents[3]
CACHE = ROOT / "build" / "bench-cache"
SETTLE_EXTRA = 1e-4          # [s] settling after loading the cached packing (must be > 0)
MAX_EXTRA_SETTLE = 0.1       # [s] cap of the settling until at rest
#: (fixed hold, ramp, bubbling hold) [s] of the timed protocol, full and quick
HOLDS = {"full": (0.003, 0.001, 0.008), "quick": (0.003, 0.001, 0.008)}


def _packing_file(settings) -> Path:
    """The cached packing of these settings (keyed by everything that shapes the bed)."""
    raw = settings.raw
    key = json.dumps({k: raw[k] for k in ("particles", "walls", "stiffness", "packing", "column",
                                          "cells", "n_particles")} | {"dem": {
        k: v for k, v in raw["dem"].items() if k not in ("threads", "skin_max_fraction")}},
        sort_keys=True)
    h = hashlib.sha256(key.encode()).hexdigest()[:12]
    return CACHE / f"fluidised-bed-{settings.variant}-packing-{h}.npz"


def _at_rest(sim, settings) -> bool:
    return sim.kinetic_energy() / sim.state.n < settings.raw["packing"]["settle_ke_per_particle"]


def settle_until_at_rest(sim, settings, max_time: float = MAX_EXTRA_SETTLE) -> float:
    """Run the bed (at its run stiffness) until its kinetic energy per particle is below
    packing.settle_ke_per_particle (checked every 2 ms), then three velocity quenches
    packing.quench_interval apart; returns the simulated time added [s]. (A packing cached
    before the full variant's settle_time was raised from 0.03 s, shorter than its fill's fall,
    to 0.09 s was quenched mid-fall; this settles any such bed before it is timed.)"""
    import dem

    pk = settings.raw["packing"]
    every = max(1, int(round(0.002 / sim.dt)))
    steps = dem.insertion.pour_and_settle(sim, max_steps=int(max_time / sim.dt),
                                          ke_per_particle=pk["settle_ke_per_particle"],
                                          check_every=every)
    k = max(1, int(round(float(pk.get("quench_interval", 0.002)) / sim.dt)))
    for _ in range(3):
        sim.state.v[:] = 0.0
        sim.state.omega[:] = 0.0
        sim.run(k)
        steps += k
    return steps * sim.dt


def make_packing(settings, log=print) -> Path:
    """Fill, settle and (if E_pack differs) restiffen the bed as a run does, then settle it
    until at rest (:func:`settle_until_at_rest`); cached (a cached bed not at rest is settled
    further and rewritten)."""
    path = _packing_file(settings)
    t0 = time.perf_counter()
    if path.is_file():
        sim = packing.load_packing(path, settings)
        if _at_rest(sim, settings):
            return path
        log("[fluidised-bed-cost] cached packing not at rest: settling further")
    else:
        CACHE.mkdir(parents=True, exist_ok=True)
        E_pack = packing.packing_modulus(settings)
        sim = packing.build_simulation(settings, E=E_pack, dt=packing.settle_timestep(settings, E_pack))
        packing.settle(sim, settings)
        if E_pack != settings.raw["stiffness"]["E_run"] or sim.dt != packing.dem_timestep(settings):
            sim = packing.restiffen(sim, settings)
    extra = settle_until_at_rest(sim, settings)
    log(f"[fluidised-bed-cost] settled a further {extra:.4f} s")
    fd, tmp = tempfile.mkstemp(dir=CACHE, suffix=".npz")
    os.close(fd)
    packing.save_packing(sim, tmp)
    os.replace(tmp, path)
    log(f"[fluidised-bed-cost] packing of {settings.n_particles} particles made in "
        f"{time.perf_counter() - t0:.0f} s: {path}")
    return path


def _window_cost(t, wall, t_lo, t_hi) -> float:
    """Wall seconds per simulated second of the coupling steps ending in (t_lo, t_hi]."""
    k = np.flatnonzero((t > t_lo + 1e-12) & (t <= t_hi + 1e-12))
    if k.size < 2 or k[0] == 0:
        return float("nan")
    a, b = k[0] - 1, k[-1]
    return float((wall[b] - wall[a]) / (t[b] - t[a]))


def projected_protocol_s(protocol: dict, cost_fixed: float, cost_fluid: float) -> dict:
    """Wall seconds of a bed.json protocol at these costs [wall s per simulated s]."""
    fixed = sum(protocol["hold_fixed"] for f in protocol["factors_up"] + protocol["factors_down"] if f < 1.0)
    fluid = sum(protocol["hold_fluid"] for f in protocol["factors_up"] + protocol["factors_down"] if f >= 1.0)
    ramps = protocol["ramp"] * len(protocol["factors_up"] + protocol["factors_down"])
    return {"sim_fixed_s": fixed, "sim_fluid_s": fluid, "sim_ramps_s": ramps,
            "wall_s": fixed * cost_fixed + (fluid + ramps) * cost_fluid}


def fluidised_bed_cost(quick: bool = False, log=print) -> dict:
    """Full-scale bed: wall s per simulated s (fixed, bubbling), both bridges; projected protocol."""
    from coupler.cases.fluidised_bed.run import run_bed

    variant = "quick" if quick else "full"
    settings = load_settings(variant)
    pack_file = make_packing(settings, log)
    hold_fixed, ramp, hold_fluid = HOLDS[variant]
    over = {"packing": {"settle_time": SETTLE_EXTRA, "quench_time": 0.0},
            "protocol": {"factors_up": [0.5, 4.0], "factors_down": [], "hold_fixed": hold_fixed,
                         "hold_fluid": hold_fluid, "ramp": ramp}}
    timed = load_settings(variant, overrides=over)
    # the peer: the same bed with the fixed skin (no adaptive skin), file bridge
    fixed_skin = load_settings(variant, overrides={**over, "dem": {"skin_max_fraction": None}})
    metrics, details = {}, {}
    for label, bridge, st in (("file", "file", timed), ("mpi", "mpi", timed),
                              ("file_fixed_skin", "file", fixed_skin)):
        with tempfile.TemporaryDirectory(prefix="demfoam-bed-cost-") as tmp:
            log(f"[fluidised-bed-cost] {variant}, {label} ...")
            res = run_bed(st, Path(tmp) / "run", bridge=bridge, log=log, render=False,
                          analyse=False, packing_from=pack_file)
        t, wall = res["series"]["t"], res["series"]["wall"]
        s0, s1 = res["schedule"].steps
        c_fixed = _window_cost(t, wall, s0.t_start + 0.5 * (s0.t_end - s0.t_start), s0.t_end)
        c_fluid = _window_cost(t, wall, s1.t_start + 0.5 * (s1.t_end - s1.t_start), s1.t_end)
        metrics[f"{label}_fixed_wall_per_sim_s"] = c_fixed
        metrics[f"{label}_bubbling_wall_per_sim_s"] = c_fluid
        full_protocol = load_settings("full").raw["protocol"]
        proj = projected_protocol_s(full_protocol, c_fixed, c_fluid)
        metrics[f"{label}_projected_full_protocol_h"] = proj["wall_s"] / 3600.0
        metrics[f"{label}_dem_rebuilds"] = res["cost"].get("rebuilds")
        details[label] = {"cost": res["cost"], "packing": res["packing"], "projection": proj}
    n = settings.n_particles
    return {"metrics": metrics,
            "targets": {"projected_full_protocol_h": 2.0},
            "scene": {"variant": variant, "n_particles": n, "cells": list(settings.cells),
                      "contact_law": settings.raw["dem"]["contact_law"],
                      "E_run": settings.raw["stiffness"]["E_run"],
                      "threads": settings.raw["dem"].get("threads", 0),
                      "skin_max_fraction": settings.raw["dem"].get("skin_max_fraction"),
                      "timed_protocol": over["protocol"]},
            "details": details}


BENCHMARKS = {"fluidised-bed-cost": fluidised_bed_cost}
