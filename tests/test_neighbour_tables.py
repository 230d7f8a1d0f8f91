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


def _bed(n_side=7, seed=3):
    """A jittered cubic block of spheres (r = 1 mm, spacing 2.2 mm) in a box, with a skin that
    lists the face and edge neighbours: up to 18 partners, a spread of counts between rows."""
    import dem
    sim = dem.Simulation(gravity=(0.0, 0.0, -9.81), skin=1.3e-3)
    sim.add_material(dem.Material("m", E=1e7, nu=0.3, density=2500, friction=0.5,
                                  restitution=0.5))
    rng = np.random.default_rng(seed)
    g = np.arange(n_side) * 2.2e-3
    x = np.array([(a, b, c) for a in g for b in g for c in g]) + 2e-3
    x += rng.uniform(-1e-4, 1e-4, x.shape)
    sim.add_particles(x, radius=1e-3, material="m")
    hi = float(g[-1]) + 4e-3
    sim.add_box(lo=(0, 0, 0), hi=(hi, hi, hi), material="m")
    sim.set_timestep(fraction=0.1, impact_velocity=1.0)
    return sim


@pytest.mark.parametrize("width", [1, 3])
def test_rows_beyond_the_slab_give_the_same_pairs_as_a_slab_for_every_row(width):
    """The pair search keeps slab_width partners per row and searches the rows with more
    again (search_rows): the pair list must not depend on the width, entry for entry."""
    wide, narrow = _bed(), _bed()
    wide.run(1)
    narrow.run(1)
    wide.neighbours.slab_width = 64
    narrow.neighbours.slab_width = width
    wide._rebuild()
    narrow._rebuild()
    assert narrow.neighbours.slab_width > width      # the next build's width, from the counts
    per_row = np.bincount(narrow.neighbours.p1, minlength=narrow.state.n) + np.bincount(
        narrow.neighbours.p2, minlength=narrow.state.n)
    assert per_row.max() > 2 * width             # the second search did run
    for key in ("p1", "p2", "ptr", "idx", "wp", "ww"):
        assert np.array_equal(getattr(wide.neighbours, key), getattr(narrow.neighbours, key)), key
    assert np.array_equal(wide.state.x, narrow.state.x)


def test_slab_width_minimises_the_slab_and_the_second_table():
    from dem.neighbours import slab_width_for
    # 1000 rows with 3 partners, 10 with 40: a width of 3 keeps 3,000 + 400 slots, far below
    # 40 for all (40,400); the 10 rows are under 1/16 of all
    counts = np.array([3] * 1000 + [40] * 10)
    assert slab_width_for(counts) == 3
    # a third of the rows above: more than 1/16 may not be searched twice
    counts = np.array([2] * 600 + [9] * 300)
    assert slab_width_for(counts) == 9
    assert slab_width_for(np.zeros(5, np.int64)) == 1
    assert slab_width_for(np.zeros(0, np.int64)) == 1


def test_the_float32_slack_is_a_lower_bound_of_the_gap():
    """Each pair's stored slack (float32) is at most the float64 gap beyond its reach less the
    margin, computed as pair_slack does, and within one float32 rounding of it: a skip by
    the stored slack is a skip the float64 slack would make too."""
    import math
    from dem.kernels.neighbours import SLACK_MARGIN
    sim = _bed(5)
    sim.run(3)
    nb = sim.neighbours
    assert nb.slack.dtype == np.float32
    reach = float(sim._cc.pair_params[0, sim._cc.km.pindex("reach")])
    x, r = sim.state.x_build, sim.state.radius            # the positions of the rebuild
    below = 0
    for k in range(nb.p1.shape[0]):
        i, j = nb.p1[k], nb.p2[k]
        dx, dy, dz = (float(x[i, a] - x[j, a]) for a in range(3))
        rc = float(r[i]) + float(r[j]) + reach
        s64 = math.sqrt(dx * dx + dy * dy + dz * dz) - rc - SLACK_MARGIN * rc
        s32 = float(nb.slack[k])
        assert s32 <= s64 and s64 - s32 <= 2.0 ** -23 * abs(s64)
        below += s32 < s64
    assert below > 0                              # rounded down, not just stored


def test_fields_left_at_zero_are_not_reordered_and_a_negative_zero_is():
    """State.permute skips a field of OFTEN_ZERO_FIELDS while all its bits are zero (its pages
    then stay unused); a -0.0 is a set bit and is moved with its particle."""
    from dem.state import all_bits_zero
    sim = _bed(4)
    st = sim.state
    assert all(all_bits_zero(getattr(st, f)) for f in ("external_force", "implicit_u", "liquid"))
    st.liquid[5] = -0.0
    st.implicit_beta[7] = 2.5
    assert not all_bits_zero(st.liquid)
    pid5, pid7 = int(st.pid[5]), int(st.pid[7])
    order = np.random.default_rng(0).permutation(st.n)
    st.permute(order)
    r5, r7 = st.index_of([pid5, pid7])
    assert np.signbit(st.liquid[r5]) and np.count_nonzero(np.signbit(st.liquid)) == 1
    assert st.implicit_beta[r7] == 2.5 and np.count_nonzero(st.implicit_beta) == 1
    assert all_bits_zero(st.external_force) and all_bits_zero(st.implicit_u)
