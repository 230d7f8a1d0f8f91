"""A cube root for the contact kernels, inlined and better rounded than numba's ``np.cbrt``.

numba compiles ``np.cbrt`` to a call of the C library's ``cbrt``. In the Mindlin-Deresiewicz
law that call was a quarter of the settled bed's pair loop (docs/benchmarks.md), and its
result is not correctly rounded: on 4,000 arguments in (0, 1] and 1e-12..1, 57 % of its
results were off by more than half a unit in the last place (ulp), and by up to 2.6 ulp.

``cube_root`` takes a cubic polynomial (least-squares in relative error, 1.4 % worst error)
on [1/8, 1] and two Halley steps, written as corrections, y + y (x - y^3)/(2 y^3 + x), so that
rounding in y^3 enters the last correction only. Measured against the exact root: at most
0.86 ulp, 12 % of results above 0.5 ulp (tests/test_cube_root.py checks it to 1 ulp).
Arguments outside [1/8, 1] are scaled by powers of 8 (exact) in an out-of-line helper: the
inlined part has no loop, so the parallel force loops it is inlined into stay simple to compile.
"""
import math

from numba import njit

# cbrt(x) ~ C0 + C1 x + C2 x^2 + C3 x^3 on [1/8, 1] (relative error <= 1.36 %)
C0 = 0.3545603497911077
C1 = 1.360116517204579
C2 = -1.1999398833203725
C3 = 0.49070964304369274


@njit(cache=True, inline="always", error_model="numpy")
def _cube_root_reduced(x):
    """Cube root of x in [1/8, 1]."""
    y = C0 + x * (C1 + x * (C2 + x * C3))
    y3 = y * y * y
    y = y + y * (x - y3) / (2.0 * y3 + x)
    y3 = y * y * y
    return y + y * (x - y3) / (2.0 * y3 + x)


@njit(cache=True, error_model="numpy")
def _cube_root_scaled(x):
    """Cube root of any x: 0, inf and nan returned as they are, the sign kept, |x| scaled into
    [1/8, 1] by powers of 8 (each exact, the root scaled back by the same powers of 2)."""
    if x == 0.0 or not math.isfinite(x):
        return x
    s = 1.0
    if x < 0.0:
        x = -x
        s = -1.0
    while x > 1.0:
        x *= 0.125
        s *= 2.0
    while x < 0.125:
        x *= 8.0
        s *= 0.5
    return s * _cube_root_reduced(x)


@njit(cache=True, inline="always", error_model="numpy")
def cube_root(x):
    """x^(1/3) [same unit^(1/3)], within 1 ulp of the exact root; inlined for x in [1/8, 1]."""
    if 0.125 <= x <= 1.0:
        return _cube_root_reduced(x)
    return _cube_root_scaled(x)
