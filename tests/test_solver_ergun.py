"""solver-ergun: the fixed-bed pressure drop of demfoamSolver against Ergun."""
import pytest
from coupler.verification.solver_cases import ERGUN, ergun_dp, ergun_ksl_pgf, solver_ergun


def test_ergun_ksl_reproduces_ergun_in_the_pgf_balance():
    # 0 = -eps dp/dz - Ksl U_sup/eps  =>  dP = Ksl U_sup L / eps^2
    e = ERGUN
    k = ergun_ksl_pgf(e["U_sup"], e["eps"], e["d"], e["rho"], e["mu"])
    dp = ergun_dp(e["U_sup"], e["eps"], e["d"], e["rho"], e["mu"], e["L"])
    assert abs(k * e["U_sup"] * e["L"] / e["eps"] ** 2 / dp - 1) < 1e-12


def test_solver_ergun_quick():
    res = solver_ergun(quick=True)
    m, ref, tol = res["metrics"], res["reference"], res["tolerance"]
    assert res["passed"], m
    assert abs(m["dp_PGF_Pa"] / ref["dp_Ergun_Pa"] - 1) < 0.01
    assert abs(m["dp_FDB_Pa"] / ref["dp_Ergun_Pa"] - 1) < 0.01
    # FDB with the PGF coefficient: the pressure drop falls by the factor eps
    assert abs(m["ratio_FDB_sameKsl_to_PGF"] / ERGUN["eps"] - 1) < 0.01
    # the reported pressure is physical: it holds rho g L on top of Ergun
    assert abs(m["hydrostatic_part_Pa"] - ref["hydrostatic_part_Pa"]) < tol["hydrostatic_part_Pa"]


@pytest.mark.slow
def test_solver_ergun_full():
    res = solver_ergun(quick=False)
    assert res["passed"], res["metrics"]
