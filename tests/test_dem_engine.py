"""Engine properties: exact history across rebuilds, restart, periodicity, drag, validation,
VTK output, scene files, thread-count determinism."""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dem
from conftest import split_by_restart

ROOT = Path(__file__).resolve().parents[1]


def _bed(skin=None, n=150, seed=3, periodic=True):
    """A frictional polydisperse bed falling onto a floor, periodic in x (or walled)."""
    glass = dem.Material("glass", E=5e6, nu=0.3, density=2500.0, friction=0.4, restitution=0.6)
    steel = dem.Material("steel", E=2e7, nu=0.29, density=7850.0, friction=0.2, restitution=0.7)
    # strong, oblique gravity so that a dense bed with sliding and rolling forms in 3000 steps
    sim = dem.Simulation(gravity=(0.0, -20.0, -200.0), skin=skin)
    sim.add_material(glass)
    sim.add_material(steel)
    sim.set_contact("glass", "glass", law="hertz-mindlin", damping="thornton")
    sim.set_contact("glass", "steel", law="hertz-mindlin", damping="thornton", friction=0.3)
    L = 0.012
    if periodic:
        sim.set_periodic(0, 0.0, L)
    sim.add_box((0, 0, 0), (L, L, 0.008), "steel")
    rng = np.random.default_rng(seed)
    r = rng.uniform(4e-4, 6e-4, n)
    x = dem.insertion.random_fill((0, 0, 0), (L, L, 0.008), n, r, seed=seed)
    sim.add_particles(x, r, "glass", v=rng.normal(0, 0.1, (n, 3)),
                      omega=rng.normal(0, 10.0, (n, 3)))
    sim.set_timestep(0.08, impact_velocity=1.0)
    return sim


def _snapshot(sim):
    st = sim.state
    o = st.sorted_by_pid()
    c = sim.contacts()
    key = np.lexsort((c["pid_j"], c["pid_i"]))
    return {"x": st.x[o], "v": st.v[o], "omega": st.omega[o], "force": st.force[o],
            "pid_i": c["pid_i"][key], "pid_j": c["pid_j"][key], "hist": c["history"][key]}


def _assert_identical(a, b):
    for k in a:
        assert a[k].shape == b[k].shape, k
        assert np.array_equal(a[k], b[k]), k


def test_history_survives_rebuild_and_reordering_exactly():
    small = _bed(skin=2e-5)
    large = _bed(skin=4e-4)
    small.run(3000)
    large.run(3000)
    assert small.stats.rebuilds > 3 * large.stats.rebuilds
    a, b = _snapshot(small), _snapshot(large)
    assert len(a["pid_i"]) > 50              # the bed has settled into many contacts
    assert np.any(a["hist"][:, 1:] != 0)     # with tangential history
    _assert_identical(a, b)
    # rows were reordered by cell, yet ids are intact
    assert not np.array_equal(small.state.pid, np.arange(small.state.n))


def test_adaptive_skin_grows_under_frequent_rebuilds_and_changes_no_result():
    fixed = _bed(skin=2e-5)
    adaptive = _bed(skin=2e-5)
    adaptive.skin_max = 4e-4
    fixed.run(3000)
    adaptive.run(3000)
    # a skin of 1/25 of a radius rebuilds every few steps: the adaptive one must have grown
    assert 2e-5 < adaptive.skin <= 4e-4
    assert adaptive.stats.rebuilds < 0.5 * fixed.stats.rebuilds
    _assert_identical(_snapshot(fixed), _snapshot(adaptive))
    with pytest.raises(ValueError, match="skin_max"):
        dem.Simulation(skin=1e-4, skin_max=5e-5)


def test_released_pairs_skipped_on_their_slack_change_nothing(monkeypatch):
    # the force loop skips a released pair while the displacements since the rebuild leave it
    # out of reach (dem/kernels/neighbours.py pair_slack); with no slack (-inf) it tests every
    # pair in full: the two runs must agree bit for bit, and the skip must have been in use
    fast = _bed()
    fast.run(1500)
    nb, d = fast.neighbours, fast._disp
    skipped = (nb.live == 0) & (d[nb.p1] + d[nb.p2] < nb.slack)
    assert skipped.sum() > 0.1 * nb.p1.size

    from dem.neighbours import NeighbourLists

    def no_slack(self, x, *args):
        self.slack = np.full(self.p1.shape[0], -np.inf)
    monkeypatch.setattr(NeighbourLists, "set_slack", no_slack)
    full = _bed()
    full.run(1500)
    assert np.all(np.isneginf(full.neighbours.slack))
    _assert_identical(_snapshot(fast), _snapshot(full))


def test_restart_resumes_bit_for_bit(tmp_path):
    ref, again = split_by_restart(_bed, 1500, 700, tmp_path / "r.npz")
    _assert_identical(_snapshot(ref), _snapshot(again))
    assert again.stats.steps == ref.stats.steps == 1500
    assert again.stats.time == ref.stats.time


def test_thread_count_does_not_change_results(tmp_path):
    # parallel loops on 1 and on 2 threads (DEMFOAM_SERIAL_BELOW=0), and the serial twins a
    # scene of 150 particles runs by default (dem/contact/compose.py PARALLEL_LOOPS)
    script = (
        "import sys, numpy as np; sys.path.insert(0, %r); sys.path.insert(0, %r)\n"
        "import test_dem_engine as t\n"
        "sim = t._bed(n=150); sim.run(1500)\n"
        "import numba; assert numba.get_num_threads() == int(sys.argv[2])\n"
        "np.savez(sys.argv[1], **t._snapshot(sim))\n" % (str(ROOT), str(ROOT / "tests")))
    outs = []
    for nt, below in ((1, "0"), (2, "0"), (2, "2000")):
        out = tmp_path / f"t{nt}-{below}.npz"
        env = dict(os.environ, NUMBA_NUM_THREADS=str(nt), DEMFOAM_SERIAL_BELOW=below)
        subprocess.run([sys.executable, "-c", script, str(out), str(nt)], check=True, env=env,
                       timeout=300)
        with np.load(out) as z:
            outs.append({k: z[k] for k in z})
    _assert_identical(outs[0], outs[1])
    _assert_identical(outs[0], outs[2])


def test_periodic_collision_equals_plain_collision():
    def pair(periodic):
        m = dem.Material("m", E=1e8, nu=0.3, density=1000.0, friction=0.5, restitution=0.8)
        sim = dem.Simulation()
        sim.add_material(m)
        R = 1e-3
        if periodic:
            sim.set_periodic(0, 0.0, 0.01)
            x = [[0.01 - R - 1e-5, 0, 0], [R + 1e-5, 0, 0]]     # across the boundary
        else:
            x = [[-R - 1e-5, 0, 0], [R + 1e-5, 0, 0]]
        sim.add_particles(x, R, "m", v=[[0.3, 0.1, 0.0], [-0.3, 0.0, 0.0]])
        sim.dt = 2e-7
        sim.run(3000)
        return sim
    a, b = pair(True), pair(False)
    oa, ob = a.state.sorted_by_pid(), b.state.sorted_by_pid()
    assert np.all(a.state.x[:, 0] >= 0) and np.all(a.state.x[:, 0] < 0.01)
    assert abs(b.state.v[ob[1], 0]) > 0.05        # they did collide
    np.testing.assert_allclose(a.state.v[oa], b.state.v[ob], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.state.omega[oa], b.state.omega[ob], rtol=1e-9, atol=1e-9)


def test_semi_implicit_drag_reaches_terminal_velocity():
    m = dem.Material("m", E=1e8, nu=0.3, density=1000.0, restitution=0.5)
    sim = dem.Simulation(gravity=(0, 0, -9.81))
    sim.add_material(m)
    sim.add_particles([[0, 0, 0], [0.01, 0, 0]], 1e-3, "m")
    mass = sim.state.mass[0]
    beta = np.array([mass / 1e-6, mass / 1e-3])     # relaxation times far below and above dt
    u = np.array([[0.1, 0, 0], [0, 0.2, 0]])
    sim.set_implicit_force(beta, u)
    sim.dt = 1e-5
    sim.run(20000)
    o = sim.state.index_of([0, 1])
    for k in range(2):
        expect = u[k] + mass * np.array([0, 0, -9.81]) / beta[k]
        np.testing.assert_allclose(sim.state.v[o[k]], expect, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(sim.implicit_force()[o[k]], -mass * np.array([0, 0, -9.81]),
                                   rtol=1e-6, atol=1e-9 * mass * 9.81)


@pytest.mark.parametrize("bad, match", [
    (lambda: dem.Material("a", E=1e9, nu=0.5, density=1000), "nu must be in"),
    (lambda: dem.Material("a", E=1e9, nu=-1.0, density=1000), "nu must be in"),
    (lambda: dem.Material("a", E=1e9, nu=0.3, density=0.0), "density must be > 0"),
    (lambda: dem.Material("a", E=-1, nu=0.3, density=1.0), "E must be > 0"),
    (lambda: dem.Material("a", E=1e9, nu=0.3, density=1.0, restitution=1.5), "restitution"),
])
def test_bad_material_is_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        bad()


def _one(**kw):
    sim = dem.Simulation()
    sim.add_material(dem.Material("m", E=1e9, nu=0.3, density=1000.0, restitution=0.5))
    return sim


def test_bad_scene_is_refused_before_any_step():
    sim = _one()
    with pytest.raises(ValueError, match="radius"):
        sim.add_particles([[0, 0, 0]], 0.0, "m")
    with pytest.raises(ValueError, match="finite"):
        sim.add_particles([[np.nan, 0, 0]], 1e-3, "m")
    sim.add_particles([[0, 0, 0], [1.9e-3, 0, 0]], 1e-3, "m")      # 10 % overlap
    sim.dt = 1e-8
    with pytest.raises(ValueError, match="initial overlap"):
        sim.run(1)
    sim = _one()
    sim.add_particles([[0, 0, 0]], 1e-3, "m")
    with pytest.raises(ValueError, match="dt is not set"):
        sim.run(1)
    sim.dt = 1e-3
    with pytest.raises(ValueError, match="resolves no contact"):
        sim.run(1)
    with pytest.raises(ValueError, match="dt must be > 0"):
        sim.dt = -1.0
    assert sim.stats.steps == 0 and np.all(sim.state.x == 0)
    with pytest.raises(ValueError, match="unknown material"):
        sim.add_particles([[0, 0, 0]], 1e-3, "nope")
    with pytest.raises(ValueError, match="unknown normal law"):
        sim.set_contact("m", "m", normal="nope")


def test_vtk_files_are_readable_and_hold_the_state(tmp_path):
    pv = pytest.importorskip("pyvista")
    sim = _bed(n=60)
    w = dem.VTKWriter(tmp_path / "vtk", every=500, contacts=True)
    sim.run(2000, callbacks=[w])
    frames = sorted((tmp_path / "vtk").glob("particles_[0-9]*.vtp"))
    assert len(frames) == 5
    mesh = pv.read(frames[-1])
    o = sim.state.sorted_by_pid()
    np.testing.assert_array_equal(mesh.points, sim.state.x[o])
    np.testing.assert_array_equal(mesh["radius"], sim.state.radius[o])
    np.testing.assert_array_equal(mesh["velocity"], sim.state.v[o])
    np.testing.assert_array_equal(mesh["coordination"], sim.coordination()[o])
    cn = pv.read(sorted((tmp_path / "vtk").glob("particles_contacts_*.vtp"))[-1])
    c = sim.contacts()
    assert cn.n_cells == len(c["i"]) > 0
    np.testing.assert_array_equal(cn.cell_data["normal_force"], c["normal_force"])
    pvd = (tmp_path / "vtk" / "particles.pvd").read_text()
    assert pvd.count("<DataSet") == 5


def test_scene_file_builds_the_same_simulation(tmp_path):
    sim = _bed(n=40, periodic=False)
    dem.save_scene(sim, tmp_path / "demDict.json")
    cfg = json.loads((tmp_path / "demDict.json").read_text())
    assert {m["name"] for m in cfg["materials"]} == {"glass", "steel"}
    other = dem.load_scene(tmp_path / "demDict.json")
    sim.run(500)
    other.run(500)
    np.testing.assert_array_equal(sim.state.x[sim.state.sorted_by_pid()],
                                  other.state.x[other.state.sorted_by_pid()])


def test_insertion_helpers():
    x = dem.insertion.lattice((0, 0, 0), (1e-2, 1e-2, 1e-2), 1e-3)
    assert x.shape == (1000, 3)
    y = dem.insertion.random_fill((0, 0, 0), (1e-2, 1e-2, 1e-2), 200, 4e-4, seed=5)
    d = np.linalg.norm(y[:, None] - y[None], axis=2) + np.eye(200)
    assert d.min() >= 8e-4 and np.all(y >= 4e-4) and np.all(y <= 1e-2 - 4e-4)
    np.testing.assert_array_equal(y, dem.insertion.random_fill((0, 0, 0), (1e-2,) * 3, 200,
                                                               4e-4, seed=5))
    with pytest.raises(ValueError, match="solid fraction 3.35 of the box"):
        dem.insertion.random_fill((0, 0, 0), (2e-3,) * 3, 100, 4e-4, max_tries=20)


def test_under_resolved_contacts_warn_once_with_the_advice():
    """Spheres dropped from rising heights hit ever faster: every chunk of steps finds a
    shorter contact than the last, and the warning still comes once, naming the dt to use."""
    import warnings

    glass = dem.Material("glass", E=5e6, nu=0.3, density=2500.0, friction=0.3, restitution=0.6)
    sim = dem.Simulation(gravity=(0.0, 0.0, -9.81))
    sim.add_material(glass)
    sim.set_contact("glass", "glass", law="hertz-mindlin", damping="thornton")
    sim.add_box((0, 0, 0), (0.02, 0.004, 0.05), "glass")
    r = 5e-4
    heights = np.array([1.0, 4.0, 9.0, 16.0, 25.0]) * 1e-3       # impacts at 0.14 .. 0.7 m/s
    x = np.column_stack((np.arange(1, 6) * 3.5e-3, np.full(5, 2e-3), r + heights))
    sim.add_particles(x, np.full(5, r), "glass")
    sim.set_timestep(0.2, impact_velocity=0.05)      # chosen for slow impacts only
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        for _ in range(40):
            sim.run(int(2e-3 / sim.dt))
    msgs = [str(w.message) for w in seen if "resolves the shortest contact" in str(w.message)]
    assert len(msgs) == 1, msgs
    assert f"use dt <= " in msgs[0] and "impact_velocity" in msgs[0]
    kept = [w for w in sim.stats.warnings if "resolves the shortest contact" in w]
    assert len(kept) == 1
    # the kept line reports the worst contact of the whole run, the warning an earlier one
    from dem.simulation import _round_down
    assert f"only {_round_down(sim.stats.steps_per_contact):.3g} steps" in kept[0]
    assert _round_down(19.99) == pytest.approx(19.9) and _round_down(3.4296e-7) == pytest.approx(3.42e-7)
    assert kept[0] != msgs[0]
