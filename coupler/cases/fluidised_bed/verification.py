"""Verification cases of the fluidised bed.

``fluidised-bed-small``: the small bed (``quick``: the test-suite variant, a 2 x 2-cell column
and five velocities) run through the whole protocol, checked against the analytic bed:
- force balance of the plateau: pressure drop plus the walls' vertical force on the particles
  per area = buoyant bed weight per area M g (1 - rho_f/rho_p) / A, within 3 % (the same in PGF
  and FDB: PGF carries buoyancy in -V grad p, FDB explicitly);
- plateau pressure drop alone = that weight within 5 %: in the narrow column the walls' share
  is measured at -4 to +4 % of the weight (friction against the rising plug, the floor under
  the bubbling bed's foot), so the pressure drop alone meets 3 % by chance of the realisation;
- fixed-bed slope dP/dU = the Di Felice prediction at the measured bed void fraction and
  height, within 10 %; the ratio to Ergun's slope is reported beside it (the two laws differ
  by 9 % at eps = 0.404 and by 14 % at 0.43, so a run with Di Felice drag cannot meet both);
- U_mf (knee of the rising curve) within 25 % of the Di Felice and of the Ergun prediction;
- no bubbles (fraction of in-bed cells with eps > 0.8 below the detection level) at any
  velocity below U_mf, and bubbles above it at the top velocity.
``fluidised-bed-determinism``: the same bed run twice gives identical pressure-drop series.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
OUT = ROOT / "results" / "verification"

TOL = {"plateau_force_balance": 0.03, "plateau_over_weight": 0.05, "slope_over_di_felice": 0.10, "slope_over_ergun": 0.10,
       "u_mf_over_di_felice": 0.25, "u_mf_over_ergun": 0.25}

#: the determinism check needs no full protocol: one fixed-bed and one bubbling velocity
DETERMINISM_QUICK = {"packing": {"settle_time": 0.012, "quench_time": 0.004},
                     "protocol": {"factors_up": [0.6, 4.0], "factors_down": [], "hold_fixed": 0.004,
                                  "hold_fluid": 0.006, "ramp": 0.001}}


def _run(variant: str, tag: str, overrides=None, analyse: bool = True):
    from coupler.cases.fluidised_bed.run import run_bed
    from coupler.cases.fluidised_bed.settings import load_settings

    settings = load_settings(variant, overrides=overrides)
    return run_bed(settings, OUT / tag, render=False, log=lambda *a: print(*a, flush=True), analyse=analyse)


def fluidised_bed_small(quick: bool = False) -> dict:
    """Fixed-bed line, plateau = weight, U_mf and bubbling onset of the small bed."""
    res = _run("quick" if quick else "small", "fluidised-bed-small" + ("-quick" if quick else ""))
    m, r = res["metrics"], res["reference"]
    checks = {k: abs(m[k] - 1.0) <= TOL[k] for k in TOL}
    detect = r["bubble_detect_fraction"]
    checks["no_bubbles_below_umf"] = m["max_bubble_fraction_below_umf"] < detect
    checks["bubbles_at_top"] = m["min_bubble_fraction_top"] >= detect
    # Ergun's slope is a comparison, not a gate: the run uses Di Felice's drag (module docstring)
    gate = [k for k in checks if k != "slope_over_ergun"]
    metrics = {k: m[k] for k in ("plateau_force_balance", "plateau_side_wall_support_over_weight",
                                 "plateau_floor_support_over_weight", "plateau_over_weight", "plateau_Pa", "slope_over_di_felice", "slope_over_ergun",
                                 "u_mf_measured", "u_mf_over_di_felice", "u_mf_over_ergun", "eps_fixed_bed",
                                 "bed_height_fixed_m", "max_bubble_fraction_below_umf", "min_bubble_fraction_top",
                                 "n_fixed_points", "n_plateau_points", "fixed_bed_dp_over_di_felice_at_slip_min",
                                 "fixed_bed_dp_over_di_felice_at_slip_max", "fixed_bed_max_solids_velocity_over_u")}
    metrics.update({"eps_core": res["packing"]["eps_core"], "coordination_all": res["packing"]["coordination_all"],
                    "wall_s": res["cost"]["wall_s"], "particle_steps_per_s": res["cost"]["particle_steps_per_s"]})
    metrics["checks"] = checks
    return {"passed": all(checks[k] for k in gate), "metrics": metrics,
            "reference": {"plateau_over_weight": 1.0, "weight_per_area_Pa": r["weight_per_area_Pa"],
                          "slope_over_di_felice": 1.0, "slope_over_ergun": 1.0, "u_mf_over_di_felice": 1.0,
                          "u_mf_over_ergun": 1.0, "u_mf_di_felice": r["u_mf_di_felice"], "u_mf_ergun": r["u_mf_ergun"],
                          "bubble_detect_fraction": detect, "gated": gate},
            "tolerance": dict(TOL)}


def fluidised_bed_determinism(quick: bool = False) -> dict:
    """The same bed twice: bit-identical pressure-drop series at every fluid step."""
    variant, over = ("quick", DETERMINISM_QUICK) if quick else ("small", None)
    tag = "fluidised-bed-determinism" + ("-quick" if quick else "")
    with warnings.catch_warnings():
        # the quick check pours for less than the fill's fall on purpose: it compares two runs
        # of one bed and needs no bed at rest
        warnings.filterwarnings("ignore", message="packing.settle_time")
        a = _run(variant, tag + "-a", over, analyse=False)
        b = _run(variant, tag + "-b", over, analyse=False)
    ta, pa = a["series"]["t"], a["series"]["dP"]
    tb, pb = b["series"]["t"], b["series"]["dP"]
    same_len = ta.shape == tb.shape
    max_diff = float(np.max(np.abs(pa - pb))) if same_len else float("inf")
    identical = bool(same_len and np.array_equal(ta, tb) and np.array_equal(pa, pb))
    return {"passed": identical and pa.size > 0,
            "metrics": {"n_samples": int(pa.size), "max_abs_difference_Pa": max_diff, "identical": identical,
                        "dP_last_Pa": float(pa[-1]) if pa.size else float("nan")},
            "reference": {"max_abs_difference_Pa": 0.0},
            "tolerance": {"max_abs_difference_Pa": 0.0}}


CASES = {"fluidised-bed-small": fluidised_bed_small,
         "fluidised-bed-determinism": fluidised_bed_determinism}
