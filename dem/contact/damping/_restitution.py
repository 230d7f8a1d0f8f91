"""Restitution of a damped Hertz impact and its inversion (set-up time only, scipy).

With a dashpot force c_d sqrt(m* k_n) v_n (k_n = 2 E* a the Hertz tangent stiffness) the
impact in units of the peak Hertz scales is  xi'' = -xi^(3/2) - c xi^(1/4) xi',  xi(0) = 0,
xi'(0) = 1, so the restitution e(c) does not depend on the impact speed, the sizes or the
materials. ``clip=True`` ends the contact when the total force reaches zero (no tension: the
Thornton et al. 2013 form); ``clip=False`` integrates until the overlap is zero (Tsuji et
al. 1992 allow a small tension at the end). The Thornton form uses c = 2 sqrt(3/2) gamma.
"""
from __future__ import annotations

import math
from functools import lru_cache


# Thornton, Cummins & Cleary (2013): gamma(e) = sqrt(1/(1 - (1+e)^2 exp(A(e))) - 1)
THORNTON_H = (-6.918798, -16.41105, 146.8049, -796.4559, 2928.711, -7206.864, 11494.29,
              -11342.18, 6276.757, -1489.915)
POLY_MAX_E = 0.95


def thornton_gamma_polynomial(e: float) -> float:
    """Thornton et al. 2013 fit gamma(e) [-], intended for 0 < e <= 0.95."""
    acc = 0.0
    for hk in reversed(THORNTON_H):
        acc = hk + e * acc
    A = e * acc
    return math.sqrt(1.0 / (1.0 - (1.0 + e) ** 2 * math.exp(A)) - 1.0)


def restitution_of(c: float, clip: bool) -> float:
    """Restitution coefficient of the scaled damped Hertz impact with dashpot constant c."""
    if c <= 0.0:
        return 1.0
    from scipy.integrate import solve_ivp    # imported here: it costs ~1 s at start-up

    def rhs(t, y):
        xi = max(y[0], 0.0)
        f = xi ** 1.5 + c * xi ** 0.25 * y[1]
        if clip and f < 0.0:
            f = 0.0
        return (y[1], -f)

    def out(t, y):
        return y[0]
    out.terminal, out.direction = True, -1
    events = [out]
    if clip:
        def tension(t, y):
            xi = max(y[0], 0.0)
            return xi ** 1.5 + c * xi ** 0.25 * y[1] if t > 1e-6 else 1.0
        tension.terminal, tension.direction = True, -1
        events.append(tension)
    # start slightly inside (xi^(1/4) is singular at 0); the lost impulse is O(t0^2.5)
    t0 = 1e-7
    sol = solve_ivp(rhs, (t0, 50.0), (t0, 1.0), method="DOP853", rtol=1e-11, atol=1e-14,
                    events=events)
    first = None
    for t_ev, y_ev in zip(sol.t_events, sol.y_events):
        if len(t_ev) and (first is None or t_ev[0] < first[0]):
            first = (t_ev[0], y_ev[0])
    if first is None:
        raise RuntimeError("restitution integration did not end")
    return float(-first[1][1])


@lru_cache(maxsize=256)
def dashpot_constant(e: float, clip: bool) -> float:
    """The c giving restitution e (numerical inversion of :func:`restitution_of`)."""
    if not 0.0 < e <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {e}")
    if e == 1.0:
        return 0.0
    from scipy.optimize import brentq
    hi = 1.0
    while restitution_of(hi, clip) > e:
        hi *= 2.0
        if hi > 1e4:
            raise ValueError(f"restitution {e} is too small to reach by damping")
    return brentq(lambda c: restitution_of(c, clip) - e, 0.0, hi, xtol=1e-12, rtol=1e-12)


def thornton_gamma(e: float) -> float:
    """gamma for the Thornton 2013 damping: their polynomial for e <= 0.95, exact above."""
    if not 0.0 < e <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {e}")
    if e <= POLY_MAX_E:
        return thornton_gamma_polynomial(e)
    return dashpot_constant(e, True) / (2.0 * math.sqrt(1.5))
