"""Autoadhesive contact of spheres: JKR, DMT, Tabor, Savkoor-Briggs, adhesive plasticity.

JKR (Johnson, Kendall & Roberts 1971, in Johnson's 1985 form), Gamma the interface energy
(work of adhesion, 2 gamma for like bodies) [J/m^2]:

    N(a)     = 4 E* a^3 / (3 R*) - sqrt(8 pi Gamma E* a^3)
    alpha(a) = a^2 / R* - sqrt(2 pi Gamma a / E*)
    N_c = 1.5 pi Gamma R*,  a0^3 = 9 pi Gamma R*^2 / (2 E*) = 3 N_c R* / E*,
    alpha_f = (3 N_c^2 / (16 R* E*^2))^(1/3).

With x = a/a0: N/N_c = 4x^3 - 4x^(3/2) and alpha = 2 6^(1/3) alpha_f (x^2 - (2/3) x^(1/2)).
Force control: N has its minimum -N_c at x = 2^(-2/3). Displacement control: alpha has its
minimum -alpha_f at x = 6^(-2/3), where N = -(5/9) N_c. First touch (alpha = 0) jumps to
x = (2/3)^(2/3) = 0.763 with N = -(8/9) N_c. The contact thus follows
loading/unloading on the same curve, forming at alpha = 0 and breaking at -alpha_f; the loop
between them (jump in at 0, separation at -alpha_f) dissipates

    dW = N_c alpha_f 2 6^(1/3) [F(x_f) - F(x_j)],  F(x) = 8/5 x^5 - 8/3 x^(7/2) + 2/3 x^2
       = 0.93548 N_c alpha_f            [derived here; a test integrates N d(alpha)]

per approach-separation cycle, so an elastic adhesive sphere sticks below the capture speed
V_s = sqrt(2 dW / m*) = 1.0349 (N_c^5 / (m*^3 E*^2 R*))^(1/6) and rebounds above it with
e = sqrt(1 - (V_s/V)^2).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate, optimize

X_PULL_OFF = 2.0 ** (-2.0 / 3.0)          # a/a0 at N = -N_c
X_BREAK = 6.0 ** (-2.0 / 3.0)             # a/a0 at alpha = -alpha_f
X_JUMP = (2.0 / 3.0) ** (2.0 / 3.0)       # a/a0 at alpha = 0 (jump in on first touch)


def _check(**kw) -> None:
    for name, value in kw.items():
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")


def _F(x: float) -> float:
    return 1.6 * x ** 5 - 8.0 / 3.0 * x ** 3.5 + 2.0 / 3.0 * x * x


CYCLE_LOSS_COEFF = 2.0 * 6.0 ** (1.0 / 3.0) * (_F(X_BREAK) - _F(X_JUMP))   # dW / (N_c alpha_f)


def jkr_constants(E: float, R: float, Gamma: float) -> dict:
    """``{"N_c" [N], "a0" [m], "alpha_f" [m], "a_f" [m] (radius at break), "a_c" [m] (radius
    at N = -N_c), "a_jump" [m], "N_jump" [N] (= -8/9 N_c), "N_f" [N] (= -5/9 N_c)}``."""
    _check(E=E, R=R, Gamma=Gamma)
    N_c = 1.5 * math.pi * Gamma * R
    a0 = (3.0 * N_c * R / E) ** (1.0 / 3.0)
    alpha_f = (3.0 * N_c * N_c / (16.0 * R * E * E)) ** (1.0 / 3.0)
    return {"N_c": N_c, "a0": a0, "alpha_f": alpha_f, "a_f": X_BREAK * a0,
            "a_c": X_PULL_OFF * a0, "a_jump": X_JUMP * a0,
            "N_jump": jkr_force(X_JUMP * a0, E, R, Gamma),
            "N_f": jkr_force(X_BREAK * a0, E, R, Gamma)}


def jkr_force(a, E: float, R: float, Gamma: float):
    """N(a) [N] for contact radius a [m]."""
    a = np.asarray(a, dtype=float)
    return 4.0 * E * a ** 3 / (3.0 * R) - np.sqrt(8.0 * math.pi * Gamma * E * a ** 3)


def jkr_overlap(a, E: float, R: float, Gamma: float):
    """alpha(a) [m] for contact radius a [m]."""
    a = np.asarray(a, dtype=float)
    return a * a / R - np.sqrt(2.0 * math.pi * Gamma * a / E)


def jkr_radius_from_force(N: float, E: float, R: float, Gamma: float) -> float:
    """Stable-branch contact radius [m] under force N [N] >= -N_c (force control):
    a^3 = (3R*/(4E*)) [N + 2N_c + sqrt(4 N N_c + 4 N_c^2)]."""
    N_c = 1.5 * math.pi * Gamma * R
    if N < -N_c:
        raise ValueError(f"N must be >= -N_c = {-N_c!r} N, got {N!r}")
    return (0.75 * R / E * (N + 2.0 * N_c + math.sqrt(4.0 * N * N_c + 4.0 * N_c * N_c))) ** (1.0 / 3.0)


def jkr_radius_from_overlap(alpha: float, E: float, R: float, Gamma: float) -> float:
    """Contact radius [m] on the branch that is stable under displacement control
    (a >= a_f), for alpha [m] >= -alpha_f; solved with brentq."""
    c = jkr_constants(E, R, Gamma)
    if alpha < -c["alpha_f"] * (1.0 + 1e-12):
        raise ValueError(f"alpha must be >= -alpha_f = {-c['alpha_f']!r} m, got {alpha!r}")
    lo = c["a_f"]
    hi = max(2.0 * c["a0"], 2.0 * math.sqrt(R * max(alpha, 0.0)))
    f = lambda a: float(jkr_overlap(a, E, R, Gamma)) - alpha
    if f(lo) >= 0.0:
        return lo
    return optimize.brentq(f, lo, hi, xtol=1e-16 * hi, rtol=1e-14, maxiter=200)


def jkr_force_from_overlap(alpha: float, E: float, R: float, Gamma: float) -> float:
    """N [N] on the displacement-controlled stable branch at alpha [m] >= -alpha_f."""
    return float(jkr_force(jkr_radius_from_overlap(alpha, E, R, Gamma), E, R, Gamma))


def jkr_curve(E: float, R: float, Gamma: float, x_max: float = 1.6, n: int = 400) -> dict:
    """The whole JKR N(alpha) curve, parametric in a = x a0 for x in (0, x_max]:
    ``{"a", "alpha", "N"}`` arrays (both branches)."""
    c = jkr_constants(E, R, Gamma)
    a = np.linspace(1e-4, x_max, n) * c["a0"]
    return {"a": a, "alpha": jkr_overlap(a, E, R, Gamma), "N": jkr_force(a, E, R, Gamma)}


def jkr_cycle_loss(E: float, R: float, Gamma: float) -> float:
    """Energy [J] lost in one approach-separation cycle: 0.93548 N_c alpha_f."""
    c = jkr_constants(E, R, Gamma)
    return CYCLE_LOSS_COEFF * c["N_c"] * c["alpha_f"]


def capture_velocity(E: float, R: float, m: float, Gamma: float) -> float:
    """Relative normal speed [m/s] below which elastic JKR spheres stick: sqrt(2 dW / m*)."""
    _check(m=m)
    return math.sqrt(2.0 * jkr_cycle_loss(E, R, Gamma) / m)


def jkr_restitution(v, v_s: float):
    """e = sqrt(1 - (V_s/V)^2) above the capture speed, 0 at or below it."""
    v = np.asarray(v, dtype=float)
    return np.where(v > v_s, np.sqrt(np.clip(1.0 - (v_s / np.maximum(v, 1e-300)) ** 2, 0, 1)), 0.0)


def dmt_pull_off(R: float, Gamma: float) -> float:
    """DMT pull-off force 2 pi Gamma R* [N]."""
    _check(R=R, Gamma=Gamma)
    return 2.0 * math.pi * Gamma * R


def dmt_force(alpha, E: float, R: float, Gamma: float):
    """DMT in its simplest form: Hertz minus the constant 2 pi Gamma R* while alpha >= 0 [N]."""
    al = np.asarray(alpha, dtype=float)
    hertz = 4.0 / 3.0 * E * math.sqrt(R) * np.maximum(al, 0.0) ** 1.5
    return np.where(al >= 0.0, hertz - dmt_pull_off(R, Gamma), 0.0)


def tabor_parameter(R: float, Gamma: float, E: float, z0: float) -> float:
    """mu = (R* Gamma^2 / (E*^2 z0^3))^(1/3); z0 [m] the equilibrium separation (~0.3-0.4 nm).
    DMT fits mu <= 0.1, JKR mu >= 5 (Maugis 1992 in between)."""
    _check(R=R, Gamma=Gamma, E=E, z0=z0)
    return (R * Gamma * Gamma / (E * E * z0 ** 3)) ** (1.0 / 3.0)


def adhesion_regime(mu: float) -> str:
    """'dmt' (mu <= 0.1), 'jkr' (mu >= 5) or 'maugis' (in between)."""
    return "dmt" if mu <= 0.1 else ("jkr" if mu >= 5.0 else "maugis")


# --- Savkoor & Briggs (1977) peeling ----------------------------------------------------

def savkoor_briggs_tcrit(N: float, E: float, G: float, R: float, Gamma: float) -> float:
    """T_crit = 4 sqrt((N N_c + N_c^2) G*/E*) [N], end of peeling under normal force N [N]."""
    N_c = 1.5 * math.pi * Gamma * R
    if N < -N_c:
        raise ValueError(f"N must be >= -N_c = {-N_c!r} N, got {N!r}")
    return 4.0 * math.sqrt((N * N_c + N_c * N_c) * G / E)


def savkoor_briggs_radius(N: float, T, E: float, G: float, R: float, Gamma: float):
    """Contact radius [m] while peeling, |T| <= T_crit:
    a^3 = (3R*/(4E*)) [N + 2N_c + sqrt(4 N N_c + 4 N_c^2 - T^2 E*/(4 G*))]."""
    N_c = 1.5 * math.pi * Gamma * R
    T = np.asarray(T, dtype=float)
    disc = 4.0 * N * N_c + 4.0 * N_c * N_c - T * T * E / (4.0 * G)
    if np.any(disc < -1e-12 * (4.0 * N_c * N_c)):
        raise ValueError("|T| exceeds T_crit: peeling has ended")
    return (0.75 * R / E * (N + 2.0 * N_c + np.sqrt(np.maximum(disc, 0.0)))) ** (1.0 / 3.0)


def savkoor_briggs_displacement(N: float, T: float, E: float, G: float, R: float,
                                Gamma: float) -> float:
    """Tangential displacement [m] needed to reach T [N] while peeling with k_t = 8 G* a:
    delta = integral_0^T dT' / (8 G* a(N, T')) (quadrature)."""
    f = lambda t: 1.0 / (8.0 * G * float(savkoor_briggs_radius(N, t, E, G, R, Gamma)))
    return integrate.quad(f, 0.0, T, epsabs=0.0, epsrel=1e-11, limit=200)[0]


# --- autoadhesive elastoplastic spheres (after Thornton & Ning 1998) --------------------

def jkr_plastic_unloading(a_max: float, E: float, R: float, Gamma: float, p_y: float) -> dict:
    """Unloading curve of an adhesive elastoplastic contact loaded to contact radius a_max [m].

    The Hertzian part of the JKR solution is replaced by Thornton's elastic-perfectly plastic
    one (yield when 2E*a/(pi R*) reaches p_y: a_y = pi p_y R*/(2E*); beyond it the Hertzian
    force is N_y + pi p_y (a^2 - a_y^2)); the flat-punch adhesive term sqrt(8 pi Gamma E* a^3)
    and its displacement sqrt(2 pi Gamma a/E*) are kept. Unloading is JKR with the radius
    R_p = 4E* a*^3/(3 N'*) of the flattened contact (N'* the Hertzian part at a_max, so R_p is
    Thornton's closed form in N'*) and offset alpha_p = a*^2 (1/R* - 1/R_p). Hence the pull-off
    force 1.5 pi Gamma R_p grows with the force at which unloading started.

    Returns ``{"a_y", "N_h_max" (Hertzian part), "N_max" (total force at a_max), "R_p",
    "alpha_p", "N_pull_off" (force control), "alpha_break" (displacement control),
    "N_break"}``.
    """
    _check(a_max=a_max, E=E, R=R, Gamma=Gamma, p_y=p_y)
    a_y = math.pi * p_y * R / (2.0 * E)
    if a_max <= a_y:
        N_h = 4.0 * E * a_max ** 3 / (3.0 * R)
        R_p = R
    else:
        N_y = 4.0 * E * a_y ** 3 / (3.0 * R)
        N_h = N_y + math.pi * p_y * (a_max * a_max - a_y * a_y)
        R_p = 4.0 * E * a_max ** 3 / (3.0 * N_h)
    alpha_p = a_max * a_max * (1.0 / R - 1.0 / R_p)
    cp = jkr_constants(E, R_p, Gamma)
    return {"a_y": a_y, "N_h_max": N_h,
            "N_max": N_h - math.sqrt(8.0 * math.pi * Gamma * E * a_max ** 3),
            "R_p": R_p, "alpha_p": alpha_p, "N_pull_off": cp["N_c"],
            "alpha_break": alpha_p - cp["alpha_f"], "N_break": cp["N_f"]}


def jkr_work(a, E: float, R: float, Gamma: float):
    """Work [J] done on a JKR contact of radius of curvature R [m] along its stable branch,
    integral of N d(alpha) from the jump-in radius a_jump to a [m]. With
    N = 4E*a^3/(3R) - sqrt(8 pi Gamma E* a^3), alpha = a^2/R - sqrt(2 pi Gamma a/E*):

        W(a) = w(a) - w(a_jump),  w(a) = 8 E* a^5/(15 R^2) - (4/3) sqrt(2 pi Gamma E*) a^(7/2)/R
                                         + pi Gamma a^2,

    the same as N_c a0^2/R (F(x) - F(x_jump)) of the module docstring."""
    a = np.asarray(a, dtype=float)
    aj = X_JUMP * (4.5 * math.pi * Gamma * R * R / E) ** (1.0 / 3.0)
    k = math.sqrt(2.0 * math.pi * Gamma * E)

    def w(x):
        return 8.0 * E * x ** 5 / (15.0 * R * R) - 4.0 / 3.0 * k * x ** 3.5 / R + math.pi * Gamma * x * x
    return w(a) - w(aj)


def jkr_plastic_loading_work(a_star, E: float, R: float, Gamma: float, p_y: float):
    """Work [J] done on a jkr-plastic contact on first loading from touch (alpha = 0, radius
    a_jump) to contact radius a_star [m]: the virgin curve alpha = a^2/R* - sqrt(2 pi Gamma
    a/E*), N = N'(a) - sqrt(8 pi Gamma E* a^3), N' Hertzian up to a_y and
    N_y + pi p_y (a^2 - a_y^2) beyond. Closed form: for N' = A + B a^2 the antiderivative of
    N' d(alpha) is A a^2/R* - A c a^(1/2) + B a^4/(2R*) - B c a^(5/2)/5 (c = sqrt(2 pi Gamma/E*)),
    the punch term adds -(8/7) E* c a^(7/2)/R* + pi Gamma a^2."""
    a_star = np.asarray(a_star, dtype=float)
    a_y = math.pi * p_y * R / (2.0 * E)
    aj = X_JUMP * (4.5 * math.pi * Gamma * R * R / E) ** (1.0 / 3.0)
    c = math.sqrt(2.0 * math.pi * Gamma / E)
    A = 4.0 * E * a_y ** 3 / (3.0 * R) - math.pi * p_y * a_y * a_y
    B = math.pi * p_y

    def w_pl(x):
        return (A * x * x / R - A * c * np.sqrt(x) + B * x ** 4 / (2.0 * R) - B * c * x ** 2.5 / 5.0
                - 8.0 / 7.0 * E * c * x ** 3.5 / R + math.pi * Gamma * x * x)
    el = jkr_work(np.minimum(a_star, max(a_y, aj)), E, R, Gamma)
    lo = max(a_y, aj)
    return np.where(a_star > lo, el + w_pl(np.maximum(a_star, lo)) - w_pl(lo), el)


def jkr_plastic_rebound_energy(a_star: float, E: float, R: float, Gamma: float,
                               p_y: float) -> float:
    """Work [J] the unloading branch from contact radius a_star [m] returns down to the break:
    W_Rp(a_star) - W_Rp(a_f(R_p)) with :func:`jkr_work` at the flattened radius R_p
    (:func:`jkr_plastic_unloading`). Negative: a sphere at rest at a_star cannot get out."""
    R_p = jkr_plastic_unloading(a_star, E, R, Gamma, p_y)["R_p"]
    a_f = X_BREAK * (4.5 * math.pi * Gamma * R_p * R_p / E) ** (1.0 / 3.0)
    return float(jkr_work(a_star, E, R_p, Gamma) - jkr_work(a_f, E, R_p, Gamma))


def _a_star_at_rest(E, R, Gamma, p_y):
    """Largest radius a sphere touching at zero speed reaches (loading work back to 0)."""
    c = jkr_constants(E, R, Gamma)
    f = lambda a: float(jkr_plastic_loading_work(a, E, R, Gamma, p_y))
    hi = 2.0 * c["a0"]
    while f(hi) <= 0.0:
        hi *= 2.0
    # N < 0 up to a0 at least (yield only lowers N'), so the loading work is negative there
    return optimize.brentq(f, c["a0"], hi, xtol=1e-15 * hi, rtol=1e-14)


def jkr_plastic_impact(v: float, E: float, R: float, m: float, Gamma: float,
                       p_y: float) -> dict:
    """Normal impact of jkr-plastic spheres at relative speed v [m/s] >= 0 (no damping):
    (1/2) m* v^2 = loading work to a_star, then the rebound energy of the unloading branch.
    Returns ``{"a_star" [m], "R_p" [m], "rebound" [J], "e"}`` (e = 0 when captured)."""
    _check(m=m)
    ke = 0.5 * m * v * v
    lo = _a_star_at_rest(E, R, Gamma, p_y)
    f = lambda a: float(jkr_plastic_loading_work(a, E, R, Gamma, p_y)) - ke
    hi = 2.0 * lo
    while f(hi) <= 0.0:
        hi *= 2.0
    a_star = lo if ke == 0.0 else optimize.brentq(f, lo, hi, xtol=1e-15 * hi, rtol=1e-14)
    reb = jkr_plastic_rebound_energy(a_star, E, R, Gamma, p_y)
    return {"a_star": a_star, "R_p": jkr_plastic_unloading(a_star, E, R, Gamma, p_y)["R_p"],
            "rebound": reb, "e": math.sqrt(reb / ke) if reb > 0.0 and ke > 0.0 else 0.0}


def jkr_plastic_capture_velocity(E: float, R: float, m: float, Gamma: float,
                                 p_y: float) -> float:
    """Relative normal speed [m/s] below which jkr-plastic spheres stick: the speed whose
    loading radius a_star has zero rebound energy (:func:`jkr_plastic_rebound_energy`),
    found on the loading curve from the sphere touching at rest outwards. With
    p_y -> inf it is :func:`capture_velocity`."""
    _check(m=m, p_y=p_y)
    lo = _a_star_at_rest(E, R, Gamma, p_y)
    g = lambda a: jkr_plastic_rebound_energy(a, E, R, Gamma, p_y)
    if g(lo) >= 0.0:
        return 0.0
    hi = 1.5 * lo
    while g(hi) < 0.0:
        lo, hi = hi, 1.5 * hi
    a_c = optimize.brentq(g, lo, hi, xtol=1e-15 * hi, rtol=1e-14)
    return math.sqrt(2.0 * float(jkr_plastic_loading_work(a_c, E, R, Gamma, p_y)) / m)


def jkr_yield_velocity(E: float, R: float, m: float, Gamma: float, p_y: float) -> float:
    """Relative normal speed [m/s] at which an elastic JKR impact reaches the yield radius
    a_y = pi p_y R*/(2 E*) (Hertzian part of the centre pressure = p_y): sqrt(2 W(a_y)/m*)
    with :func:`jkr_work`; 0 when a sphere touching at rest already gets there (the
    adhesion alone pulls the contact past a_y; a_y < a0, the zero-load radius, is the
    static case). Always below the non-adhesive :func:`dem.contact.theory.plastic.yield_velocity`."""
    _check(m=m, p_y=p_y)
    a_y = math.pi * p_y * R / (2.0 * E)
    c = jkr_constants(E, R, Gamma)
    if a_y <= c["a0"]:
        return 0.0
    w = float(jkr_work(a_y, E, R, Gamma))
    return math.sqrt(2.0 * w / m) if w > 0.0 else 0.0


def yield_radius(E: float, R: float, p_y: float) -> float:
    """a_y = pi p_y R*/(2 E*) [m]: the contact radius at which the Hertzian part of the centre
    pressure, 2 E* a/(pi R*), reaches ``yield_pressure`` p_y [Pa] (the jkr-plastic criterion)."""
    _check(E=E, R=R, p_y=p_y)
    return math.pi * p_y * R / (2.0 * E)


def yield_pressure_from_radius(a_y: float, E: float, R: float) -> float:
    """``yield_pressure`` p_y = 2 E* a_y/(pi R*) [Pa] that makes a contact of reduced radius R*
    yield at contact radius a_y [m], e.g. a_y = r R_i for a yield-radius ratio r of particle
    radius R_i (LIGGGHTS ``yield_ratio``), or a_y = r a0 for a ratio to the zero-load JKR
    radius a0 = (9 pi Gamma R*^2/(2 E*))^(1/3)."""
    _check(a_y=a_y, E=E, R=R)
    return 2.0 * E * a_y / (math.pi * R)


def net_centre_pressure(a, E: float, R: float, Gamma: float):
    """Net JKR pressure at the centre of a contact of radius a [m]: Hertzian part minus the
    flat punch, 2 E* a/(pi R*) - sqrt(2 Gamma E*/(pi a)) [Pa]; it grows monotonically with a."""
    a = np.asarray(a, dtype=float)
    return 2.0 * E * a / (math.pi * R) - np.sqrt(2.0 * Gamma * E / (math.pi * a))


def yield_pressure_from_net_pressure(p_net: float, E: float, R: float, Gamma: float) -> float:
    """``yield_pressure`` [Pa] equivalent to a limit p_net [Pa] on the net JKR centre pressure
    (the form LIGGGHTS' ``thornton_ning`` uses): the radius a_y where
    :func:`net_centre_pressure` reaches p_net, then 2 E* a_y/(pi R*). Larger than p_net by
    sqrt(2 Gamma E*/(pi a_y))."""
    _check(E=E, R=R, Gamma=Gamma)
    a0 = jkr_constants(E, R, Gamma)["a0"]
    f = lambda a: float(net_centre_pressure(a, E, R, Gamma)) - p_net
    lo, hi = 1e-6 * a0, a0
    while f(hi) < 0.0:
        hi *= 2.0
    if f(lo) > 0.0:
        raise ValueError(f"p_net must exceed the net centre pressure at 1e-6 a0, got {p_net!r} Pa")
    a_y = optimize.brentq(f, lo, hi, xtol=1e-15 * hi, rtol=1e-14)
    return 2.0 * E * a_y / (math.pi * R)
