"""The in-place row gather of a neighbour rebuild (dem/kernels/neighbours.py
gather_rows_in_place) against the plain out-of-place gather, and the tables it keeps."""
import numpy as np
import pytest

from dem.kernels.neighbours import gather_rows_in_place


def _case(rng, n_old, n_new, keep):
    """An injective src of n_new entries into range(n_old) (-1: a new row), about a fraction
    keep of them carried: chains, cycles and fixed points all occur."""
    carried = rng.permutation(n_old)[: min(n_old, int(keep * n_new))]
    src = np.full(n_new, -1, np.int32)
    slots = rng.permutation(n_new)[: carried.size]
    src[slots] = carried
    return src


@pytest.mark.parametrize("n_old,n_new,keep", [(0, 50, 0.0), (50, 0, 0.0), (200, 200, 1.0),
                                              (300, 200, 0.9), (200, 300, 0.6),
                                              (1000, 1000, 0.7), (5, 40, 1.0)])
def test_in_place_gather_equals_the_out_of_place_gather(n_old, n_new, keep):
    rng = np.random.default_rng(n_old * 7 + n_new)
    for _ in range(5):
        src = _case(rng, n_old, n_new, keep)
        rows = max(n_old, n_new) + 3
        table = rng.standard_normal((rows, 9))
        default = rng.standard_normal(9)
        expect = np.where((src >= 0)[:, None], table[np.maximum(src, 0)], default)
        gather_rows_in_place(table, src, n_old, default)
        assert np.array_equal(table[:n_new], expect)


def test_identity_and_a_single_cycle_move_rows_exactly():
    n = 64
    table = np.arange(n * 3, dtype=float).reshape(n, 3)
    before = table.copy()
    gather_rows_in_place(table, np.arange(n, dtype=np.int32), n, np.zeros(3))
    assert np.array_equal(table, before)
    shift = ((np.arange(n) + 1) % n).astype(np.int32)       # one cycle through every row
    gather_rows_in_place(table, shift, n, np.zeros(3))
    assert np.array_equal(table, before[shift])


def test_a_rebuild_keeps_its_tables_when_the_list_does_not_grow():
    import dem
    sim = dem.Simulation(gravity=(0.0, 0.0, -9.81), skin=1e-4)
    sim.add_material(dem.Material("m", E=1e7, nu=0.3, density=2500, friction=0.5,
                                  restitution=0.5))
    g = np.arange(6) * 2.02e-3
    x = np.array([(a, b, c) for a in g for b in g for c in g]) + 1.5e-3
    sim.add_particles(x, radius=1e-3, material="m")
    sim.add_box(lo=(0, 0, 0), hi=(0.0155, 0.0155, 0.0155), material="m")
    sim.set_timestep(fraction=0.1, impact_velocity=1.0)
    sim.run(1)
    nb = sim.neighbours
    stores = nb.hist.base, nb.out.base
    p = nb.p1.shape[0]
    sim._rebuild()
    assert nb.p1.shape[0] == p
    # the same memory: no second table at the rebuild (its peak holds one)
    assert nb.hist.base is stores[0] and nb.out.base is stores[1]


def test_mmap_threshold_setting_is_checked(monkeypatch):
    from dem.memory import fix_mmap_threshold
    monkeypatch.setenv("DEMFOAM_MMAP_THRESHOLD", "lots")
    with pytest.raises(ValueError, match="DEMFOAM_MMAP_THRESHOLD"):
        fix_mmap_threshold()
    assert fix_mmap_threshold(0) is False        # 0: glibc's own threshold is left alone
