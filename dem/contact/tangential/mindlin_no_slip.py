"""Mindlin no-slip tangential spring k_t = 8 G* a, incremental, with the Coulomb limit mu N.

The spring load rotates with the contact plane (tangent_project). This is the tangential law
of most Hertz-Mindlin codes (LIGGGHTS' hertz/tangential history is of this family).
"""
import math

from dem.contact.registry import ContactLaw, register


def mindlin_no_slip_tangential(dsx, dsy, dsz, nx, ny, nz, fn, fn_el, a, Rs, ms, dt, pp, h):
    Sx, Sy, Sz = tangent_project(h[H_ns_sx], h[H_ns_sy], h[H_ns_sz], nx, ny, nz)
    kt = 8.0 * pp[P_Gstar] * a
    Sx += kt * dsx
    Sy += kt * dsy
    Sz += kt * dsz
    lim = pp[P_friction] * (fn_el if fn_el > 0.0 else 0.0)
    S = math.sqrt(Sx * Sx + Sy * Sy + Sz * Sz)
    if S > lim:
        f = lim / S
        Sx *= f
        Sy *= f
        Sz *= f
    h[H_ns_sx] = Sx
    h[H_ns_sy] = Sy
    h[H_ns_sz] = Sz
    return -Sx, -Sy, -Sz


register(ContactLaw(slot="tangential", name="mindlin-no-slip", kernel=mindlin_no_slip_tangential,
                    params=("friction", "Gstar"), history=("ns_sx", "ns_sy", "ns_sz"),
                    doc="no-slip Mindlin spring with Coulomb cap"))
