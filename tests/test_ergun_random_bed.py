"""ergun-random-bed: a poured random bed, frozen, laterally periodic (cyclic fluid patches) or
between walls; and the periodic void fraction, exchange weights and interpolation it needs."""
import math

import numpy as np
import pytest

from coupler import voidfraction as vf
from coupler.interpolation import interpolate
from coupler.mesh import CartesianMesh
from coupler.verification.ergun_random_bed import carman_kozeny_bypass, ergun_random_bed

MESH = CartesianMesh([0, 0, 0], [4e-3, 4e-3, 8e-3], [2, 2, 4])
PER = [4e-3, 4e-3, 0.0]


@pytest.mark.parametrize("model", ["divided", "analytic"])
def test_periodic_void_fraction_counts_the_part_beyond_the_boundary(model):
    r = 0.5e-3
    vp = 4.0 / 3.0 * math.pi * r**3
    # across the x = 0 boundary, across the corner x = 0, y = L, and inside
    x = np.array([[0.2e-3, 1.0e-3, 3e-3], [0.1e-3, 3.8e-3, 5e-3], [1e-3, 1e-3, 1e-3]])
    res = vf.compute(MESH, x, np.full(3, r), model, periodic=PER)
    assert res.solid_volume.sum() == pytest.approx(3 * vp, rel=1e-12)
    assert res.conservation_error < 1e-12
    # without periodicity the parts outside are lost
    assert vf.compute(MESH, x, np.full(3, r), model).solid_volume.sum() < 2.8 * vp
    w = res.weights
    assert np.allclose(np.bincount(w.rows, w.w, 3), 1.0, atol=1e-14)
    # the first sphere lies in the cells i = 0 and, through the boundary, i = 1
    i_of = w.cells[w.rows == 0] % 2
    assert set(i_of.tolist()) == {0, 1}
    with pytest.raises(ValueError, match="periodic length 0.005 m along axis 0 differs"):
        vf.compute(MESH, x, np.full(3, r), model, periodic=[5e-3, 4e-3, 0])


def test_periodic_trilinear_and_volume_interpolation():
    field = np.arange(MESH.n_cells, dtype=float)
    p = np.array([[0.1e-3, 2e-3, 3e-3]])
    # x = 0.1 mm: 0.55 of cell i = 0 and 0.45 of i = 1 (beyond the boundary); y midway; z at a centre
    a = interpolate(MESH, field, p, periodic=PER)
    expect = 0.55 * (0 + 2 * 0.5 + 4) + 0.45 * (1 + 2 * 0.5 + 4)
    assert a[0] == pytest.approx(expect, rel=1e-14)
    assert interpolate(MESH, field, p)[0] == pytest.approx(5.0, rel=1e-14)   # zero-gradient rule
    # volume: the particle's void-fraction weights
    w = vf.compute(MESH, p, [0.5e-3], "analytic", periodic=PER).weights
    v = interpolate(MESH, field, p, method="volume", weights=w)
    assert v[0] == pytest.approx(float(np.sum(w.w * field[w.cells])), rel=1e-14)
    with pytest.raises(ValueError, match="needs the particles' void-fraction weights"):
        interpolate(MESH, field, p, method="volume")


def test_parallel_channel_estimate():
    assert carman_kozeny_bypass([0.42] * 5, np.ones(5)) == pytest.approx(0.0, abs=1e-15)
    # a looser strip carries more of the flow: the bed's pressure drop falls
    assert 0.02 < carman_kozeny_bypass([0.42, 0.42, 0.42, 0.48], np.ones(4)) < 0.2


def test_ergun_random_bed_quick():
    r = ergun_random_bed(quick=True)
    m = r["metrics"]
    for cell in ("2d", "4d"):
        # cell values and the particle's volume weights: the drag law's own layer prediction
        for interp in ("cell", "volume"):
            assert abs(m[f"periodic_{cell}_{interp}_di-felice_over_own_law"]) <= 0.03
        assert abs(m[f"periodic_{cell}_cell_gidaspow_over_own_law"]) <= 0.03
        assert abs(m[f"periodic_{cell}_cell_gidaspow_over_ergun"]) <= 0.10
        # trilinear loses drag at the bed's surface and bottom, more with larger cells, and
        # mostly through the eps it samples there
        tri = m[f"periodic_{cell}_trilinear_di-felice_over_own_law"]
        assert tri < -0.02
        assert abs(m[f"periodic_{cell}_trilinear_di-felice_sampling_eps_only"]) > \
            abs(m[f"periodic_{cell}_trilinear_di-felice_sampling_u_only"])
    assert m["periodic_4d_trilinear_di-felice_over_own_law"] < m["periodic_2d_trilinear_di-felice_over_own_law"]
    assert 0.36 < m["periodic_4d_cell_gidaspow_eps_bulk"] < 0.45     # a random, not a lattice, packing
    assert r["passed"] and r["png"].endswith("ergun-random-bed.png")


@pytest.mark.slow
def test_ergun_random_bed_full():
    r = ergun_random_bed(quick=False)
    assert r["passed"]
    m = r["metrics"]
    assert m["walls_eps_wall_strip"] > m["walls_eps_centre"]
