"""Drag laws: per-particle drag coefficients beta_i [kg/s] with F_drag,i = beta_i (u - v_i).

Every law returns the coefficient of the drag *as it enters the pressure-gradient-force
formulation* (PGF, "model A", Kafui, Thornton & Adams 2002): the part of the fluid force on a
particle other than -V grad p and V div tau. The fluid-density-buoyancy formulation (FDB,
"model B") must use beta / eps to give the same fixed-bed pressure drop (see coupler/forces.py
and docs/coupling.md).

Laws (select by name through :func:`get_drag`):

``di-felice``
    Di Felice (1994) as the seed writes it (Kafui et al. 2002):
    f_d = 1/2 C_D rho_f pi d^2/4 eps^2 |u - v| (u - v) eps^-(chi+1),
    C_D = (0.63 + 4.8 / sqrt(Re))^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),
    Re = rho_f d eps |u - v| / mu. f_d is the *total* fluid-particle force of the
    correlation; the seed's particle equation uses eps f_d next to -V grad p, so the PGF
    coefficient returned here is beta = eps f_d / (u - v) = eps^(2-chi) 1/2 C_D |u-v| rho_f pi d^2/4.
``gidaspow``
    Ergun (eps < 0.8) / Wen & Yu (eps >= 0.8), the two-fluid-model form
    beta_vol [kg m^-3 s^-1] per unit mixture volume, per particle beta = beta_vol V_p / (1 - eps).
``beetstra``
    Beetstra, van der Hoef & Kuipers (2007, AIChE J 53:489): beta = 3 pi mu d eps F(phi, Re),
    phi = 1 - eps, Re = rho_f d eps |u - v| / mu [recalled, see docs/coupling.md].

All arguments are per-particle arrays (or scalars broadcast to them) in SI units:
d [m], eps [-] in (0, 1], w = |u - v| [m/s], rho_f [kg/m^3], mu [Pa s].
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _di_felice_beta(d, eps, w, rho_f, mu, out):
    # Written through C_D |w| = (0.63 sqrt|w| + 4.8 sqrt(mu / (rho_f d eps)))^2 so that beta stays
    # finite (the Stokes-like limit) as |w| -> 0, where Re -> 0 and chi -> 3.7.
    for i in range(d.shape[0]):
        re = rho_f * d[i] * eps[i] * w[i] / mu
        if re > 0.0:
            lg = 1.5 - math.log10(re)
            chi = 3.7 - 0.65 * math.exp(-0.5 * lg * lg)
        else:
            chi = 3.7
        s = 0.63 * math.sqrt(w[i]) + 4.8 * math.sqrt(mu / (rho_f * d[i] * eps[i]))
        out[i] = 0.5 * s * s * rho_f * math.pi * d[i] * d[i] / 4.0 * eps[i] ** (2.0 - chi)


@njit(cache=True)
def _gidaspow_beta(d, eps, w, rho_f, mu, out):
    for i in range(d.shape[0]):
        e = eps[i]
        phi = 1.0 - e
        vp = math.pi * d[i] ** 3 / 6.0
        if e < 0.8:
            # beta_vol V_p / phi, with the phi^2 and phi of Ergun divided through (finite at phi -> 0)
            out[i] = vp * (150.0 * mu * phi / (e * d[i] * d[i]) + 1.75 * rho_f * w[i] / d[i])
        else:
            re = rho_f * d[i] * e * w[i] / mu
            # C_D |w| as one expression so that |w| -> 0 gives the Stokes limit 24 mu/(rho d eps)
            if re < 1000.0:
                cdw = 24.0 * mu / (rho_f * d[i] * e) * (1.0 + 0.15 * re ** 0.687)
            else:
                cdw = 0.44 * w[i]
            out[i] = 0.125 * math.pi * d[i] * d[i] * cdw * rho_f * e ** (-1.65)


@njit(cache=True)
def _beetstra_beta(d, eps, w, rho_f, mu, out):
    for i in range(d.shape[0]):
        e = eps[i]
        phi = 1.0 - e
        re = rho_f * d[i] * e * w[i] / mu
        f = 10.0 * phi / (e * e) + e * e * (1.0 + 1.5 * math.sqrt(phi))
        if re > 0.0:
            num = 1.0 / e + 3.0 * phi * e + 8.4 * re ** (-0.343)
            den = 1.0 + 10.0 ** (3.0 * phi) * re ** (-(1.0 + 4.0 * phi) / 2.0)
            f += 0.413 * re / (24.0 * e * e) * num / den
        out[i] = 3.0 * math.pi * mu * d[i] * e * f


def di_felice_force(d, eps, w_vec, rho_f, mu):
    """The seed's f_d (Di Felice 1994) [N], ndarray(float, shape=(n,3)), written out literally.

    Used as the hand-check of :func:`beta` for ``di-felice``: f_d = beta_PGF (u - v) / eps.
    ``w_vec`` = u - v, ndarray(float, shape=(n,3)) [m/s].
    """
    d = np.asarray(d, float)
    eps = np.asarray(eps, float)
    w_vec = np.asarray(w_vec, float)
    w = np.linalg.norm(w_vec, axis=1)
    re = rho_f * d * eps * w / mu
    cd = (0.63 + 4.8 / np.sqrt(re)) ** 2
    chi = 3.7 - 0.65 * np.exp(-((1.5 - np.log10(re)) ** 2) / 2.0)
    mag = 0.5 * cd * rho_f * np.pi * d**2 / 4.0 * eps**2 * w * eps ** (-(chi + 1.0))
    return mag[:, None] * w_vec


_LAWS = {"di-felice": _di_felice_beta, "gidaspow": _gidaspow_beta, "beetstra": _beetstra_beta}
DRAG_LAWS = tuple(_LAWS)


def get_drag(name: str):
    """The kernel of drag law ``name`` (one of :data:`DRAG_LAWS`, case-insensitive)."""
    key = str(name).strip().lower().replace("_", "-").replace(" ", "-")
    key = {"difelice": "di-felice", "ergun-wen-yu": "gidaspow", "wen-yu-ergun": "gidaspow"}.get(key, key)
    if key not in _LAWS:
        raise ValueError(f"drag law {name!r} unknown; allowed: {', '.join(DRAG_LAWS)}")
    return _LAWS[key]


def beta(name: str, d, eps, w, rho_f: float, mu: float) -> np.ndarray:
    """Per-particle PGF drag coefficient beta [kg/s], ndarray(float, shape=(n,)).

    d [m] (>0), eps [-] in (0, 1], w = |u - v| [m/s] (>= 0): arrays of one length or scalars;
    rho_f [kg/m^3] > 0, mu [Pa s] > 0.
    """
    kern = get_drag(name)
    if not (rho_f > 0 and math.isfinite(rho_f)):
        raise ValueError(f"rho_f = {rho_f} must be finite and > 0 [kg/m^3]")
    if not (mu > 0 and math.isfinite(mu)):
        raise ValueError(f"mu = {mu} must be finite and > 0 [Pa s]")
    d, eps, w = np.broadcast_arrays(np.atleast_1d(np.asarray(d, float)),
                                    np.atleast_1d(np.asarray(eps, float)),
                                    np.atleast_1d(np.asarray(w, float)))
    if not np.all(d > 0):
        raise ValueError("particle diameter d must be > 0 [m]")
    if not np.all((eps > 0) & (eps <= 1)):
        raise ValueError("void fraction eps must lie in (0, 1]")
    if not np.all((w >= 0) & np.isfinite(w)):
        raise ValueError("slip speed |u - v| must be finite and >= 0 [m/s]")
    out = np.empty(d.shape[0])
    kern(np.ascontiguousarray(d), np.ascontiguousarray(eps), np.ascontiguousarray(w),
         float(rho_f), float(mu), out)
    return out
