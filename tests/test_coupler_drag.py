"""Drag laws and the PGF / FDB particle forces."""
import math

import numpy as np
import pytest

from coupler import drag
from coupler.forces import FluidForces, check_formulation

RHO, MU, D = 1000.0, 1e-3, 1e-3


def _di_felice_by_hand(re, eps):
    """The seed's formulas, one scalar at a time: |f_d| [N] at Reynolds number re."""
    w = re * MU / (RHO * D * eps)
    cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
    chi = 3.7 - 0.65 * math.exp(-((1.5 - math.log10(re)) ** 2) / 2)
    return 0.5 * cd * RHO * math.pi * D**2 / 4 * eps**2 * w * w * eps ** (-(chi + 1)), w


@pytest.mark.parametrize("re", [0.1, 10.0, 500.0])
@pytest.mark.parametrize("eps", [0.4, 0.7, 1.0])
def test_di_felice_matches_the_seed_formula(re, eps):
    fd, w = _di_felice_by_hand(re, eps)
    beta = drag.beta("di-felice", D, eps, w, RHO, MU)[0]
    assert beta * w / eps == pytest.approx(fd, rel=1e-13)          # beta = eps f_d / w (PGF)
    f_vec = drag.di_felice_force([D], [eps], [[0.0, 0.0, w]], RHO, MU)
    assert f_vec[0, 2] == pytest.approx(fd, rel=1e-13)


def test_di_felice_exponent_peaks_at_re_10_to_the_1_5():
    # chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2) has its minimum 3.05 at Re = 10^1.5 and tends
    # to 3.7 far from it; the exponent shows in beta(eps) / beta(1) = eps^(2 - chi)
    for re, chi in ((10**1.5, 3.05), (1e-6, 3.7 - 0.65 * math.exp(-(7.5**2) / 2))):
        w1 = re * MU / (RHO * D * 1.0)
        e = 0.5
        we = re * MU / (RHO * D * e)
        ratio = drag.beta("di-felice", D, e, we, RHO, MU)[0] / drag.beta("di-felice", D, 1.0, w1, RHO, MU)[0]
        # same Re, so C_D is the same: beta ratio = e^(2-chi) * (we / w1)
        assert ratio == pytest.approx(e ** (2 - chi) * we / w1, rel=1e-12)
    assert np.isfinite(drag.beta("di-felice", D, 0.5, 0.0, RHO, MU)[0])   # finite at zero slip


def test_gidaspow_gives_ergun_pressure_drop_and_wen_yu_single_sphere():
    eps, us = 0.404, 3e-3    # superficial velocity [m/s]
    d, rho, mu = 50e-6, 1.2, 1.8e-5
    w = us / eps
    beta = drag.beta("gidaspow", d, eps, w, rho, mu)[0]
    n = (1 - eps) / (math.pi * d**3 / 6)
    dpdl = n * beta * w / eps                   # PGF fixed bed: eps dp/dz = n beta w
    ergun = 150 * mu * us * (1 - eps) ** 2 / (eps**3 * d**2) + 1.75 * rho * us**2 * (1 - eps) / (eps**3 * d)
    assert dpdl == pytest.approx(ergun, rel=1e-13)
    # eps = 1: the Schiller-Naumann single-sphere drag 0.5 C_D rho pi d^2/4 w^2
    w1 = 0.5
    re = rho * d * w1 / mu
    cd = 24 / re * (1 + 0.15 * re**0.687)
    assert drag.beta("gidaspow", d, 1.0, w1, rho, mu)[0] * w1 == pytest.approx(0.5 * cd * rho * math.pi * d**2 / 4 * w1**2, rel=1e-13)


def test_beetstra_limits():
    # Stokes drag of an isolated sphere at Re -> 0, eps -> 1
    assert drag.beta("beetstra", D, 1.0, 1e-12, RHO, MU)[0] == pytest.approx(3 * math.pi * MU * D, rel=1e-6)
    # creeping flow through a dense bed: F = 10 phi/eps^2 + eps^2 (1 + 1.5 sqrt(phi))
    eps = 0.45
    f = 10 * 0.55 / eps**2 + eps**2 * (1 + 1.5 * math.sqrt(0.55))
    assert drag.beta("beetstra", D, eps, 1e-12, RHO, MU)[0] == pytest.approx(3 * math.pi * MU * D * eps * f, rel=1e-6)
    # same order as Ergun in a dense bed (the correlations differ by tens of percent)
    b_e = drag.beta("gidaspow", D, 0.45, 1e-3, RHO, MU)[0]
    b_b = drag.beta("beetstra", D, 0.45, 1e-3, RHO, MU)[0]
    assert 0.5 < b_b / b_e < 1.5


def test_pgf_and_fdb_agree_on_fixed_bed_pressure_drop_only_with_drag_over_eps():
    eps, us, d = 0.404, 2e-3, 50e-6
    n = (1 - eps) / (math.pi * d**3 / 6)
    u = np.array([[0.0, 0.0, us / eps]])
    v = np.zeros((1, 3))
    pgf = FluidForces("PGF", "di-felice", rho_f=1.2, mu=1.8e-5).compute([d], v, u, [eps], gradp=np.zeros((1, 3)))
    fdb = FluidForces("FDB", "di-felice", rho_f=1.2, mu=1.8e-5).compute([d], v, u, [eps])
    dp_pgf = n * pgf.drag[0, 2] / eps     # fluid: -eps dp/dz = n F_d
    dp_fdb = n * fdb.drag[0, 2]           # fluid: -dp/dz = n F_d
    assert dp_fdb == pytest.approx(dp_pgf, rel=1e-14)
    assert n * pgf.drag[0, 2] == pytest.approx(eps * dp_pgf, rel=1e-14)   # the same beta in FDB: eps too low
    # FDB buoyancy is rho_f V g upwards; PGF takes it from the hydrostatic grad p
    vol = math.pi * d**3 / 6
    assert fdb.other[0, 2] == pytest.approx(1.2 * vol * 9.81, rel=1e-14)
    gp = np.array([[0.0, 0.0, -1.2 * 9.81]])
    pgf2 = FluidForces("PGF", "di-felice", rho_f=1.2, mu=1.8e-5).compute([d], v, u, [eps], gradp=gp)
    assert pgf2.other[0, 2] == pytest.approx(1.2 * vol * 9.81, rel=1e-14)


def test_bad_names_and_mismatched_formulations_are_refused():
    with pytest.raises(ValueError, match="drag law"):
        drag.get_drag("stokes-ish")
    with pytest.raises(ValueError, match="mismatch"):
        check_formulation("PGF", "FDB")
    assert check_formulation("model-A", "pgf") == "PGF"
    with pytest.raises(ValueError, match="eps"):
        drag.beta("di-felice", D, 1.2, 0.1, RHO, MU)
    with pytest.raises(ValueError, match="mu"):
        drag.beta("di-felice", D, 0.5, 0.1, RHO, -1.0)
