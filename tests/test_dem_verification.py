"""The engine's verification cases (quick variants) pass, and their metrics say why."""
from dem.verification.engine_cases import CASES, DT_BOUND_AT_50, ENERGY_BOUND


def test_energy_conservation_quick():
    r = CASES["energy-conservation"](quick=True)
    m = r["metrics"]
    assert r["passed"]
    assert m["max_relative_deviation"] <= ENERGY_BOUND
    assert m["contacts_sampled"] > 0 and m["steps"] == 10_000


def test_dt_convergence_quick(tmp_path):
    r = CASES["dt-convergence"](quick=True, out_dir=tmp_path)
    m = r["metrics"]
    assert r["passed"] and m["errors_decrease"]
    assert m["duration_error_N50"] < DT_BOUND_AT_50 and m["restitution_error_N50"] < DT_BOUND_AT_50
    assert m["duration_error_N5"] > m["duration_error_N20"] > m["duration_error_N50"]
    assert (tmp_path / "dt_convergence.txt").exists()
