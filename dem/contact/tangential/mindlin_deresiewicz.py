"""Mindlin-Deresiewicz tangential force as Thornton implements it (Thornton & Yin 1991;
Thornton 1999; Thornton, Cummins & Cleary 2011, 2013).

The tangential load T (the force that particle 2 exerts against the slip of 1, here the
spring load S = -F_t on 1) follows, per step, along the loading axis u (the direction of the
first tangential displacement, turned with the contact plane):

    dT = 8 G* a theta_k d + (-1)^k mu dN (1 - theta_k)      k = 0 loading, 1 unloading, 2 reloading
    theta_0^3 = 1 - (T + mu dN) / (mu N)
    theta_1^3 = 1 - (T* - T + 2 mu dN) / (2 mu N)
    theta_2^3 = 1 - (T - T** + 2 mu dN) / (2 mu N)

with d the displacement increment along u, N the total normal force (elastic + damping: the
force the contact actually carries, so that in gross sliding the friction impulse is mu times
the normal impulse, as Coulomb's law and the rigid-body solution require), dN its increment
over the step, and T*, T** the turning-point loads where unloading and reloading began
(shifted by +mu dN and -mu dN as N changes). theta = 1 when the change of the normal force
dominates the tangential increment (|8 G* a d| < mu |dN|): without this for dN < 0 the
shifted turning points (|T* - T| ~ mu |N - N_turn| >> |T| after a reversal of a small
tangential load) drive theta below 1 and the mu dN (1 - theta) term injects a tangential
force unrelated to the slip, so the law would not reduce to the no-slip spring as the slip
vanishes (chung-ooi-4/5: Psi2/Psi1 = -2.0 instead of +0.95 at Psi1 = 0.002). Reloading
rejoins loading at T >= T*; unloading past -T* becomes loading in the opposite sense (Masing). The displacement component normal to u is carried
with the same stiffness 8 G* a theta. Coulomb limit |T| <= mu N (full sliding).
History: spring load vector (3), loading axis (3), T*, T**, k, N of the previous step.
"""
import math

import numpy as np

from dem.contact.registry import ContactLaw, register


def mindlin_deresiewicz_tangential(dsx, dsy, dsz, nx, ny, nz, fn, fn_el, a, Rs, ms, dt, pp, h):
    mu = pp[P_friction]
    N = fn if fn > 0.0 else 0.0
    dN = N - h[H_md_n]
    h[H_md_n] = N
    Sx, Sy, Sz = tangent_project(h[H_md_sx], h[H_md_sy], h[H_md_sz], nx, ny, nz)
    # the loading axis is a unit vector: project it into the contact plane and renormalise
    ux = h[H_md_ux]
    uy = h[H_md_uy]
    uz = h[H_md_uz]
    c = ux * nx + uy * ny + uz * nz
    ux -= c * nx
    uy -= c * ny
    uz -= c * nz
    un = math.sqrt(ux * ux + uy * uy + uz * uz)
    if un > 0.0:
        un = 1.0 / un
        ux *= un
        uy *= un
        uz *= un
    else:
        dn = math.sqrt(dsx * dsx + dsy * dsy + dsz * dsz)
        if dn == 0.0:
            h[H_md_sx] = Sx
            h[H_md_sy] = Sy
            h[H_md_sz] = Sz
            return -Sx, -Sy, -Sz
        ux = dsx / dn
        uy = dsy / dn
        uz = dsz / dn
    T = Sx * ux + Sy * uy + Sz * uz
    px = Sx - T * ux
    py = Sy - T * uy
    pz = Sz - T * uz
    d = dsx * ux + dsy * uy + dsz * uz
    dpx = dsx - d * ux
    dpy = dsy - d * uy
    dpz = dsz - d * uz
    k = int(h[H_md_k])
    Ts = h[H_md_tstar] + mu * dN
    Tss = h[H_md_tstar2] - mu * dN
    if k == 0 and d < 0.0:
        k = 1
        Ts = T
    elif k == 1 and d > 0.0:
        k = 2
        Tss = T
    elif k == 2 and d < 0.0:
        k = 1
        Ts = T
    muN = mu * N
    if muN <= 0.0:
        h[H_md_sx] = 0.0
        h[H_md_sy] = 0.0
        h[H_md_sz] = 0.0
        h[H_md_k] = 0.0
        h[H_md_ux] = ux
        h[H_md_uy] = uy
        h[H_md_uz] = uz
        return 0.0, 0.0, 0.0
    kt0 = 8.0 * pp[P_Gstar] * a
    if abs(kt0 * d) < mu * abs(dN):
        th = 1.0
    else:
        if k == 0:
            th3 = 1.0 - (T + mu * dN) / muN
        elif k == 1:
            th3 = 1.0 - (Ts - T + 2.0 * mu * dN) / (2.0 * muN)
        else:
            th3 = 1.0 - (T - Tss + 2.0 * mu * dN) / (2.0 * muN)
        if th3 <= 0.0:
            th = 0.0
        elif th3 >= 1.0:
            th = 1.0
        else:
            # a true cube root: cheaper than pow and correctly rounded more often (numba
            # compiles no math.cbrt)
            th = np.cbrt(th3)
    kt = kt0 * th
    if k == 1:
        T += kt * d - mu * dN * (1.0 - th)
    else:
        T += kt * d + mu * dN * (1.0 - th)
    if k == 2 and T >= Ts:
        k = 0
    elif k == 1 and T <= -Ts:
        k = 0
        ux = -ux
        uy = -uy
        uz = -uz
        T = -T
    px += kt * dpx
    py += kt * dpy
    pz += kt * dpz
    Sx = T * ux + px
    Sy = T * uy + py
    Sz = T * uz + pz
    S = math.sqrt(Sx * Sx + Sy * Sy + Sz * Sz)
    if S > muN:
        f = muN / S
        Sx *= f
        Sy *= f
        Sz *= f
        T = Sx * ux + Sy * uy + Sz * uz
        if T < 0.0:
            ux = -ux
            uy = -uy
            uz = -uz
        k = 0
    h[H_md_sx] = Sx
    h[H_md_sy] = Sy
    h[H_md_sz] = Sz
    h[H_md_ux] = ux
    h[H_md_uy] = uy
    h[H_md_uz] = uz
    h[H_md_tstar] = Ts
    h[H_md_tstar2] = Tss
    h[H_md_k] = float(k)
    return -Sx, -Sy, -Sz


register(ContactLaw(slot="tangential", name="mindlin-deresiewicz",
                    kernel=mindlin_deresiewicz_tangential, params=("friction", "Gstar"),
                    history=("md_sx", "md_sy", "md_sz", "md_ux", "md_uy", "md_uz",
                             "md_tstar", "md_tstar2", "md_k", "md_n"),
                    doc="Mindlin-Deresiewicz after Thornton"))
