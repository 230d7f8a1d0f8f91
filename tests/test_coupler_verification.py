"""The coupled verification cases (quick variants): DEM engine + coupler + demfoamSolver."""
import pytest

from coupler.verification.coupling_cases import CASES, diameter_for_reynolds, di_felice_terminal_velocity


def test_single_particle_settling_matches_di_felice():
    r = CASES["single-particle-settling"](quick=True)
    m, ref = r["metrics"], r["reference"]
    for name in ("Re0.1", "Re10", "Re500", "Re0.1_stiff"):
        assert m[f"{name}_terminal_velocity"] == pytest.approx(ref[f"{name}_terminal_velocity"], rel=0.01)
    assert m["Re0.1_stiff_tau_p_over_dt"] < 0.1 and m["Re0.1_stiff_max_rel_err_after_step2"] <= 0.01
    for name, re in (("Re0.1", 0.1), ("Re10", 10.0), ("Re500", 500.0)):
        assert m[f"{name}_Re"] == pytest.approx(re, rel=1e-6)
    assert r["passed"]


def test_settling_reference_is_the_force_balance():
    # Stokes-like limit check of the reference itself: at Re = 0.1 the Di Felice drag is
    # 0.96 x Stokes (4.8^2 = 23.04 vs 24) times the (0.63 sqrt(Re)/4.8 + 1)^2 correction
    d = diameter_for_reynolds(0.1)
    vt = di_felice_terminal_velocity(d)
    stokes = (2500 - 1000) * 9.81 * d**2 / (18 * 1e-3)
    corr = (1 + 0.63 * 0.1**0.5 / 4.8) ** 2 * 23.04 / 24
    assert vt == pytest.approx(stokes / corr, rel=1e-3)


def test_ergun_fixed_bed_pressure_drop():
    r = CASES["ergun-fixed-bed"](quick=True)
    for k, ref in r["reference"].items():
        assert r["metrics"][k] == pytest.approx(ref, rel=0.05)
    assert r["passed"]


def test_coupling_consistency():
    r = CASES["coupling-consistency"](quick=True)
    m = r["metrics"]
    assert m["momentum_balance_max"] <= 1e-10 and m["interval_balance_max"] <= 1e-10
    # the drag impulse over each interval, measured from the settling particle's momentum
    assert m["settling_engine_impulse_vs_measured_max"] <= 1e-10
    assert m["settling_run_balance"] <= 1e-10
    # the implicit Ksl residual at 100 DEM steps per fluid step (2.5e-4 of the drag per step)
    # is handed to the next interval: over the run the fluid misses only the last one
    assert 1e-4 < m["settling_implicit_residual_median"] < 1e-3
    assert m["settling_run_shortfall"] < 0.2 * m["settling_implicit_residual_median"]
    assert m["solid_volume_error_max"] <= 1e-12
    assert m["file_vs_mpi_x_rel"] <= 1e-12 and m["file_vs_mpi_v_rel"] <= 1e-12
    assert m["serial_vs_2rank_x_rel"] <= 1e-8
    assert r["passed"]
