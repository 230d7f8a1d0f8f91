"""Velocity-Verlet kicks and drift, and the fixed-order gather of per-pair force buffers.

Half kick of length h with the implicit fluid drag beta (u - v):
    v' = (v + h/m (F + beta u)) / (1 + h beta / m)     (backward Euler in the drag only)
    omega' = omega + h T / I
The drag impulse of the kick, h beta (u - v'), is added to imp (n,3) [N s]: the exact momentum
the drag gave the particle in the discrete scheme, which the fluid must receive.
"""
import math

import numpy as np
from numba import njit, prange

from dem.kernels.layout import BUF_FX, BUF_FY, BUF_FZ, BUF_NFX, BUF_NFY, BUF_NFZ, BUF_S


@njit(cache=True, inline="always")
def _kick_velocity(v, i, force, beta, u, has_implicit, imp, h, m):
    """Half kick of particle i's velocity over h [s] (drag beta implicit, see above)."""
    if has_implicit:
        b = beta[i]
        den = 1.0 + h * b / m
        for a in range(3):
            v[i, a] = (v[i, a] + h / m * (force[i, a] + b * u[i, a])) / den
            imp[i, a] += h * b * (u[i, a] - v[i, a])
    else:
        for a in range(3):
            v[i, a] += h / m * force[i, a]


@njit(parallel=True, cache=True)
def kick_drift(x, v, omega, force, torque, mass, inertia, beta, u, has_implicit, imp, h, dt, x_build,
               lo, per, disp):
    """First half kick, drift, periodic wrap; disp[i] = particle i's displacement since the last
    neighbour build [m] (periodic axes by minimum image); returns the largest."""
    n = x.shape[0]
    for i in prange(n):
        m = mass[i]
        _kick_velocity(v, i, force, beta, u, has_implicit, imp, h, m)
        hi = h / inertia[i]
        d2 = 0.0
        for a in range(3):
            omega[i, a] += hi * torque[i, a]
            xa = x[i, a] + dt * v[i, a]
            L = per[a]
            dd = xa - x_build[i, a]
            if L > 0.0:
                if xa < lo[a] or xa >= lo[a] + L:
                    xa -= L * math.floor((xa - lo[a]) / L)
                    if xa >= lo[a] + L:
                        xa = lo[a]
                dd -= L * math.floor(dd / L + 0.5)
            x[i, a] = xa
            d2 += dd * dd
        disp[i] = math.sqrt(d2)
    dmax = 0.0
    for i in range(n):
        if disp[i] > dmax:
            dmax = disp[i]
    return dmax


@njit(parallel=True, cache=True)
def gather_kick(force, torque, v, omega, mass, inertia, radius, ptr, idx, out, wptr, wout,
                gravity, ext, beta, u, has_implicit, imp, h, do_kick):
    """Sum the pair and wall buffers of each particle in its fixed order, add gravity and the
    external force, then (do_kick) the second half kick."""
    n = v.shape[0]
    for i in prange(n):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        r = radius[i]
        for q in range(ptr[i], ptr[i + 1]):
            k = idx[q]
            if k >= 0:
                fx += out[k, BUF_FX]
                fy += out[k, BUF_FY]
                fz += out[k, BUF_FZ]
            else:
                k = -1 - k
                fx -= out[k, BUF_FX]
                fy -= out[k, BUF_FY]
                fz -= out[k, BUF_FZ]
            # the buffer holds n x F_t, the same for both particles: the torque sign is too
            arm = out[k, BUF_S] * r
            tx -= arm * out[k, BUF_NFX]
            ty -= arm * out[k, BUF_NFY]
            tz -= arm * out[k, BUF_NFZ]
        for k in range(wptr[i], wptr[i + 1]):
            fx += wout[k, BUF_FX]
            fy += wout[k, BUF_FY]
            fz += wout[k, BUF_FZ]
            arm = wout[k, BUF_S] * r
            tx -= arm * wout[k, BUF_NFX]
            ty -= arm * wout[k, BUF_NFY]
            tz -= arm * wout[k, BUF_NFZ]
        m = mass[i]
        force[i, 0] = fx + m * gravity[0] + ext[i, 0]
        force[i, 1] = fy + m * gravity[1] + ext[i, 1]
        force[i, 2] = fz + m * gravity[2] + ext[i, 2]
        torque[i, 0] = tx
        torque[i, 1] = ty
        torque[i, 2] = tz
        if do_kick:
            _kick_velocity(v, i, force, beta, u, has_implicit, imp, h, m)
            hi = h / inertia[i]
            omega[i, 0] += hi * tx
            omega[i, 1] += hi * ty
            omega[i, 2] += hi * tz
