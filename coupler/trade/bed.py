"""The coupled trade case: the fluidised bed of foam_cases/fluidisedBed, its ``quick`` variant
(2,250 particles of 50 um glass, a 0.4 x 0.4 x 6 mm column) on a shortened protocol.

One run = ``coupler.cases.fluidised_bed.run.run_bed`` (the case's own driver, unchanged) with
bed.json entries overridden by the setting; the figures of merit are the case's own
post-processing (``post.evaluate``): U_mf (knee), fixed-bed slope, plateau, and the bed
expansion (height at the top velocity over the fixed-bed height), with the settled bed's
mean particle-particle overlap (over d) and coordination from its ``packing.npz``.

The protocol (``PROTOCOL``): 0.3 and 0.6 U_mf,ref held 6 ms, then 2 and 4 U_mf,ref held
15 ms (1 ms ramps; 0.046 s of gas): two points on each side of U_mf, which the analysis
needs, at a third of the quick variant's cost. Settling is the quick variant's (0.05 s).
Settings (``DEFAULTS``: the shipped ones): E_factor (E_run / 70 GPa), E_pack_factor (the
modulus the bed is packed at / 70 GPa; None: packed at E_run), steps_per_contact,
coupling_interval, cell_dp (cells of 2, 4 or 8 d), void_fraction, drag, seed (the random
fill's). Cost: wall, CPU seconds of the run and its solver, DEM steps, the fluid step and
tau_p over it.

``warmup``: a run of the shipped setting on a tiny bed (``WARMUP``), done by the sweep before
its first run, so that the numba compile (about 25 s on a cold cache) is not billed to
whichever setting happens to run first.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: bed.json entries every trade run shares (merged over the ``quick`` variant)
PROTOCOL = {"protocol": {"factors_up": [0.3, 0.6, 2.0, 4.0], "factors_down": [], "hold_fixed": 0.006,
                         "hold_fluid": 0.015, "ramp": 0.001}}

E_REAL = 7e10                     # [Pa] bed.json particles.E (glass)
COLUMN_DP = (8, 8, 120)           # the quick column in particle diameters

DEFAULTS = {"E_factor": 1e5 / E_REAL, "steps_per_contact": 20.0, "coupling_interval": 50,
            "cell_dp": 4, "void_fraction": "divided", "drag": "di-felice", "seed": 20021, "E_pack_factor": None}

FIGURES = ("u_mf", "slope", "plateau", "expansion", "mean_overlap", "coordination")


def check_setting(setting: dict) -> dict:
    """The full setting (DEFAULTS updated), checked entry by entry."""
    from coupler.drag import DRAG_LAWS
    from coupler.voidfraction import MODELS

    unknown = set(setting) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"fluidised-bed: unknown setting(s) {sorted(unknown)}; known: {sorted(DEFAULTS)}")
    s = {**DEFAULTS, **setting}
    if not 1e-7 <= float(s["E_factor"]) <= 1.0:
        raise ValueError(f"E_factor = {s['E_factor']}: must be in [1e-7, 1] (E_run = E_factor * {E_REAL:g} Pa)")
    if s["E_pack_factor"] is not None and not 1e-7 <= float(s["E_pack_factor"]) <= 1.0:
        raise ValueError(f"E_pack_factor = {s['E_pack_factor']}: must be None (packed at E_run) or in [1e-7, 1] "
                         f"(E_pack = E_pack_factor * {E_REAL:g} Pa)")
    if not 5.0 <= float(s["steps_per_contact"]) <= 100.0:
        raise ValueError(f"steps_per_contact = {s['steps_per_contact']}: must be in [5, 100]")
    if int(s["coupling_interval"]) != s["coupling_interval"] or not 1 <= s["coupling_interval"] <= 500:
        raise ValueError(f"coupling_interval = {s['coupling_interval']}: must be an integer in [1, 500]")
    if s["cell_dp"] not in (2, 4, 8):
        raise ValueError(f"cell_dp = {s['cell_dp']}: must be 2, 4 or 8 (cells that tile the 8 x 8 x 120 d column)")
    if s["void_fraction"] not in MODELS:
        raise ValueError(f"void_fraction = {s['void_fraction']!r}: must be one of {MODELS}")
    if int(s["seed"]) != s["seed"] or not 0 <= s["seed"] < 2 ** 32:
        raise ValueError(f"seed = {s['seed']}: must be an integer in [0, 2^32)")
    if s["drag"] not in DRAG_LAWS:
        raise ValueError(f"drag = {s['drag']!r}: must be one of {DRAG_LAWS}")
    return s


def overrides(setting: dict) -> dict:
    """The bed.json entries of one setting (over the quick variant)."""
    s = check_setting(setting)
    c = int(s["cell_dp"])
    E = E_REAL * float(s["E_factor"])
    E_pack = None if s["E_pack_factor"] is None else E_REAL * float(s["E_pack_factor"])
    return {**PROTOCOL,
            "stiffness": {"E_run": E, "E_pack": E_pack},
            "dem": {"dt_steps_per_contact": float(s["steps_per_contact"])},
            "cells": [COLUMN_DP[0] // c, COLUMN_DP[1] // c, COLUMN_DP[2] // c],
            "packing": {"seed": int(s["seed"])},
            "coupling": {"coupling_interval": int(s["coupling_interval"]), "void_fraction": s["void_fraction"],
                         "drag": s["drag"]}}


def tau_p(settings) -> float:
    """Particle relaxation time rho_p d^2/(18 mu) [s] (Stokes)."""
    p = settings.props
    return p.rho_p * p.d ** 2 / (18.0 * p.mu)


def _cpu() -> float:
    """CPU seconds of this process and its finished children (the solver) [s]: the work of a
    run, less sensitive than its wall to the other jobs of a shared machine."""
    import resource

    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _packed_overlap(path: Path, d: float) -> float:
    """Mean particle-particle overlap of the settled bed over the diameter [-]."""
    import dem

    sim = dem.load_restart(path)
    c = sim.contacts()
    ov = c["overlap"][c["j"] >= 0]
    return float(np.mean(ov)) / d if ov.size else math.nan


#: the warm-up's bed: the shipped setting's code paths (fill, settle, quench, carry-over to
#: E_run, coupled steps on both sides of U_mf) for about a millisecond each; as many particles
#: as the engine's smallest scene with the parallel kernels (dem.integrator.SMALL_SCENE; a
#: smaller one compiles their serial twins, which the runs never use)
WARMUP = {"n_particles": None,
          "packing": {"settle_time": 0.002, "quench_time": 0.0005, "quench_interval": 0.00025,
                      "resettle_time": 0.0005},
          "protocol": {"factors_up": [0.3, 0.6, 2.0, 4.0], "factors_down": [], "hold_fixed": 0.0005,
                       "hold_fluid": 0.0005, "ramp": 0.0003, "sample_interval": 0.0005},
          "output": {"vtk_interval": 0.001}}


def warmup(out_dir) -> None:
    """Compile the kernels of a run (numba caches them on disk when it can) with a tiny bed in
    out_dir (replaced); its numbers are not used."""
    import warnings

    from coupler.cases.fluidised_bed.run import run_bed
    from coupler.cases.fluidised_bed.settings import load_settings

    from dem.integrator import SMALL_SCENE

    over = overrides({})
    over = {**over, **WARMUP, "packing": {**over["packing"], **WARMUP["packing"]},
            "n_particles": int(SMALL_SCENE)}
    with warnings.catch_warnings():
        # the tiny fill is quenched before it has fallen: its packing means nothing
        warnings.simplefilter("ignore")
        run_bed(load_settings("quick", overrides=over), out_dir, render=False, analyse=False, log=lambda *a: None)


def run(setting: dict, out_dir) -> dict:
    """Run one setting into out_dir: {"figures", "analytic", "cost"}."""
    from coupler.cases.fluidised_bed.run import run_bed
    from coupler.cases.fluidised_bed.settings import load_settings

    settings = load_settings("quick", overrides=overrides(setting))
    cpu0 = _cpu()
    res = run_bed(settings, out_dir, render=False, log=lambda *a: print(*a, flush=True))
    cpu = _cpu() - cpu0
    m, ref, pack, cost = res["metrics"], res["reference"], res["packing"], res["cost"]
    top = max((r for r in res["rows"] if r["branch"] == "up"), key=lambda r: r["U_m_per_s"])
    slope = float(res["fit"].slope)
    figures = {"u_mf": m["u_mf_measured"], "slope": slope, "plateau": m["plateau_Pa"],
               "expansion": top["bed_height_m"] / m["bed_height_fixed_m"],
               "mean_overlap": _packed_overlap(Path(out_dir) / "packing.npz", settings.props.d),
               "coordination": pack["coordination_all"]}
    # the case's analytic values at the run's own measured void fraction (Di Felice; weight/area)
    analytic = {"u_mf": ref["u_mf_di_felice"], "slope": slope / m["slope_over_di_felice"],
                "plateau": ref["weight_per_area_Pa"]}
    n_int = cost["dem_steps"] / max(cost["coupling_steps"], 1)
    dt_dem = cost["sim_time_s"] / max(cost["dem_steps"], 1)   # the run's (constant) DEM step [s]
    dt_f = n_int * dt_dem
    return {"figures": figures, "analytic": analytic,
            "cost": {"wall_s": cost["wall_s"], "wall_coupled_s": cost["wall_coupled_s"],
                     "wall_packing_s": cost["wall_packing_s"], "dem_steps": cost["dem_steps"],
                     "particle_steps_per_s": cost["particle_steps_per_s"], "dt_s": dt_dem,
                     "dem_steps_per_coupling_step": n_int, "fluid_dt_s": dt_f,
                     "tau_p_s": tau_p(settings), "tau_p_over_fluid_dt": tau_p(settings) / dt_f,
                     "wall_per_sim_s": cost["wall_per_sim_s"], "sim_time_s": cost["sim_time_s"],
                     "cpu_s": cpu}}
