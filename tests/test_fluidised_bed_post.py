"""The whole post-processing chain on a synthetic run whose answers are known: a dP(t)
record built from the Di Felice fixed-bed line capped at the bed weight, a bed that holds
its height below U_mf, and void-fraction fields with bubble cells only at high velocity."""
import json

import numpy as np
import pytest

from coupler.cases.fluidised_bed import post
from coupler.cases.fluidised_bed import theory as th
from coupler.cases.fluidised_bed.case import cell_geometry
from coupler.cases.fluidised_bed.schedule import Schedule
from coupler.cases.fluidised_bed.settings import load_settings

EPS = 0.42


def _synthetic_run(settings):
    props = settings.props
    H = settings.n_particles * props.particle_volume / (settings.area * (1 - EPS))
    weight = th.plateau_pressure_drop(settings.particle_mass, settings.area, props)
    u_ref = th.u_mf_di_felice(EPS, props)
    proto = settings.raw["protocol"]
    s = Schedule(proto["factors_up"], proto["factors_down"], u_ref, proto["hold_fixed"],
                 proto["hold_fluid"], proto["ramp"])
    t = np.arange(1, int(s.t_end / 1e-4) + 1) * 1e-4
    U = s.velocity(t)
    dp_target = np.minimum(H * th.di_felice_gradient(U, EPS, props), weight)
    dp = dp_target * (1 - np.exp(-(t % 0.01) / 1e-4) * 0)       # steady at each instant
    rec_t = np.arange(1, int(s.t_end / 5e-4) + 1) * 5e-4
    Ur = s.velocity(rec_t)
    rec_h = np.where(Ur <= u_ref, H, H * (1 + 0.05 * (Ur / u_ref - 1)))
    geo = cell_geometry(settings.column, settings.cells)
    z0 = settings.floor                                # the windbox below the distributor is gas
    rec_eps = np.where((geo["z_top"][None, :] <= z0 + rec_h[:, None]) & (geo["z_bottom"][None, :] >= z0), 0.45, 1.0)
    bubbly = Ur > 3.5 * u_ref
    inbed = (geo["z_top"] <= z0 + H) & (geo["z_bottom"] >= z0)
    first = np.flatnonzero(inbed)[:2]                 # two in-bed cells hold a bubble
    rec_eps[np.ix_(bubbly, first)] = 0.9
    return s, t, dp, rec_t, rec_h, rec_eps, H, weight, u_ref, int(inbed.sum())


def test_evaluate_recovers_the_built_in_answers(tmp_path):
    settings = load_settings("quick")
    s, t, dp, rec_t, rec_h, rec_eps, H, weight, u_ref, n_inbed = _synthetic_run(settings)
    res = post.evaluate(t, dp, rec_t, rec_h, rec_eps, s, settings, packing={"eps_bulk": EPS})
    m, r = res["metrics"], res["reference"]
    assert m["plateau_over_weight"] == pytest.approx(1.0, rel=1e-12)
    assert m["eps_fixed_bed"] == pytest.approx(EPS, rel=1e-12)
    assert m["slope_over_di_felice"] == pytest.approx(1.0, rel=1e-10)
    # the knee lies between 0.6 and 2 U_mf: the line and plateau meet at the weight
    assert m["u_mf_measured"] == pytest.approx(weight / m["fixed_bed_slope_Pa_s_per_m"], rel=1e-12)
    assert m["u_mf_over_di_felice"] == pytest.approx(1.0, rel=0.02)
    assert m["max_bubble_fraction_below_umf"] == 0.0
    h_top = H * (1 + 0.05 * (8.0 - 1))                 # the bed has expanded at 8 U_mf
    geo = cell_geometry(settings.column, settings.cells)
    n_top = int(np.sum((geo["z_top"] <= settings.floor + h_top) & (geo["z_bottom"] >= settings.floor)))
    assert n_top > n_inbed
    assert m["min_bubble_fraction_top"] == pytest.approx(2 / n_top, rel=1e-12)
    paths = post.write_outputs(res, tmp_path, t, dp, rec_t, rec_eps, s, settings)
    summary = json.loads(paths["summary"].read_text())
    assert summary["metrics"]["plateau_over_weight"] == pytest.approx(1.0, rel=1e-12)
    assert {"pressure_drop", "bed_expansion", "bubbles", "eps_slice_8"} <= set(paths)
    text = post.summary_text(res)
    assert f"{m['u_mf_measured'] * 1e3:7.3f} mm/s" in text


def test_force_balance_adds_the_measured_wall_support():
    """Walls that carry a known share of the bed: the plateau reads the weight less that share
    and the force balance closes at 1; the side-wall and floor terms come back as recorded."""
    settings = load_settings("quick")
    s, t, dp, rec_t, rec_h, rec_eps, H, weight, u_ref, _ = _synthetic_run(settings)
    side, floor = 0.04, -0.01                        # shares of the weight
    fluid = s.velocity(t) > u_ref
    dp = np.where(fluid, dp * (1 - side - floor), dp)
    rec_wall = np.column_stack((np.full(len(rec_t), side), np.full(len(rec_t), floor))) * weight * settings.area
    res = post.evaluate(t, dp, rec_t, rec_h, rec_eps, s, settings, packing={"eps_bulk": EPS},
                        rec_wall=rec_wall)
    m = res["metrics"]
    assert m["plateau_over_weight"] == pytest.approx(1 - side - floor, rel=1e-12)
    assert m["plateau_side_wall_support_over_weight"] == pytest.approx(side, rel=1e-12)
    assert m["plateau_floor_support_over_weight"] == pytest.approx(floor, rel=1e-12)
    assert m["plateau_force_balance"] == pytest.approx(1.0, rel=1e-12)
    text = post.summary_text(res)
    assert f"side {side:+.4f}, floor {floor:+.4f} of the weight  -> (dP + walls) / weight = 1.0000" in text


def test_wall_vertical_forces_splits_side_walls_from_the_floor():
    from coupler.cases.fluidised_bed.analysis import wall_vertical_forces

    # rows: a particle pair (ignored), a floor contact, a side wall with friction up, a side
    # wall with friction down and a normal push (which has no vertical part)
    contacts = {"j": np.array([3, -1, -2, -3]),
                "normal": np.array([[0, 0, 1.0], [0, 0, 1.0], [1.0, 0, 0], [0, -1.0, 0]]),
                "normal_force": np.array([5.0, 2.0, 7.0, 3.0]),
                "tangential_force": np.array([[0, 0, 9.0], [0.5, 0, 0], [0, 0.2, 0.25], [0.1, 0, -0.125]])}
    side, floor = wall_vertical_forces(contacts)
    assert side == 0.25 - 0.125
    assert floor == 2.0
    assert wall_vertical_forces({"j": np.array([0]), "normal": np.zeros((1, 3)), "normal_force": np.ones(1),
                                 "tangential_force": np.zeros((1, 3))}) == (0.0, 0.0)


def test_solids_velocity_is_half_the_rate_of_the_height():
    from coupler.cases.fluidised_bed.analysis import solids_velocity

    t = np.linspace(0.01, 0.02, 11)
    # H = 2 <z>: a bed rising at 3e-4 m/s in height moves its particles up at 1.5e-4 m/s
    assert solids_velocity(t, 2.7e-3 + 3e-4 * (t - 0.01)) == pytest.approx(1.5e-4, rel=1e-9)
    assert abs(solids_velocity(t, np.full(11, 2.7e-3))) < 1e-20      # rounding of the mean only
    with pytest.raises(ValueError, match="span a time interval"):
        solids_velocity(np.full(3, 0.01), np.ones(3))


def test_a_creeping_fixed_bed_reads_di_felice_at_the_slip():
    """A fixed bed whose particles rise at a known speed while its dP follows Di Felice at the
    slip U - v_s (the gas flux relative to the particles): dP/Di Felice(U) reads v_s/U low, the
    slip-corrected ratio reads 1 at every rising step below U_mf."""
    settings = load_settings("quick")
    props = settings.props
    s, t, dp, rec_t, rec_h, rec_eps, H, weight, u_ref, _ = _synthetic_run(settings)
    U_t, U_r = s.velocity(t), s.velocity(rec_t)
    rise = 0.3                                   # height rate over U: particles rise at 0.15 U
    fixed_r = U_r <= u_ref
    start = np.array([next(st.t_start for st in s.steps if st.t_start - s.ramp - 1e-12 <= x <= st.t_end + 1e-12)
                      for x in rec_t])
    rec_h = np.where(fixed_r, H * (1 + 1e-6) + rise * U_r * (rec_t - start), rec_h)
    # the dP each instant from the bed's own height and rise at that instant
    start_t = np.array([next(st.t_start for st in s.steps if st.t_start - s.ramp - 1e-12 <= x <= st.t_end + 1e-12)
                        for x in t])
    h_t = H * (1 + 1e-6) + rise * U_t * (t - start_t)
    eps_t = 1 - settings.n_particles * props.particle_volume / (settings.area * h_t)
    dp_fixed = h_t * th.di_felice_gradient(np.maximum(U_t * (1 - rise / 2), 1e-12), eps_t, props)
    dp = np.where(U_t <= u_ref, np.minimum(dp_fixed, weight), dp)
    res = post.evaluate(t, dp, rec_t, rec_h, rec_eps, s, settings, packing={"eps_bulk": EPS})
    m = res["metrics"]
    fixed = [r for r in res["rows"] if r["branch"] == "up" and r["U_m_per_s"] < u_ref]
    assert fixed
    for r in fixed:
        assert r["solids_velocity_m_per_s"] == pytest.approx(rise / 2 * r["U_m_per_s"], rel=1e-9)
        # the height grows by about 0.3 % over a window, and the ratio takes Di Felice at the
        # window's mean height, not the mean of Di Felice over it: 1 within 1e-3 (the uncorrected
        # ratio is 0.15 low)
        assert r["dP_over_di_felice_at_slip"] == pytest.approx(1.0, abs=1e-3)
    assert m["fixed_bed_max_solids_velocity_over_u"] == pytest.approx(rise / 2, rel=1e-9)
    assert m["fixed_bed_dp_over_di_felice_at_slip_min"] == pytest.approx(1.0, abs=1e-3)
    # without the slip the same bed reads below Di Felice by about the rise
    plain = fixed[0]["dP_mean_Pa"] / (fixed[0]["bed_height_m"]
                                      * th.di_felice_gradient(fixed[0]["U_m_per_s"], fixed[0]["eps_bulk"], props))
    assert plain < 1 - 0.9 * rise / 2
    assert "particles rising at up to 0.150 U" in post.summary_text(res)
