"""solver-partial-bed: a packed bed under an empty column, pressure drop vs the integral
of the momentum sink (the bed surface is a jump in eps and Ksl)."""
import numpy as np
import pytest

from coupler.verification.solver_cases import (ERGUN, ergun_dp, ergun_ksl_pgf, partial_bed_dp,
                                               solver_partial_bed)


def test_partial_bed_reference_is_ergun_over_the_bed_height():
    # eps = 1, Ksl = 0 above the bed adds nothing; the bed part is Ergun over its height
    e = ERGUN
    k = ergun_ksl_pgf(e["U_sup"], e["eps"], e["d"], e["rho"], e["mu"])
    eps = np.r_[np.full(15, e["eps"]), np.ones(35)]
    ksl = np.r_[np.full(15, k), np.zeros(35)]
    ref = ergun_dp(e["U_sup"], e["eps"], e["d"], e["rho"], e["mu"], 15 * 2e-4)
    assert abs(partial_bed_dp(eps, ksl, e["U_sup"], 2e-4, "PGF") / ref - 1) < 1e-12
    assert abs(partial_bed_dp(eps, ksl / e["eps"], e["U_sup"], 2e-4, "FDB") / ref - 1) < 1e-12


def test_solver_partial_bed_quick():
    res = solver_partial_bed(quick=True)
    m, ref = res["metrics"], res["reference"]
    assert res["passed"], m
    for form in ("PGF", "FDB"):
        assert abs(m[f"dp_{form}_15_Pa"] / ref[f"dp_{form}_15_Pa"] - 1) < 0.01
        assert m[f"surface_superficial_U_rel_err_{form}_15"] < 1e-6
        assert m[f"surface_gradp_rel_err_{form}_15"] < 0.01


@pytest.mark.slow
def test_solver_partial_bed_full():
    res = solver_partial_bed(quick=False)
    assert res["passed"], res["metrics"]
