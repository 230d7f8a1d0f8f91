"""Linear tangential spring k_t = tangential_ratio * k_n (default 2/7) with the Coulomb limit.

For the linear-spring-dashpot model; k_t/k_n = 2/7 gives equal normal and tangential
oscillation periods for solid spheres. The spring load rotates with the contact plane.
"""
import math

from dem.contact.registry import ContactLaw, register


def linear_coulomb_tangential(dsx, dsy, dsz, nx, ny, nz, fn, fn_el, a, Rs, ms, dt, pp, h):
    Sx, Sy, Sz = tangent_project(h[H_lc_sx], h[H_lc_sy], h[H_lc_sz], nx, ny, nz)
    kt = pp[P_tangential_ratio] * pp[P_stiffness]
    Sx += kt * dsx
    Sy += kt * dsy
    Sz += kt * dsz
    lim = pp[P_friction] * (fn if fn > 0.0 else 0.0)
    S = math.sqrt(Sx * Sx + Sy * Sy + Sz * Sz)
    if S > lim:
        f = lim / S
        Sx *= f
        Sy *= f
        Sz *= f
    h[H_lc_sx] = Sx
    h[H_lc_sy] = Sy
    h[H_lc_sz] = Sz
    return -Sx, -Sy, -Sz


def _derive(p, ctx):
    r = p["tangential_ratio"]
    if not r >= 0.0:
        raise ValueError(f"tangential_ratio must be >= 0, got {r}")
    if p.get("stiffness") is None:
        raise ValueError("tangential 'linear-coulomb' needs a normal law with 'stiffness'")
    return {}


register(ContactLaw(slot="tangential", name="linear-coulomb", kernel=linear_coulomb_tangential,
                    params=("friction", "stiffness", "tangential_ratio"),
                    history=("lc_sx", "lc_sy", "lc_sz"), defaults={"tangential_ratio": 2.0 / 7.0},
                    derive=_derive, doc="linear tangential spring with Coulomb cap"))
