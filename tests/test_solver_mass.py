"""solver-mass: continuity d(eps)/dt + div(eps u) = 0 in a closed box."""
import numpy as np
import pytest

from coupler.verification.solver_cases import _cell_centres, mass_fields, solver_mass


def test_prescribed_eps_keeps_the_fluid_volume():
    # the closed box is only solvable if sum(eps V) is constant
    c = _cell_centres(12, 0.01)
    vols = [mass_fields(k, k * 1e-3, c, 0.01, 0.02)["eps"].sum() for k in range(12)]
    assert np.ptp(vols) < 1e-12 * vols[0]
    eps = mass_fields(5, 5e-3, c, 0.01, 0.02)["eps"]
    assert 0 < eps.min() and eps.max() <= 1 and np.ptp(eps) > 0.3


def test_solver_mass_quick():
    res = solver_mass(quick=True)
    m = res["metrics"]
    assert res["passed"], m
    assert m["max_rel_local_continuity_error"] < 1e-8
    assert m["max_rel_global_continuity_error"] < 1e-8
    # computed here from the written face fluxes, not from the solver's own log
    assert m["max_rel_continuity_error_from_phi"] < 1e-8


@pytest.mark.slow
def test_solver_mass_full():
    res = solver_mass(quick=False)
    assert res["passed"], res["metrics"]
