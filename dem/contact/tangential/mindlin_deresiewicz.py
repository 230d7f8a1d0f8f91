"""Mindlin-Deresiewicz tangential force as Thornton, Cummins & Cleary implement it (Thornton
& Yin 1991; Thornton 1999; Thornton, Cummins & Cleary 2011, Powder Technol. 210:189; 2013,
Powder Technol. 233:30).

The tangential load S (the spring load, S = -F_t on particle 1) is a vector in the contact
plane. Each step works on its magnitude T and its current direction u = S/|S| (u is taken
along the first displacement increment when S = 0), so a curved tangential path (spin, 3-D
impacts) is loaded with the microslip of the load the contact actually carries:

1. a falling normal force (dN < 0) shrinks the contact: the stored load and the turning-point
   loads are scaled with the contact radius, S <- S a/a_prev, T*, T** <- (a/a_prev) T*, T**
   (the ratio is capped at 1: with a damped normal force N can fall while a still grows,
   between the force peak and the overlap peak), and dN enters nothing else;
2. the increment along u, d = ds.u, follows the loading (k = 0), unloading (1) and reloading
   (2) branches,

       dT = 8 G* a theta_k d + (-1)^k mu dN+ (1 - theta_k)
       theta_0^3 = 1 - (T + mu dN+) / (mu N)
       theta_1^3 = 1 - (T* - T + 2 mu dN+) / (2 mu N)
       theta_2^3 = 1 - (T - T** + 2 mu dN+) / (2 mu N)

   with dN+ = max(dN, 0); theta = 1 ("no microslip") only where Mindlin & Deresiewicz allow
   it: dN > 0 and |8 G* a d| <= mu dN. In the other steps of a rising normal force the
   turning points move with it, T* <- T* + mu dN, T** <- T** - mu dN; a step without microslip
   leaves them (and the slip they stand for) in place: shifting them there would leave a
   reversal at a small load with |T* - T| ~ mu (N - N_turn) >> |T| and so microslip that no
   slip caused, and the law would not reduce to the no-slip spring (with the scaling of 1)
   as the slip vanishes. Reversal (d < 0 in loading) opens unloading at T* = T, a new reversal
   reloading at T** = T; reloading rejoins loading at T >= T*, unloading past -T* becomes
   loading in the opposite sense (Masing). While unloading runs through T = 0 the load changes
   sense: the sign s kept in history measures T along the reversal axis (T = s |S|);
3. the displacement component normal to u turns S with the same stiffness 8 G* a theta
   (8 G* a once the load is fully mobilised, theta = 0, so that a sliding load turns with
   the slip instead of keeping its direction);
4. Coulomb limit |S| <= mu N (gross sliding resets to loading along S).

N is the total normal force (elastic + damping: the force the contact carries, so that in
gross sliding the friction impulse is mu times the normal impulse, as Coulomb's law and the
rigid-body solution require; plus the attraction of a liquid bridge, the load friction acts on
for every tangential law) and dN its increment over the step.
History: spring load vector (3), T*, T**, s (k + 1), N and a of the previous step.
"""
import math

from dem.contact.registry import ContactLaw, register


def mindlin_deresiewicz_tangential(dsx, dsy, dsz, nx, ny, nz, fn, fn_el, a, Rs, ms, dt, pp, h):
    mu = pp[P_friction]
    N = fn if fn > 0.0 else 0.0
    dN = N - h[H_md_n]
    h[H_md_n] = N
    Sx, Sy, Sz = tangent_project(h[H_md_sx], h[H_md_sy], h[H_md_sz], nx, ny, nz)
    Ts = h[H_md_tstar]
    Tss = h[H_md_tstar2]
    a0 = h[H_md_a]
    # the stiffness at the step's mid-point contact radius (second order in dt while a grows);
    # while the load is scaled with a, 8 G* a ds at the new radius integrates T/a exactly
    am = 0.5 * (a + a0)
    if dN < 0.0:
        if a < a0:
            am = a
            r = a / a0
            Sx *= r
            Sy *= r
            Sz *= r
            Ts *= r
            Tss *= r
        dN = 0.0
    h[H_md_a] = a
    muN = mu * N
    if muN <= 0.0:
        h[H_md_sx] = 0.0
        h[H_md_sy] = 0.0
        h[H_md_sz] = 0.0
        h[H_md_k] = 0.0
        return 0.0, 0.0, 0.0
    ks = h[H_md_k]
    S2 = Sx * Sx + Sy * Sy + Sz * Sz
    if S2 > 0.0:
        k = int(abs(ks)) - 1 if ks != 0.0 else 0
        T = math.sqrt(S2)
        f = 1.0 / T
        if ks < 0.0:
            f = -f
            T = -T
        ux = Sx * f
        uy = Sy * f
        uz = Sz * f
    else:
        dd = dsx * dsx + dsy * dsy + dsz * dsz
        if dd == 0.0:
            h[H_md_sx] = 0.0
            h[H_md_sy] = 0.0
            h[H_md_sz] = 0.0
            h[H_md_k] = 0.0
            return 0.0, 0.0, 0.0
        f = 1.0 / math.sqrt(dd)
        ux = dsx * f
        uy = dsy * f
        uz = dsz * f
        T = 0.0
        k = 0
    d = dsx * ux + dsy * uy + dsz * uz
    if k == 0 and d < 0.0:
        k = 1
        Ts = T
    elif k == 1 and d > 0.0:
        k = 2
        Tss = T
    elif k == 2 and d < 0.0:
        k = 1
        Ts = T
    kt0 = 8.0 * pp[P_Gstar] * am
    mdN = mu * dN
    if dN > 0.0 and abs(kt0 * d) <= mdN:
        th = 1.0
    else:
        Ts += mdN
        Tss -= mdN
        if k == 0:
            th3 = 1.0 - (T + mdN) / muN
        elif k == 1:
            th3 = 1.0 - (Ts - T + 2.0 * mdN) / (2.0 * muN)
        else:
            th3 = 1.0 - (T - Tss + 2.0 * mdN) / (2.0 * muN)
        if th3 <= 0.0:
            th = 0.0
        elif th3 >= 1.0:
            th = 1.0
        else:
            # the engine's inlined cube root (dem/kernels/cube_root.py): cheaper than pow
            # or the C library's cbrt, and better rounded than that cbrt
            th = cube_root(th3)
    kt = kt0 * th
    # a fully mobilised load (theta = 0) turns with the slip: the sideways part of the
    # increment takes the elastic stiffness and the Coulomb limit returns |S| to mu N
    kp = kt if th > 0.0 else kt0
    if k == 1:
        T += kt * d - mdN * (1.0 - th)
    else:
        T += kt * d + mdN * (1.0 - th)
    if k == 2 and T >= Ts:
        k = 0
    elif k == 1 and T <= -Ts:
        k = 0
        ux = -ux
        uy = -uy
        uz = -uz
        d = -d
        T = -T
    Sx = T * ux + kp * (dsx - d * ux)
    Sy = T * uy + kp * (dsy - d * uy)
    Sz = T * uz + kp * (dsz - d * uz)
    S2 = Sx * Sx + Sy * Sy + Sz * Sz
    if S2 > muN * muN:
        f = muN / math.sqrt(S2)
        Sx *= f
        Sy *= f
        Sz *= f
        k = 0
        T = 1.0                                   # loading along S itself
    h[H_md_sx] = Sx
    h[H_md_sy] = Sy
    h[H_md_sz] = Sz
    h[H_md_tstar] = Ts
    h[H_md_tstar2] = Tss
    # T < 0: unloading has run through zero, so S now points against the reversal axis
    h[H_md_k] = float(k + 1) if T >= 0.0 else -float(k + 1)
    return -Sx, -Sy, -Sz


register(ContactLaw(slot="tangential", name="mindlin-deresiewicz",
                    kernel=mindlin_deresiewicz_tangential, params=("friction", "Gstar"),
                    history=("md_sx", "md_sy", "md_sz", "md_tstar", "md_tstar2", "md_k",
                             "md_n", "md_a"),
                    doc="Mindlin-Deresiewicz after Thornton, Cummins & Cleary (2011, 2013)"))
