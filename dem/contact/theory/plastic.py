"""Elastic-perfectly plastic normal contact of spheres (Thornton 1997; Thornton & Ning 1998).

The contact pressure is Hertzian with a cut-off at the limiting pressure p_y (= c sigma_y,
2.4 <= c <= 3). The contact is elastic (Hertz) until the central pressure
p0 = 2 E* a / (pi R*) reaches p_y, i.e. until

    a_y = pi p_y R* / (2 E*),   alpha_y = a_y^2 / R* = R* (pi p_y / (2 E*))^2,
    N_y = (4/3) E* sqrt(R*) alpha_y^(3/2)   (= (2/3) pi p_y a_y^2).

Beyond it the force grows linearly, tangent to the Hertz curve at yield:

    N = N_y + pi p_y R* (alpha - alpha_y),   a^2 = R* alpha (the contact radius stays geometric).

Unloading from (alpha*, N*) is Hertzian with the larger radius of curvature R_p of the
flattened contact: with a*^2 = R* alpha* = (2 N* + N_y) / (2 pi p_y),

    R_p = 4 E* a*^3 / (3 N*) = (4 E* / (3 N*)) ((2 N* + N_y) / (2 pi p_y))^(3/2),
    N = (4/3) E* sqrt(R_p) (alpha - alpha_p)^(3/2),  alpha_p = alpha* - a*^2 / R_p,

alpha_p being the residual (plastic) overlap. The restitution coefficient follows from the
energy balance of one impact [derived here; it reproduces Thornton's 1997 expression].
"""
from __future__ import annotations

import math

import numpy as np


def _check_positive(**kw) -> None:
    for name, value in kw.items():
        if not (np.all(np.isfinite(value)) and np.all(np.asarray(value) > 0)):
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")


def yield_point(E: float, R: float, p_y: float) -> dict:
    """Onset of yield of a Hertz contact.

    E [Pa] reduced modulus E*, R [m] reduced radius R*, p_y [Pa] limiting contact pressure.
    Returns ``{"a_y" [m], "alpha_y" [m], "N_y" [N], "k_p" [N/m]}`` with k_p = pi p_y R*
    the plastic stiffness (equal to the Hertz stiffness 2 E* a_y at yield).
    """
    _check_positive(E=E, R=R, p_y=p_y)
    a_y = math.pi * p_y * R / (2.0 * E)
    alpha_y = a_y * a_y / R
    N_y = 4.0 / 3.0 * E * math.sqrt(R) * alpha_y ** 1.5
    return {"a_y": a_y, "alpha_y": alpha_y, "N_y": N_y, "k_p": math.pi * p_y * R}


def loading_force(alpha, E: float, R: float, p_y: float):
    """Normal force on first loading [N] at overlap alpha [m] (array or scalar, >= 0)."""
    y = yield_point(E, R, p_y)
    alpha = np.asarray(alpha, dtype=float)
    al = np.maximum(alpha, 0.0)
    hertz = 4.0 / 3.0 * E * math.sqrt(R) * al ** 1.5
    plastic = y["N_y"] + y["k_p"] * (al - y["alpha_y"])
    return np.where(al <= y["alpha_y"], hertz, plastic)


def unloading_state(alpha_max: float, E: float, R: float, p_y: float) -> dict:
    """Unloading curve parameters after loading to alpha_max [m].

    Returns ``{"N_max" [N], "R_p" [m], "alpha_p" [m], "a_max" [m]}``; for an elastic history
    (alpha_max <= alpha_y) R_p = R and alpha_p = 0.
    """
    y = yield_point(E, R, p_y)
    N_max = float(loading_force(alpha_max, E, R, p_y))
    a_max = math.sqrt(R * alpha_max)
    if alpha_max <= y["alpha_y"]:
        return {"N_max": N_max, "R_p": R, "alpha_p": 0.0, "a_max": a_max}
    R_p = 4.0 * E * a_max ** 3 / (3.0 * N_max)
    return {"N_max": N_max, "R_p": R_p, "alpha_p": alpha_max - a_max * a_max / R_p, "a_max": a_max}


def unloading_radius(N_max: float, E: float, R: float, p_y: float) -> float:
    """Thornton's closed form R_p = (4E*/(3N*)) ((2N* + N_y)/(2 pi p_y))^(3/2) [m]."""
    y = yield_point(E, R, p_y)
    if N_max <= y["N_y"]:
        return R
    return 4.0 * E / (3.0 * N_max) * ((2.0 * N_max + y["N_y"]) / (2.0 * math.pi * p_y)) ** 1.5


def unloading_force(alpha, alpha_max: float, E: float, R: float, p_y: float):
    """Force [N] on the unloading/reloading curve from alpha_max, at alpha <= alpha_max."""
    s = unloading_state(alpha_max, E, R, p_y)
    d = np.maximum(np.asarray(alpha, dtype=float) - s["alpha_p"], 0.0)
    return 4.0 / 3.0 * E * math.sqrt(s["R_p"]) * d ** 1.5


def yield_velocity(E: float, R: float, m: float, p_y: float) -> float:
    """Relative normal impact speed [m/s] at which yield just begins.

    (1/2) m* V_y^2 = (8/15) E* sqrt(R*) alpha_y^(5/2). For a sphere of density rho on a wall
    (m* = 4/3 pi rho R^3, R* = R) this is V_y = pi^2/sqrt(40) sqrt(p_y^5 / (rho E*^4))
    = 1.5605 sqrt(p_y^5/(rho E*^4)).
    """
    _check_positive(m=m)
    y = yield_point(E, R, p_y)
    w_y = 8.0 / 15.0 * E * math.sqrt(R) * y["alpha_y"] ** 2.5
    return math.sqrt(2.0 * w_y / m)


def restitution(v_ratio):
    """Thornton's (1997) normal restitution coefficient for V/V_y = ``v_ratio`` (>= 0).

    e = 1 for V <= V_y; above it
    e = (6 sqrt(3)/5)^(1/2) [1 - u^2/6]^(1/2) [u / (u + 2 sqrt(6/5 - u^2/5))]^(1/4), u = V_y/V.
    """
    r = np.asarray(v_ratio, dtype=float)
    if np.any(~np.isfinite(r)) or np.any(r < 0):
        raise ValueError(f"v_ratio must be finite and >= 0, got {v_ratio!r}")
    u = 1.0 / np.maximum(r, 1.0)
    e = (np.sqrt(6.0 * math.sqrt(3.0) / 5.0) * np.sqrt(1.0 - u * u / 6.0)
         * (u / (u + 2.0 * np.sqrt(6.0 / 5.0 - u * u / 5.0))) ** 0.25)
    return np.where(r <= 1.0, 1.0, e)


def impact(v: float, E: float, R: float, m: float, p_y: float) -> dict:
    """Peak state and rebound of a normal impact at relative speed v [m/s].

    Energy balance: (1/2) m* v^2 = work of the loading curve up to alpha*; rebound energy =
    work of the unloading curve = (2/5) N* (alpha* - alpha_p). Returns ``{"alpha_max",
    "N_max", "R_p", "alpha_p", "e"}``; e = sqrt(rebound / initial kinetic energy).
    """
    _check_positive(v=v)
    y = yield_point(E, R, p_y)
    ke = 0.5 * m * v * v
    w_y = 0.4 * y["N_y"] * y["alpha_y"]
    if ke <= w_y:
        alpha_max = (15.0 * m * v * v / (16.0 * E * math.sqrt(R))) ** 0.4
        return {"alpha_max": alpha_max, "N_max": float(loading_force(alpha_max, E, R, p_y)),
                "R_p": R, "alpha_p": 0.0, "e": 1.0}
    # plastic work (N*^2 - N_y^2) / (2 k_p) takes the rest of the kinetic energy
    N_max = math.sqrt(y["N_y"] ** 2 + 2.0 * y["k_p"] * (ke - w_y))
    alpha_max = y["alpha_y"] + (N_max - y["N_y"]) / y["k_p"]
    s = unloading_state(alpha_max, E, R, p_y)
    rebound = 0.4 * N_max * (alpha_max - s["alpha_p"])
    return {"alpha_max": alpha_max, "N_max": N_max, "R_p": s["R_p"], "alpha_p": s["alpha_p"],
            "e": math.sqrt(rebound / ke)}
