"""Exact volume of a sphere inside an axis-aligned box (Numba kernels over floats only).

The building block is W(a, b, c; R) = |{x^2+y^2+z^2 <= R^2, 0<=x<=a, 0<=y<=b, 0<=z<=c}|
(a, b, c >= 0). Slicing at height z leaves a quarter disc of radius rho(z) = sqrt(R^2 - z^2)
cut by the rectangle [0,a] x [0,b], whose area is closed-form:

    A(rho) = b x1 + S(min(a, rho)) - S(x1),  x1 = min(a, sqrt(max(rho^2 - b^2, 0))),
    S(x) = (x sqrt(rho^2 - x^2) + rho^2 asin(x/rho)) / 2.

W = int_0^c A(rho(z)) dz. A is analytic between the three heights where rho crosses max(a,b),
min(a,b) and sqrt(a^2+b^2); on the outer two pieces A is ab or pi rho^2/4 and the integral is
closed-form; the two inner pieces are integrated by Gauss-Legendre after the substitution
z = z0 + L t^2 (3 - 2t), which makes the (z - z_b)^(1/2) and ^(3/2) behaviour at the piece ends
analytic in t, so the rule converges exponentially: 24 nodes give W to ~1e-15 relative
(checked against the closed forms of caps and slabs and against Monte Carlo in the tests).

The sphere-box volume follows from the signed cumulative function
C(x, y, z) = |sphere cap {X<=x, Y<=y, Z<=z}| (coordinates relative to the centre), since
1[X <= x] = 1[X <= 0] + sign(x) 1[X between 0 and x] and the sphere is symmetric in each axis;
a box volume is the 8-corner difference of C, so the volumes of adjacent boxes telescope and
their sum is the overlap with the union to rounding.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

_T, _WT = np.polynomial.legendre.leggauss(24)
_T = 0.5 * (_T + 1.0)
_WT = 0.5 * _WT
_G = _T * _T * (3.0 - 2.0 * _T)      # z = z0 + L g(t)
_DG = _WT * 6.0 * _T * (1.0 - _T)    # weight * g'(t)


@njit(cache=True, inline="always")
def _seg(x, rho, rho2):
    # int_0^x sqrt(rho^2 - s^2) ds; (rho - x)(rho + x) avoids the cancellation of rho2 - x^2
    if x >= rho:
        return 0.25 * math.pi * rho2
    return 0.5 * (x * math.sqrt((rho - x) * (rho + x)) + rho2 * math.asin(x / rho))


@njit(cache=True)
def quarter_disc_rect_area(rho2, a, b):
    """Area [m^2] of {x, y >= 0, x^2 + y^2 <= rho2} cut by [0, a] x [0, b]."""
    if rho2 <= 0.0:
        return 0.0
    if rho2 >= a * a + b * b:
        return a * b
    rho = math.sqrt(rho2)
    x1 = min(a, math.sqrt(max(rho2 - b * b, 0.0)))
    xe = min(a, rho)
    return b * x1 + _seg(xe, rho, rho2) - _seg(x1, rho, rho2)


@njit(cache=True)
def _quad_piece(lo, hi, a, b, r2):
    L = hi - lo
    if L <= 0.0:
        return 0.0
    s = 0.0
    for k in range(_G.shape[0]):
        z = lo + L * _G[k]
        s += _DG[k] * quarter_disc_rect_area(r2 - z * z, a, b)
    return s * L


@njit(cache=True)
def octant_box_volume(a, b, c, R):
    """W(a, b, c; R) [m^3]: the part of the sphere (centre 0, radius R) in [0,a]x[0,b]x[0,c]."""
    if a <= 0.0 or b <= 0.0 or c <= 0.0:
        return 0.0
    a = min(a, R)
    b = min(b, R)
    c = min(c, R)
    r2 = R * R
    if a * a + b * b + c * c <= r2:
        return a * b * c
    nfull = (a >= R) + (b >= R) + (c >= R)
    if nfull == 3:
        return math.pi * R * r2 / 6.0
    if nfull == 2:
        s = a if a < R else (b if b < R else c)
        return 0.25 * math.pi * (r2 * s - s * s * s / 3.0)
    # integrate along the shortest edge: the pieces are then no longer than the features of
    # the integrand (a long piece next to a thin slab leaves an end layer of width ~ b^2/R)
    if c > a:
        a, c = c, a
    if c > b:
        b, c = c, b
    big = max(a, b)
    small = min(a, b)
    z0 = math.sqrt(max(r2 - a * a - b * b, 0.0))  # below: the rectangle lies inside the disc
    z1 = math.sqrt(max(r2 - big * big, 0.0))
    z2 = math.sqrt(max(r2 - small * small, 0.0))  # above: the quarter disc lies inside the rectangle
    v = a * b * min(z0, c)
    v += _quad_piece(min(z0, c), min(z1, c), a, b, r2)
    v += _quad_piece(min(z1, c), min(z2, c), a, b, r2)
    lo = min(z2, c)
    v += 0.25 * math.pi * (r2 * (c - lo) - (c * c * c - lo * lo * lo) / 3.0)
    return v


@njit(cache=True)
def cumulative_volume(x, y, z, R):
    """C(x, y, z) [m^3]: volume of the sphere (centre 0, radius R) with X<=x, Y<=y, Z<=z."""
    tot = 0.0
    for bx in range(2):
        if bx == 0:
            ax, fx = R, 1.0
        else:
            ax, fx = abs(x), (1.0 if x > 0 else -1.0)
            if x == 0.0:
                continue
        for by in range(2):
            if by == 0:
                ay, fy = R, 1.0
            else:
                ay, fy = abs(y), (1.0 if y > 0 else -1.0)
                if y == 0.0:
                    continue
            for bz in range(2):
                if bz == 0:
                    az, fz = R, 1.0
                else:
                    az, fz = abs(z), (1.0 if z > 0 else -1.0)
                    if z == 0.0:
                        continue
                tot += fx * fy * fz * octant_box_volume(ax, ay, az, R)
    return tot


@njit(cache=True)
def sphere_box_volume(c, R, lo, hi):
    """Volume [m^3] of the sphere (centre c (3,), radius R) inside the box [lo, hi]."""
    x0 = min(max(lo[0] - c[0], -R), R)
    x1 = min(max(hi[0] - c[0], -R), R)
    y0 = min(max(lo[1] - c[1], -R), R)
    y1 = min(max(hi[1] - c[1], -R), R)
    z0 = min(max(lo[2] - c[2], -R), R)
    z1 = min(max(hi[2] - c[2], -R), R)
    if x1 <= x0 or y1 <= y0 or z1 <= z0:
        return 0.0
    return (cumulative_volume(x1, y1, z1, R) - cumulative_volume(x0, y1, z1, R)
            - cumulative_volume(x1, y0, z1, R) + cumulative_volume(x0, y0, z1, R)
            - cumulative_volume(x1, y1, z0, R) + cumulative_volume(x0, y1, z0, R)
            + cumulative_volume(x1, y0, z0, R) - cumulative_volume(x0, y0, z0, R))
