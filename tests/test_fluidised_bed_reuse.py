"""Reusing a run's outputs: the settled bed (packing.npz) as the start of another run, and the
raw records (records.npz, run.json) re-analysed by --post-only into the same results."""
import json
import math

import numpy as np
import pytest

from coupler.cases.fluidised_bed import packing
from coupler.cases.fluidised_bed.run import post_only, run_bed
from coupler.cases.fluidised_bed.settings import load_settings

SHORT = {"packing": {"settle_time": 0.01, "quench_time": 0.002, "quench_interval": 0.001},
         "protocol": {"factors_up": [0.3, 0.6, 2.0, 3.0], "factors_down": [],
                      "hold_fixed": 0.003, "hold_fluid": 0.004, "ramp": 0.0005,
                      "sample_interval": 0.0005}}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    out = tmp_path_factory.mktemp("bed") / "run"
    settings = load_settings("quick", overrides=SHORT)
    res = run_bed(settings, out, render=False, log=lambda *a: None)
    return out, settings, res


def test_post_only_reproduces_the_analysis_exactly(finished):
    out, _, res = finished
    first = (out / "post" / "steps.csv").read_bytes()
    series = (out / "post" / "pressure_drop_series.csv").read_bytes()
    again = post_only(out, render=False, log=lambda *a: None)
    assert (out / "post" / "steps.csv").read_bytes() == first
    assert (out / "post" / "pressure_drop_series.csv").read_bytes() == series
    assert again["metrics"] == res["metrics"]


def test_records_hold_every_fluid_step(finished):
    out, _, res = finished
    meta = json.loads((out / "run.json").read_text())
    assert meta["complete"] is True
    with np.load(out / "records.npz") as z:
        assert len(z["t_dp"]) == meta["cost"]["coupling_steps"] == len(res["series"]["t"])
        np.testing.assert_array_equal(z["dp"] - z["hydro"], res["series"]["dP"])


def test_saved_packing_loads_with_the_same_settings(finished):
    out, settings, res = finished
    sim = packing.load_packing(out / "packing.npz", settings)
    assert len(sim.state.x) == settings.n_particles
    again = packing.measure_packing(sim, settings).as_dict()
    for key in ("eps_bulk", "height", "coordination_all", "rattlers"):
        assert again[key] == res["packing"][key]


@pytest.mark.parametrize("override, names", [
    ({"stiffness": {"E_run": 2e5}}, "'materials'"),
    ({"particles": {"friction": 0.5}}, "'materials'"),
    ({"n_particles": 2000}, "n_particles"),
])
def test_packing_made_with_other_settings_is_refused(finished, override, names):
    out, _, _ = finished
    other = load_settings("quick", overrides={**SHORT, **override})
    with pytest.raises(ValueError, match=names):
        packing.load_packing(out / "packing.npz", other)


def test_missing_packing_file_is_named(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        packing.load_packing(tmp_path / "nope.npz", load_settings("quick"))


def test_restiffened_bed_keeps_its_packing():
    """A bed packed at E_pack and carried over to E_run = 3 E_pack keeps its geometry: the
    particles stay where they were (median sideways move under 1 % of d, under 1 % of them
    beyond 0.1 d: rattlers), and the void fraction moves by less than 0.005, so runs at the two
    stiffnesses share the fixed-bed line."""
    settings = load_settings("quick", overrides={
        "stiffness": {"E_run": 3e5, "E_pack": 1e5}, "packing": {"resettle_time": 0.004}})
    E_pack = packing.packing_modulus(settings)
    soft = packing.build_simulation(settings, E=E_pack, dt=packing.settle_timestep(settings, E_pack))
    assert soft.materials[0].E == 1e5
    packing.settle(soft, settings)
    stiff = packing.restiffen(soft, settings)
    assert stiff.materials[0].E == 3e5 and stiff.dt < soft.dt
    d = settings.props.d
    # the new simulation keeps the soft one's particle ids; rows of both follow their rebuilds
    x_stiff = np.asarray(stiff.state.x)[np.argsort(np.asarray(stiff.state.pid))]
    x_soft = np.asarray(soft.state.x)[np.argsort(np.asarray(soft.state.pid))]
    assert np.array_equal(np.sort(stiff.state.pid), np.sort(soft.state.pid))
    shift = (x_stiff - x_soft) / d
    # sideways: the network stays; upwards the bed rises by its shrinking overlaps (~0.03 d)
    moved = np.hypot(shift[:, 0], shift[:, 1])
    assert np.median(moved) < 0.01
    assert np.mean(moved > 0.1) < 0.01
    assert 0.0 < np.mean(shift[:, 2]) < 0.1
    e_soft = packing.measure_packing(soft, settings).eps_bulk
    e_stiff = packing.measure_packing(stiff, settings).eps_bulk
    assert abs(e_stiff - e_soft) < 0.005


@pytest.mark.parametrize("variant", ["quick", "small", "full"])
def test_every_variant_pours_for_longer_than_its_fill_falls(variant):
    """The quenches at the end of the settling must find the bed landed: the pour
    (settle_time - quench_time) outlasts the free fall of the fill's highest sphere onto the
    packed bed's top, sqrt(2 drop / g). (The full variant once poured for 0.02 s against a
    0.032 s fall: its quenches stopped it mid-air, 4.5 mm high with coordination 2.)"""
    settings = load_settings(variant)
    E = packing.packing_modulus(settings)
    sim = packing.build_simulation(settings, E=E, dt=packing.settle_timestep(settings, E))
    drop, t_fall = packing.fall_time(sim, settings)
    assert t_fall == pytest.approx(math.sqrt(2 * drop / settings.props.g), rel=1e-12)
    assert drop > 0.5 * packing.fill_height(settings) - settings.props.d   # a fill, not a packed bed
    pk = settings.raw["packing"]
    assert pk["settle_time"] - pk["quench_time"] > 1.5 * t_fall


def test_a_pour_shorter_than_the_fall_is_warned():
    settings = load_settings("quick", overrides={"packing": {"settle_time": 0.012, "quench_time": 0.004}})
    E = packing.packing_modulus(settings)
    sim = packing.build_simulation(settings, E=E, dt=packing.settle_timestep(settings, E))
    with pytest.warns(UserWarning, match=r"packing\.settle_time .* shorter than the fill's fall") as rec:
        packing.settle(sim, settings)
    assert any("= 0.008 s is shorter" in str(w.message) for w in rec)


def test_a_packing_of_one_law_starts_a_run_of_another_through_packing_contact_law(tmp_path):
    over = {"n_particles": 30, "dem": {"contact_law": "hertz-no-slip"}}
    noslip = load_settings("quick", overrides=over)
    sim = packing.build_simulation(noslip)
    packing.save_packing(sim, tmp_path / "packing.npz")
    mindlin = {**over, "dem": {"contact_law": "hertz-mindlin"}}
    with pytest.raises(ValueError, match="'contacts' differs"):
        packing.load_packing(tmp_path / "packing.npz", load_settings("quick", overrides=mindlin))
    carried = load_settings("quick", overrides={**mindlin, "packing": {"contact_law": "hertz-no-slip"}})
    assert packing.packing_contact_law(carried) == "hertz-no-slip"
    assert packing.run_contact_law(carried) == "hertz-mindlin"
    loaded = packing.load_packing(tmp_path / "packing.npz", carried)
    assert loaded.to_config()["contacts"] == sim.to_config()["contacts"]
    run = packing.restiffen(loaded, carried)
    tangential = {c["tangential"] for c in run.to_config()["contacts"]}
    assert tangential == {"mindlin-deresiewicz"}
    # the carried-over bed (the run's own packing.npz) loads again with the same settings
    packing.save_packing(run, tmp_path / "carried.npz")
    again = packing.load_packing(tmp_path / "carried.npz", carried)
    np.testing.assert_array_equal(np.asarray(again.state.x), np.asarray(run.state.x))
