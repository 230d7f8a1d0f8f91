"""The contact kernels' cube root (dem/kernels/cube_root.py) against the exact root.

The error of y as a root of x is measured exactly: the true root t of x lies between the two
neighbours of y where (.)^3 - x changes sign, found with rational arithmetic, so no floating
reference (the C library's cbrt is itself off by up to 2.6 ulp) enters the check.
"""
import math
from fractions import Fraction

import numpy as np
from numba import njit

from dem.kernels.cube_root import cube_root


@njit
def _roots(xs):
    out = np.empty(xs.shape[0])
    for i in range(xs.shape[0]):
        out[i] = cube_root(xs[i])
    return out


def _ulp_error(y: float, x: float) -> float:
    """|y - x^(1/3)| in units of the last place of y (exact, by Newton steps in rationals)."""
    X, Y = Fraction(x), Fraction(y)
    t = Y
    for _ in range(4):           # from within a few ulp, each step squares the relative error
        t = t - (t ** 3 - X) / (3 * t ** 2)
    return float(abs(Y - t) / Fraction(math.ulp(y)))


def test_within_one_ulp_in_and_outside_the_reduced_range():
    rng = np.random.default_rng(7)
    xs = np.concatenate([rng.uniform(0.125, 1.0, 1500),              # inlined path
                         10.0 ** rng.uniform(-300, 300, 500),       # scaled by powers of 8
                         -(10.0 ** rng.uniform(-5, 5, 100))])
    ys = _roots(xs)
    errs = [_ulp_error(abs(float(y)), abs(float(x))) for x, y in zip(xs, ys)]
    assert max(errs) <= 1.0, max(errs)
    # mostly correctly rounded (measured: 12 % above half an ulp)
    assert np.mean(np.array(errs) > 0.5) < 0.25
    assert np.all(np.sign(ys) == np.sign(xs))


def test_exact_cubes_special_values_and_monotone():
    cubes = [k ** 3 * 2.0 ** e for k in range(1, 40) for e in (-30, -3, 0, 3, 30)]
    ys = _roots(np.array(cubes, dtype=float))
    expect = [k * 2.0 ** (e // 3) for k in range(1, 40) for e in (-30, -3, 0, 3, 30)]
    assert np.array_equal(ys, np.array(expect))
    special = _roots(np.array([0.0, -0.0, np.inf, -np.inf, np.nan]))
    assert special[0] == 0.0 and special[1] == 0.0
    assert special[2] == np.inf and special[3] == -np.inf and np.isnan(special[4])
    # non-decreasing across the switch between the inlined and the scaled path
    xs = np.nextafter(0.125, 0.0) + np.arange(-50, 50) * math.ulp(0.125)
    ys = _roots(xs)
    assert np.all(np.diff(ys) >= 0.0)
