"""Post-processing of a fluidisation run on synthetic records with known answers."""
import numpy as np
import pytest

from coupler.cases.fluidised_bed import analysis as an
from coupler.cases.fluidised_bed import plots
from coupler.cases.fluidised_bed.schedule import Schedule


def test_knee_of_a_piecewise_linear_curve_is_recovered_to_rounding():
    k, plateau = 15.3e3, 44.9              # Pa s/m, Pa -> U_mf = 2.9346... mm/s
    U = np.array([0.2, 0.4, 0.6, 0.8, 1.2, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0]) * 2.5e-3
    fit = an.fit_knee(U, np.minimum(k * U, plateau))
    assert fit.slope == pytest.approx(k, rel=1e-12)
    assert fit.plateau == pytest.approx(plateau, rel=1e-12)
    assert fit.u_mf == pytest.approx(plateau / k, rel=1e-12)
    assert fit.n_fixed == 4


def test_knee_with_noise_stays_within_its_noise():
    rng = np.random.default_rng(3)
    k, plateau = 15.3e3, 44.9
    U = np.linspace(0.2, 8.0, 25) * 2.5e-3
    dP = np.minimum(k * U, plateau) * (1 + 0.01 * rng.standard_normal(U.size))
    fit = an.fit_knee(U, dP)
    assert fit.u_mf == pytest.approx(plateau / k, rel=0.03)


def test_knee_needs_points_on_both_sides():
    with pytest.raises(ValueError, match="at least 4"):
        an.fit_knee([1e-3, 2e-3, 3e-3], [1.0, 2.0, 2.0])


def test_step_statistics_of_a_settling_signal():
    t = np.linspace(0.0, 1.0, 1001)
    dP = 40.0 + 5.0 * np.exp(-t / 0.02)     # settled to 1e-9 Pa over the last half
    rec = an.step_statistics(t, dP, 0.0, 1.0, average_fraction=0.5)
    assert rec.mean == pytest.approx(40.0, abs=1e-9)
    assert rec.n_samples == 500
    assert rec.settled(tolerance=1e-6)
    rising = an.step_statistics(t, 40.0 + t, 0.0, 1.0, 0.5)
    assert rising.drift == pytest.approx(0.25, rel=1e-2)
    assert not rising.settled(tolerance=0.05)


def test_bed_height_of_a_uniform_lattice():
    # centres at (i + 1/2) h for i < 20 fill exactly 0..20h
    h = 50e-6
    z = np.repeat((np.arange(20) + 0.5) * h, 7)
    assert an.bed_height(z) == pytest.approx(20 * h, rel=1e-12)


def test_bubble_fraction_counts_in_bed_cells_only():
    eps = np.full((3, 10), 0.45)
    eps[1, 2] = 0.9                    # a bubble cell in the bed at t1
    eps[2, 2:4] = 0.95                 # two at t2
    eps[:, 9] = 1.0                    # the freeboard is always empty
    mask = np.arange(10) < 8
    np.testing.assert_allclose(an.bubble_fraction(eps, mask), [0.0, 1 / 8, 2 / 8], rtol=0, atol=0)
    assert an.eps_fluctuation(eps[:1].repeat(2, axis=0), mask) == 0.0


def test_schedule_holds_each_factor_and_ramps_between():
    s = Schedule([0.2, 0.5, 2.0], [0.5], u_ref=2.9e-3, hold_fixed=0.01, hold_fluid=0.04, ramp=0.001)
    for step, f in zip(s.steps, [0.2, 0.5, 2.0, 0.5]):
        mid = 0.5 * (step.t_start + step.t_end)
        assert s.velocity(mid) == pytest.approx(f * 2.9e-3, rel=1e-14)
    assert s.t_end == pytest.approx(4 * 0.001 + 0.01 + 0.01 + 0.04 + 0.01, rel=1e-14)
    assert [st.branch for st in s.steps] == ["up", "up", "up", "down"]
    assert s.velocity(s.steps[0].t_start - 0.0005) == pytest.approx(0.1 * 2.9e-3, rel=1e-12)


def test_schedule_refuses_bad_factors():
    with pytest.raises(ValueError, match="factor"):
        Schedule([0.2, -1.0], [], 2.9e-3, 0.01, 0.04, 0.001)


def test_steps_csv_round_trip(tmp_path):
    rows = [{"branch": b, "U_m_per_s": u, "U_over_Umf_ref": u / 2.9e-3, "dP_mean_Pa": 10.0 * u / 1e-3,
             "dP_std_Pa": 0.1, "dP_drift_Pa": 0.01, "bed_height_m": 1e-3, "bubble_fraction": 0.0,
             "eps_fluctuation": 0.001, "solids_velocity_m_per_s": 2e-5, "eps_bulk": 0.4,
             "dP_over_di_felice_at_slip": 0.98} for b, u in (("up", 1e-3), ("up", 2e-3), ("down", 1e-3))]
    path = plots.write_steps_csv(tmp_path / "steps.csv", rows)
    back = plots.read_steps_csv(path)
    assert back == rows
    png = plots.plot_pressure_drop(tmp_path / "dp.png", rows, fit=an.fit_knee([1e-3, 2e-3, 3e-3, 4e-3],
                                                                              [10.0, 20.0, 25.0, 25.0]))
    import matplotlib.image as mpimg
    assert mpimg.imread(png).shape[:2] == (int(4.4 * 120), int(6.4 * 120))
