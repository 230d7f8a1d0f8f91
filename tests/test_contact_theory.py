"""Closed-form contact references (dem/contact/theory) against independent checks:
quadrature of energy integrals, ODE integration of impacts, numerical minima, numerical
volume of revolution, and hand-evaluated formulas."""
import math

import pytest
from scipy import integrate, optimize

from dem.contact.theory import adhesion as ad
from dem.contact.theory import bridge as br
from dem.contact.theory import plastic as pl

E, R, RHO, PY = 1.0e9, 1.0e-3, 2500.0, 1.0e7          # Pa, m, kg/m^3, Pa
M = 4.0 / 3.0 * math.pi * RHO * R ** 3


# --- Thornton 1997 elastic-perfectly plastic ------------------------------------------

def test_plastic_tangent_at_yield_and_closed_form_Rp():
    y = pl.yield_point(E, R, PY)
    assert y["k_p"] == pytest.approx(2 * E * y["a_y"], rel=1e-14)      # tangent to Hertz
    assert y["N_y"] == pytest.approx(2 / 3 * math.pi * PY * y["a_y"] ** 2, rel=1e-13)
    for f in (2.0, 10.0, 300.0):
        s = pl.unloading_state(f * y["alpha_y"], E, R, PY)
        assert s["R_p"] == pytest.approx(pl.unloading_radius(s["N_max"], E, R, PY), rel=1e-12)
        # the unloading curve starts at (alpha*, N*)
        assert float(pl.unloading_force(f * y["alpha_y"], f * y["alpha_y"], E, R, PY)) == \
            pytest.approx(s["N_max"], rel=1e-12)


def test_yield_velocity_sphere_on_wall():
    # V_y = pi^2/sqrt(40) sqrt(p_y^5/(rho E*^4)) for m* = m, R* = R (hand formula)
    hand = math.pi ** 2 / math.sqrt(40.0) * math.sqrt(PY ** 5 / (RHO * E ** 4))
    assert pl.yield_velocity(E, R, M, PY) == pytest.approx(hand, rel=1e-13)
    assert math.pi ** 2 / math.sqrt(40.0) == pytest.approx(1.5605, abs=1e-4)


@pytest.mark.parametrize("ratio", [1.5, 2.0, 5.0, 10.0, 100.0])
def test_plastic_restitution_equals_energy_quadrature(ratio):
    vy = pl.yield_velocity(E, R, M, PY)
    imp = pl.impact(ratio * vy, E, R, M, PY)
    a_max = imp["alpha_max"]
    w_in = integrate.quad(lambda a: float(pl.loading_force(a, E, R, PY)), 0, a_max,
                          points=[pl.yield_point(E, R, PY)["alpha_y"]], epsrel=1e-12)[0]
    w_out = integrate.quad(lambda a: float(pl.unloading_force(a, a_max, E, R, PY)),
                           imp["alpha_p"], a_max, epsrel=1e-12)[0]
    assert w_in == pytest.approx(0.5 * M * (ratio * vy) ** 2, rel=1e-9)
    assert math.sqrt(w_out / w_in) == pytest.approx(float(pl.restitution(ratio)), rel=1e-7)
    assert imp["e"] == pytest.approx(float(pl.restitution(ratio)), rel=1e-12)


def test_plastic_restitution_by_ode_and_limits():
    vy = pl.yield_velocity(E, R, M, PY)
    v0 = 5.0 * vy
    state = {"amax": 0.0}

    def force(a, vel):
        if vel > 0:                                       # loading
            state["amax"] = max(state["amax"], a)
            return float(pl.loading_force(a, E, R, PY))
        return float(pl.unloading_force(a, state["amax"], E, R, PY))

    def rhs(t, y):
        return [y[1], -force(y[0], y[1]) / M]

    ap = lambda t, y: y[0] - (pl.unloading_state(state["amax"], E, R, PY)["alpha_p"]
                             if state["amax"] > 0 else -1.0) if y[1] < 0 else 1.0
    ap.terminal, ap.direction = True, -1
    sol = integrate.solve_ivp(rhs, (0, 1.0), [0.0, v0], events=ap, rtol=1e-10, atol=1e-16,
                              max_step=1e-6)
    e = -sol.y[1, -1] / v0
    assert e == pytest.approx(float(pl.restitution(5.0)), rel=2e-4)
    assert float(pl.restitution(0.7)) == 1.0 and float(pl.restitution(1.0)) == pytest.approx(1.0)
    assert float(pl.restitution(1e6)) == pytest.approx(1.185 * 1e6 ** -0.25, rel=1e-3)


# --- JKR, DMT, Tabor ------------------------------------------------------------------

GAM = 0.05   # J/m^2


def test_jkr_pull_off_is_minimum_of_force():
    c = ad.jkr_constants(E, R, GAM)
    res = optimize.minimize_scalar(lambda a: float(ad.jkr_force(a, E, R, GAM)),
                                   bounds=(1e-3 * c["a0"], c["a0"]), method="bounded",
                                   options={"xatol": 1e-14 * c["a0"]})
    assert res.fun == pytest.approx(-1.5 * math.pi * GAM * R, rel=1e-8)
    assert res.x == pytest.approx(c["a_c"], rel=1e-4)
    assert c["a0"] ** 3 == pytest.approx(9 * math.pi * GAM * R ** 2 / (2 * E), rel=1e-12)


def test_jkr_displacement_control_break_and_jump():
    c = ad.jkr_constants(E, R, GAM)
    res = optimize.minimize_scalar(lambda a: float(ad.jkr_overlap(a, E, R, GAM)),
                                   bounds=(1e-3 * c["a0"], c["a0"]), method="bounded",
                                   options={"xatol": 1e-14 * c["a0"]})
    assert res.fun == pytest.approx(-c["alpha_f"], rel=1e-9)
    assert float(ad.jkr_force(res.x, E, R, GAM)) == pytest.approx(-5 / 9 * c["N_c"], rel=1e-6)
    assert c["alpha_f"] == pytest.approx(0.75 * (math.pi ** 2 * GAM ** 2 * R / E ** 2) ** (1 / 3),
                                         rel=1e-12)                       # the seed's form
    assert float(ad.jkr_overlap(c["a_jump"], E, R, GAM)) == pytest.approx(0, abs=1e-12 * c["alpha_f"])
    assert c["N_jump"] == pytest.approx(-8 / 9 * c["N_c"], rel=1e-12)


def test_jkr_johnson_1976_normalised_curve():
    """The seed's alpha/alpha_f(N/N_c) (Johnson 1976) agrees with the parametric form."""
    c = ad.jkr_constants(E, R, GAM)
    for x in (0.35, 0.5, 0.7, 1.0, 1.5, 3.0):
        a = x * c["a0"]
        n = float(ad.jkr_force(a, E, R, GAM)) / c["N_c"]
        sgn = 1.0 if x >= ad.X_PULL_OFF else -1.0
        q = 2.0 * sgn * math.sqrt(1.0 + n)
        ratio = (3 * n + 2 + q) / (3 ** (2 / 3) * (n + 2 + q) ** (1 / 3))
        assert float(ad.jkr_overlap(a, E, R, GAM)) / c["alpha_f"] == pytest.approx(ratio, rel=1e-9)
        if x >= ad.X_PULL_OFF:
            assert ad.jkr_radius_from_force(n * c["N_c"], E, R, GAM) == pytest.approx(a, rel=1e-9)


def test_jkr_cycle_loss_by_quadrature_and_capture_velocity():
    c = ad.jkr_constants(E, R, GAM)
    loss = integrate.quad(lambda al: -ad.jkr_force_from_overlap(al, E, R, GAM),
                          -c["alpha_f"], 0.0, epsrel=1e-10, limit=200)[0]
    assert loss == pytest.approx(ad.jkr_cycle_loss(E, R, GAM), rel=1e-6)
    assert ad.CYCLE_LOSS_COEFF == pytest.approx(0.9355, abs=1e-4)
    vs = ad.capture_velocity(E, R, M, GAM)
    hand = 1.0349 * (c["N_c"] ** 5 / (M ** 3 * E ** 2 * R)) ** (1 / 6)
    assert vs == pytest.approx(hand, rel=1e-4)


def test_jkr_restitution_by_ode():
    """An elastic JKR sphere on a wall at 2 V_s rebounds with sqrt(1 - 1/4)."""
    c = ad.jkr_constants(E, R, GAM)
    vs = ad.capture_velocity(E, R, M, GAM)
    v0 = 2.0 * vs
    rhs = lambda t, y: [y[1], -ad.jkr_force_from_overlap(max(y[0], -c["alpha_f"]), E, R, GAM) / M]
    brk = lambda t, y: y[0] + c["alpha_f"]
    brk.terminal, brk.direction = True, -1
    sol = integrate.solve_ivp(rhs, (0, 1.0), [0.0, v0], events=brk, rtol=1e-10,
                              atol=1e-12 * c["alpha_f"], max_step=2e-7)
    assert sol.status == 1
    assert -sol.y[1, -1] / v0 == pytest.approx(math.sqrt(0.75), rel=2e-4)
    assert float(ad.jkr_restitution(0.9 * vs, vs)) == 0.0


def test_dmt_and_tabor_hand_values():
    assert ad.dmt_pull_off(R, GAM) == pytest.approx(2 * math.pi * GAM * R)
    assert float(ad.dmt_force(0.0, E, R, GAM)) == pytest.approx(-2 * math.pi * GAM * R)
    assert float(ad.dmt_force(-1e-9, E, R, GAM)) == 0.0
    # (1e-6 * 0.1^2 / (1e9^2 * (0.4e-9)^3))^(1/3) = 156.25^(1/3)
    mu = ad.tabor_parameter(1e-6, 0.1, 1e9, 0.4e-9)
    assert mu == pytest.approx(156.25 ** (1 / 3), rel=1e-12)
    assert ad.adhesion_regime(mu) == "jkr" and ad.adhesion_regime(0.05) == "dmt"
    with pytest.raises(ValueError, match="z0"):
        ad.tabor_parameter(1e-6, 0.1, 1e9, 0.0)


def test_savkoor_briggs():
    G = E / 2.6 / 2.0 * 1.0           # any positive G* [Pa]
    c = ad.jkr_constants(E, R, GAM)
    for N in (-0.5 * c["N_c"], 0.0, 2.0 * c["N_c"]):
        assert float(ad.savkoor_briggs_radius(N, 0.0, E, G, R, GAM)) == \
            pytest.approx(ad.jkr_radius_from_force(N, E, R, GAM), rel=1e-12)
        tc = ad.savkoor_briggs_tcrit(N, E, G, R, GAM)
        disc = lambda T: 4 * N * c["N_c"] + 4 * c["N_c"] ** 2 - T * T * E / (4 * G)
        assert optimize.brentq(disc, 0.0, 10 * tc + 1) == pytest.approx(tc, rel=1e-10)
        a_end = float(ad.savkoor_briggs_radius(N, tc, E, G, R, GAM))
        assert a_end ** 3 == pytest.approx(0.75 * R / E * (N + 2 * c["N_c"]), rel=1e-9)
        d_small = ad.savkoor_briggs_displacement(N, 1e-6 * tc, E, G, R, GAM)
        assert d_small == pytest.approx(1e-6 * tc / (8 * G * ad.jkr_radius_from_force(N, E, R, GAM)),
                                        rel=1e-6)


def test_jkr_plastic_unloading():
    c = ad.jkr_constants(E, R, GAM)
    a_y = math.pi * PY * R / (2 * E)
    el = ad.jkr_plastic_unloading(0.5 * a_y, E, R, GAM, PY)
    assert el["R_p"] == R and el["N_pull_off"] == pytest.approx(c["N_c"])
    prev = c["N_c"]
    for f in (1.5, 3.0, 10.0):
        u = ad.jkr_plastic_unloading(f * a_y, E, R, GAM, PY)
        # Thornton's closed form R_p in terms of the Hertzian part of the force
        assert u["R_p"] == pytest.approx(pl.unloading_radius(u["N_h_max"], E, R, PY), rel=1e-12)
        assert u["N_pull_off"] == pytest.approx(1.5 * math.pi * GAM * u["R_p"], rel=1e-12)
        assert u["N_pull_off"] > prev
        prev = u["N_pull_off"]


# --- liquid bridges -------------------------------------------------------------------

def _numeric_volume(g, R1, R2, theta):
    """Revolution integral of the liquid region between the two contact lines, sphere caps
    removed point by point (no closed forms)."""
    rho1, rho2 = g["rho1"], g["rho2"]
    z1 = rho1 * math.cos(g["phi1"] + theta)
    z2 = rho1 * math.cos(g["phi2"] + theta)
    c1 = -(g["S1"] + R1)                          # sphere centres on the axis, neck at z = 0
    meniscus = lambda z: rho1 + rho2 - math.sqrt(rho1 * rho1 - z * z)

    def solid(z):
        r = 0.0
        if abs(z - c1) < R1:
            r = max(r, math.sqrt(R1 * R1 - (z - c1) ** 2))
        if math.isinf(R2):
            r = math.inf if z > g["S2"] else r
        else:
            c2 = g["S2"] + R2
            if abs(z - c2) < R2:
                r = max(r, math.sqrt(R2 * R2 - (z - c2) ** 2))
        return r

    area = lambda z: math.pi * max(meniscus(z) ** 2 - min(solid(z), meniscus(z)) ** 2, 0.0)
    top = g["S2"] if math.isinf(R2) else z2
    return integrate.quad(area, -z1, top, points=[-g["S1"], 0.0], epsrel=1e-10, limit=400)[0]


@pytest.mark.parametrize("R2,theta,S", [(R, 0.0, 0.0), (R, 0.3, 2e-5), (2 * R, 0.2, 1e-5),
                                        (math.inf, 0.3, 1e-5)])
def test_toroidal_volume_by_revolution(R2, theta, S):
    V = 1e-3 * R ** 3
    g = br.solve(V, S, R, R2, theta)
    assert g["S1"] + g["S2"] == pytest.approx(S, abs=1e-12 * R)
    assert _numeric_volume(g, R, R2, theta) == pytest.approx(V, rel=1e-7)


def test_bridge_small_volume_limit_and_wall_limit():
    gamma = 0.072
    for theta in (0.0, 0.4):
        F = br.capillary_force(1e-8 * R ** 3, 0.0, R, R, theta, gamma)
        assert F == pytest.approx(2 * math.pi * R * gamma * math.cos(theta), rel=0.02)
    Fw = br.capillary_force(1e-3 * R ** 3, 1e-5, R, math.inf, 0.2, gamma)
    Fbig = br.capillary_force(1e-3 * R ** 3, 1e-5, R, 1e7 * R, 0.2, gamma)
    assert Fw == pytest.approx(Fbig, rel=1e-5)
    assert br.rupture_distance(8e-12, 0.2) == pytest.approx(1.1 * 2e-4, rel=1e-12)
    with pytest.raises(ValueError, match="theta"):
        br.solve(1e-12, 0.0, R, R, 2.0)


def test_viscous_stop_distance_by_ode():
    eta, h0, v0 = 0.1, 1e-4, 0.01
    k = 6 * math.pi * eta * R * R
    rhs = lambda t, y: [-y[1], -k * y[1] / y[0] / M]
    stop = lambda t, y: y[1]
    stop.terminal = True
    sol = integrate.solve_ivp(rhs, (0, 10.0), [h0, v0], events=stop, rtol=1e-11, atol=1e-15,
                              method="LSODA")
    assert sol.status == 1
    h_ode = sol.y[0, -1]
    assert h_ode == pytest.approx(br.viscous_stop_distance(h0, v0, M, eta, R), rel=1e-4)
    assert float(br.viscous_force(eta, R, 1.0, 0.0, 1e-6)) == pytest.approx(k / 1e-6)
