"""Void fraction: exact sphere-box volumes, solid-volume conservation, smoothing, clipping."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from coupler import voidfraction as vf
from coupler.kernels_overlap import octant_box_volume, sphere_box_volume
from coupler.mesh import CartesianMesh

R = 1.0


def _octant_reference(a, b, c):
    """Independent value of W(a,b,c): nested adaptive quadrature of the clipped height
    min(c, sqrt(R^2 - x^2 - y^2)) over [0,a]x[0,b], split at its kinks."""
    a, b, c = min(a, R), min(b, R), min(c, R)

    def inner(x):
        f = lambda y: min(c, math.sqrt(max(R * R - x * x - y * y, 0.0)))
        pts = [p for p in (math.sqrt(max(R * R - c * c - x * x, 0)), math.sqrt(max(R * R - x * x, 0))) if 0 < p < b]
        return quad(f, 0, b, points=pts or None, epsabs=1e-15, epsrel=1e-13, limit=200)[0]

    pts = [p for p in (math.sqrt(max(R * R - c * c - b * b, 0)), math.sqrt(max(R * R - c * c, 0)),
                       math.sqrt(max(R * R - b * b, 0)), R) if 0 < p < a]
    return quad(inner, 0, a, points=pts or None, epsabs=1e-15, epsrel=1e-13, limit=200)[0]


def test_octant_volume_against_independent_quadrature_and_closed_forms():
    rng = np.random.default_rng(5)
    for a, b, c in rng.uniform(0.0, 1.05, (12, 3)):
        assert abs(octant_box_volume(a, b, c, R) - _octant_reference(a, b, c)) < 1e-13
    assert octant_box_volume(2.0, 2.0, 2.0, R) == pytest.approx(math.pi / 6, rel=1e-15)
    for h in (0.1, 0.5, 0.93):  # spherical cap beyond the plane x = h
        cap = math.pi * (R - h) ** 2 * (2 * R + h) / 3
        v = sphere_box_volume(np.zeros(3), R, np.array([h, -2, -2]), np.array([2.0, 2, 2]))
        assert v == pytest.approx(cap, rel=1e-14)
    # an edge piece {x > h, y > k} by its known quarter-symmetric value at h = k = 0
    assert sphere_box_volume(np.zeros(3), R, np.array([0.0, 0, -2]), np.array([2.0, 2, 2])) == pytest.approx(math.pi / 3, rel=1e-15)


def test_sphere_box_volume_against_monte_carlo():
    rng = np.random.default_rng(7)
    n = 2_000_000
    p = rng.uniform(-1, 1, (n, 3))
    ins = np.einsum("ij,ij->i", p, p) <= 1.0
    boxes = [([-0.3, -2, -0.1], [2, 0.4, 0.5]), ([0.2, 0.1, -0.7], [0.9, 0.6, 0.35]), ([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5])]
    for lo, hi in boxes:
        lo, hi = np.array(lo, float), np.array(hi, float)
        frac = np.mean(ins & np.all((p >= lo) & (p <= hi), axis=1))
        mc, sd = 8 * frac, 8 * math.sqrt(frac * (1 - frac) / n)
        assert abs(sphere_box_volume(np.zeros(3), R, lo, hi) - mc) < 5 * sd


@pytest.fixture(scope="module")
def bed():
    mesh = CartesianMesh([0, 0, 0], [2e-3, 2e-3, 4e-3], [10, 10, 20])
    rng = np.random.default_rng(11)
    n = 4000
    r = rng.uniform(20e-6, 60e-6, n)
    x = rng.uniform(-50e-6, [2.05e-3, 2.05e-3, 4.05e-3], (n, 3))   # some stick out of the box
    return mesh, x, r


@pytest.mark.parametrize("model", vf.MODELS)
def test_solid_volume_conserved_to_rounding(bed, model):
    mesh, x, r = bed
    res = vf.compute(mesh, x, r, model)
    assert res.conservation_error < 1e-12
    assert res.n_clipped == 0 and np.all((res.eps > 0) & (res.eps <= 1))
    assert np.array_equal(res.eps, vf.compute(mesh, x, r, model).eps)  # deterministic


def test_analytic_in_domain_volume_is_the_sphere_volume_and_exact_overlap(bed):
    mesh, x, r = bed
    inside = np.all((x - r[:, None] > mesh.lo) & (x + r[:, None] < mesh.hi), axis=1)
    _, _, vin = vf.analytic_overlaps(mesh, x, r)
    assert np.allclose(vin[inside], 4 / 3 * np.pi * r[inside] ** 3, rtol=1e-13, atol=0)
    # a sphere straddling the box corner keeps exactly its octant
    m1 = CartesianMesh([0, 0, 0], [1e-3, 1e-3, 1e-3], [3, 3, 3])
    vs, vin1 = vf.solid_volume(m1, np.zeros((1, 3)), np.array([1e-4]), "analytic")
    assert vin1 == pytest.approx(np.pi * 1e-12 / 6, rel=1e-14) and vs.sum() == pytest.approx(vin1, rel=1e-15)
    # divided points converge towards the exact cell volumes
    errs = []
    for shells, dirs in ((2, 8), (6, 48)):
        vd, _ = vf.solid_volume(mesh, x[inside], r[inside], "divided", n_shells=shells, n_dirs=dirs)
        va, _ = vf.solid_volume(mesh, x[inside], r[inside], "analytic")
        errs.append(np.abs(vd - va).sum() / va.sum())
    assert errs[1] < errs[0] and errs[1] < 0.01


def test_smoothing_conserves_and_clipping_is_counted():
    mesh = CartesianMesh([0, 0, 0], [1e-3, 1e-3, 1e-3], [8, 8, 8])
    x = np.array([[0.5e-3, 0.5e-3, 0.5e-3]])
    r = np.array([0.1e-3])     # 4.2e-12 m^3 in cells of 1.95e-12 m^3: overfull
    res = vf.compute(mesh, x, r, "centre", eps_min=0.3)
    assert res.n_clipped == 1 and res.eps.min() == 0.3
    assert res.clipped_volume == pytest.approx(4 / 3 * np.pi * 1e-12 - 0.7 * mesh.cell_volume, rel=1e-12)
    sm = vf.compute(mesh, x, r, "centre", eps_min=0.3, smoothing_length=0.15e-3)
    assert sm.conservation_error < 1e-12 and sm.n_clipped == 0 and sm.solid_volume.min() >= 0
    # the spread of the solid volume matches the requested Gaussian width (per axis)
    c = mesh.cell_centres - x[0]
    var = np.sum(sm.solid_volume * c[:, 0] ** 2) / sm.solid_volume.sum()
    assert math.sqrt(var) == pytest.approx(0.15e-3, rel=0.1)
    with pytest.raises(ValueError, match="eps_min"):
        vf.compute(mesh, x, r, eps_min=0.0)
    with pytest.raises(ValueError, match="model"):
        vf.compute(mesh, x, r, "nearest")
    with pytest.raises(ValueError, match="radii"):
        vf.compute(mesh, x, -r)


def test_thread_count_does_not_change_results(bed):
    import numba

    from coupler.interpolation import interpolate

    mesh, x, r = bed
    inside = mesh.locate(x) >= 0
    field = np.random.default_rng(2).normal(size=(mesh.n_cells, 3))
    n0 = numba.get_num_threads()
    try:
        out = []
        for n in sorted({1, n0}):
            numba.set_num_threads(n)
            out.append((vf.compute(mesh, x, r, "analytic").eps, interpolate(mesh, field, x[inside])))
    finally:
        numba.set_num_threads(n0)
    for a, b in zip(out[0], out[-1]):
        assert np.array_equal(a, b)
