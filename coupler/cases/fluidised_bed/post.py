"""From the records of a run to its per-step table, its measured numbers and its plots.

Inputs are plain arrays (SI): the frictional pressure drop of each coupling step, the bed's
samples and the schedule; :func:`evaluate` returns the rows and metrics, :func:`write_outputs` the files.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import analysis, plots
from . import theory as th
from .case import cell_geometry, mid_plane_slice


def _window_mean(t, values, t_start, t_end, fraction):
    t = np.asarray(t)
    sel = (t > t_end - fraction * (t_end - t_start)) & (t <= t_end + 1e-12)
    if not sel.any():
        return None
    return sel


def evaluate(t_dp, dp, rec_t, rec_h, rec_eps, schedule, settings, packing: dict, rec_wall=None) -> dict:
    """Per-step rows and the run's measured numbers against its predictions.

    t_dp, dp: the frictional pressure-drop series [s], [Pa]; rec_t (m,) [s], rec_h (m,) [m],
    rec_eps (m, ncell): the bed's samples; packing: PackingReport.as_dict(); rec_wall (m, 2) or
    None: the side walls' and the floor's vertical force on the particles at each sample [N]
    (:func:`analysis.wall_vertical_forces`), from which the force balance of the plateau.
    """
    proto = settings.raw["protocol"]
    frac = float(proto["average_fraction"])
    threshold = float(proto["bubble_threshold"])
    geo = cell_geometry(settings.column, settings.cells)
    rows = []
    for step in schedule.steps:
        rec = analysis.step_statistics(t_dp, dp, step.t_start, step.t_end, frac)
        sel = _window_mean(rec_t, rec_h, step.t_start, step.t_end, frac)
        if sel is None or sel.sum() < 2:
            raise ValueError(f"fewer than 2 bed samples in the averaging window of U = {step.U:.4g} m/s: "
                             "sample more often (protocol.sample_interval)")
        h = np.asarray(rec_h)[sel]
        eps = np.asarray(rec_eps)[sel]
        masks = np.array([analysis.in_bed_mask(geo["z_top"], settings.floor + hh) & (geo["z_bottom"] >= settings.floor - 1e-12)
                          for hh in h])
        bubbles = analysis.bubble_fraction(eps, masks, threshold)
        fluct = analysis.eps_fluctuation(eps, masks.all(axis=0)) if masks.all(axis=0).any() else float("nan")
        row = {"branch": step.branch, "U_m_per_s": step.U, "U_over_Umf_ref": step.U / schedule.u_ref,
               "dP_mean_Pa": rec.mean, "dP_std_Pa": rec.std, "dP_drift_Pa": rec.drift,
               "bed_height_m": float(h.mean()), "bubble_fraction": float(np.nanmean(bubbles)),
               "eps_fluctuation": float(fluct),
               "solids_velocity_m_per_s": analysis.solids_velocity(np.asarray(rec_t)[sel], h)}
        if rec_wall is not None:
            wall = np.asarray(rec_wall, float)[sel] / settings.area
            row["side_wall_support_Pa"] = float(wall[:, 0].mean())
            row["floor_support_Pa"] = float(wall[:, 1].mean())
        rows.append(row)
    up = [r for r in rows if r["branch"] == "up"]
    fit = analysis.fit_knee([r["U_m_per_s"] for r in up], [r["dP_mean_Pa"] for r in up])
    props = settings.props
    weight = th.plateau_pressure_drop(settings.particle_mass, settings.area, props)
    formulation = settings.raw["coupling"]["formulation"]
    # the fixed bed as the run sees it: its height from the lowest-velocity step, its void
    # fraction from that height (the bulk value the fluid feels on average)
    fixed_rows = up[:fit.n_fixed]
    h_fixed = float(np.mean([r["bed_height_m"] for r in fixed_rows]))

    def bulk_eps(h):
        return 1.0 - settings.n_particles * props.particle_volume / (settings.area * h)

    eps_fixed = bulk_eps(h_fixed)
    u_fixed = np.array([r["U_m_per_s"] for r in fixed_rows])
    slopes = th.predicted_fixed_bed_slopes(u_fixed, eps_fixed, h_fixed, props, formulation)
    u_mf_df = th.u_mf_di_felice(eps_fixed, props, formulation)
    u_mf_ergun = th.u_mf_ergun(eps_fixed, props)
    for r in rows:
        # the step against Di Felice at its own bulk eps (from its height) and at the slip the
        # gas sees (U less the particles' rise): what the drag law predicts for that bed, moving
        h = r["bed_height_m"]
        eps_r = bulk_eps(h)
        slip = float(th.slip_velocity(r["U_m_per_s"], r["solids_velocity_m_per_s"]))
        r["eps_bulk"] = eps_r
        r["dP_over_di_felice_at_slip"] = (r["dP_mean_Pa"] / (h * float(th.di_felice_gradient(slip, eps_r, props, formulation)))
                                          if 0.0 < eps_r < 1.0 and slip > 0.0 else float("nan"))
    below = [r for r in up if r["U_m_per_s"] < fit.u_mf]
    top = [r for r in rows if r["U_over_Umf_ref"] >= max(x["U_over_Umf_ref"] for x in rows) - 1e-9]
    detect = float(proto["bubble_detect_fraction"])
    plateau_rows = up[fit.n_fixed:]
    metrics = {
        "plateau_Pa": fit.plateau,
        "plateau_over_weight": fit.plateau / weight,
        "fixed_bed_slope_Pa_s_per_m": fit.slope,
        "slope_over_ergun": fit.slope / slopes["ergun"],
        "slope_over_di_felice": fit.slope / slopes["di_felice"],
        "u_mf_measured": fit.u_mf,
        "u_mf_over_di_felice": fit.u_mf / u_mf_df,
        "u_mf_over_ergun": fit.u_mf / u_mf_ergun,
        "n_fixed_points": fit.n_fixed,
        "n_plateau_points": len(plateau_rows),
        "eps_fixed_bed": eps_fixed,
        "bed_height_fixed_m": h_fixed,
        "max_bubble_fraction_below_umf": max((r["bubble_fraction"] for r in below), default=0.0),
        "min_bubble_fraction_top": min(r["bubble_fraction"] for r in top),
        "fixed_bed_dp_over_di_felice_at_slip_min": min((r["dP_over_di_felice_at_slip"] for r in below), default=float("nan")),
        "fixed_bed_dp_over_di_felice_at_slip_max": max((r["dP_over_di_felice_at_slip"] for r in below), default=float("nan")),
        "fixed_bed_max_solids_velocity_over_u": max((r["solids_velocity_m_per_s"] / r["U_m_per_s"] for r in below),
                                                    default=float("nan")),
        "max_abs_drift_over_std": max(abs(r["dP_drift_Pa"]) / max(r["dP_std_Pa"], 1e-3 * abs(r["dP_mean_Pa"]))
                                      for r in rows),
    }
    if rec_wall is not None and plateau_rows:
        # over a hold the bed's momentum does not grow, so gas and walls together carry its
        # buoyant weight: dP A + F_walls = W (1 - rho_f/rho_p)
        side = float(np.mean([r["side_wall_support_Pa"] for r in plateau_rows]))
        floor = float(np.mean([r["floor_support_Pa"] for r in plateau_rows]))
        metrics.update({"plateau_side_wall_support_over_weight": side / weight,
                        "plateau_floor_support_over_weight": floor / weight,
                        "plateau_force_balance": (fit.plateau + side + floor) / weight})
    reference = {
        "weight_per_area_Pa": weight,
        "slope_ergun_Pa_s_per_m": slopes["ergun"],
        "slope_di_felice_Pa_s_per_m": slopes["di_felice"],
        "u_mf_di_felice": u_mf_df,
        "u_mf_ergun": u_mf_ergun,
        "u_mf_wen_yu": th.u_mf_wen_yu(props),
        "u_ref_protocol": schedule.u_ref,
        "bubble_detect_fraction": detect,
        "packing_eps_seed": 0.404,
        "packing_coordination_seed": 4.71,
    }
    return {"rows": rows, "fit": fit, "metrics": metrics, "reference": reference, "packing": packing}


def write_outputs(result: dict, out_dir, t_dp, dp, rec_t, rec_eps, schedule, settings,
                  slice_factors=(0.6, 1.0, 2.0, 4.0, 8.0)) -> dict:
    """CSV, PNGs and summary.json under out_dir; returns {name: path}."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows, fit, ref = result["rows"], result["fit"], result["reference"]
    paths = {"csv": plots.write_steps_csv(out / "steps.csv", rows)}
    eps_fixed = result["metrics"]["eps_fixed_bed"]
    h_fixed = result["metrics"]["bed_height_fixed_m"]
    u = np.linspace(1e-7, max(r["U_m_per_s"] for r in rows), 200)
    props = settings.props
    formulation = settings.raw["coupling"]["formulation"]
    w = ref["weight_per_area_Pa"]
    predicted = {f"Ergun at eps = {eps_fixed:.3f}": (u, np.minimum(h_fixed * th.ergun_gradient(u, eps_fixed, props), w)),
                 f"Di Felice at eps = {eps_fixed:.3f}":
                     (u, np.minimum(h_fixed * th.di_felice_gradient(u, eps_fixed, props, formulation), w))}
    paths["pressure_drop"] = plots.plot_pressure_drop(out / "pressure_drop.png", rows, fit, predicted, w)
    paths["pressure_history"] = plots.plot_pressure_history(out / "pressure_history.png", t_dp, dp, schedule)
    paths["bed_expansion"] = plots.plot_versus_u(out / "bed_expansion.png", rows, "bed_height_m",
                                                 "bed height 2<z> [mm]", u_mf=fit.u_mf)
    paths["bubbles"] = plots.plot_versus_u(out / "bubbles.png", rows, "bubble_fraction",
                                           "fraction of in-bed cells with eps > 0.8",
                                           threshold=ref["bubble_detect_fraction"], u_mf=fit.u_mf)
    rec_t = np.asarray(rec_t)
    for f in slice_factors:
        steps = [s for s in schedule.steps if s.branch == "up" and abs(s.U / schedule.u_ref - f) < 1e-9]
        if not steps:
            continue
        k = int(np.argmin(np.abs(rec_t - steps[0].t_end)))
        sl = mid_plane_slice(rec_eps[k], settings.cells)
        Lx, _, Lz = settings.column
        paths[f"eps_slice_{f:g}"] = plots.plot_eps_slice(
            out / f"eps_slice_U{f:g}Umf.png", sl, (0.0, Lx, 0.0, Lz),
            title=f"U = {f:g} U_mf,ref, t = {rec_t[k]:.3f} s")
    summary = {"metrics": result["metrics"], "reference": result["reference"], "packing": result["packing"],
               "fit": dict(result["fit"].__dict__), "rows": rows}
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    paths["summary"] = out / "summary.json"
    return paths


def summary_text(result: dict, cost: dict | None = None) -> str:
    """The one-screen summary of a run."""
    m, r, p = result["metrics"], result["reference"], result["packing"]
    lines = [
        "fluidised bed: summary",
        f"  packing: eps core {p.get('eps_core', float('nan')):.3f}, bulk {p.get('eps_bulk', float('nan')):.3f}"
        f" (seed 0.404); coordination {p.get('coordination_all', float('nan')):.2f} all,"
        f" {p.get('coordination_core', float('nan')):.2f} core (seed 4.71); height {p.get('height', 0) * 1e3:.3f} mm",
        f"  U_mf measured   {m['u_mf_measured'] * 1e3:7.3f} mm/s   (knee of the rising curve, "
        f"{m['n_fixed_points']} fixed-bed points)",
        f"  U_mf predicted  {r['u_mf_di_felice'] * 1e3:7.3f} mm/s Di Felice, {r['u_mf_ergun'] * 1e3:.3f} Ergun,"
        f" {r['u_mf_wen_yu'] * 1e3:.3f} Wen-Yu (at eps = {m['eps_fixed_bed']:.3f})"
        f"  -> measured/Di Felice = {m['u_mf_over_di_felice']:.3f}",
        f"  plateau         {m['plateau_Pa']:7.3f} Pa   bed weight/area {r['weight_per_area_Pa']:.3f} Pa"
        f"  -> ratio {m['plateau_over_weight']:.4f}",
    ]
    if "plateau_force_balance" in m:
        lines.append(f"  walls over the plateau: side {m['plateau_side_wall_support_over_weight']:+.4f},"
                     f" floor {m['plateau_floor_support_over_weight']:+.4f} of the weight"
                     f"  -> (dP + walls) / weight = {m['plateau_force_balance']:.4f}")
    lines += [
        f"  fixed-bed slope {m['fixed_bed_slope_Pa_s_per_m'] * 1e-3:7.3f} Pa per mm/s; /Ergun = "
        f"{m['slope_over_ergun']:.3f}, /Di Felice = {m['slope_over_di_felice']:.3f}",
        f"  fixed steps (rising, below U_mf) at their own eps and the slip U - v_s: dP/Di Felice"
        f" {m['fixed_bed_dp_over_di_felice_at_slip_min']:.3f}-{m['fixed_bed_dp_over_di_felice_at_slip_max']:.3f};"
        f" particles rising at up to {m['fixed_bed_max_solids_velocity_over_u']:.3f} U",
        f"  bubbles: max fraction below U_mf {m['max_bubble_fraction_below_umf']:.4f},"
        f" at the top velocity {m['min_bubble_fraction_top']:.4f} (detected above {r['bubble_detect_fraction']:g})",
    ]
    if cost:
        lines.append(f"  cost: {cost.get('wall_s', float('nan')):.1f} s wall for {cost.get('sim_time_s', float('nan')):.3f} s"
                     f" simulated = {cost.get('wall_per_sim_s', float('nan')):.0f} s per simulated s;"
                     f" {cost.get('particle_steps_per_s', float('nan')):.3g} particle-steps/s")
    return "\n".join(lines)
