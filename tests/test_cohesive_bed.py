"""The cohesive fluidised bed: the cohesion block (K, Gamma, softening), its contacts and
protocol, the advisor's inputs, and the verification cases cohesive-bed-k0 / -trend."""
import json
import math
from pathlib import Path

import pytest

from coupler.cases.fluidised_bed import cohesion as coh
from coupler.cases.fluidised_bed import packing
from coupler.cases.fluidised_bed.settings import load_settings

ROOT = Path(__file__).resolve().parents[1]
D, RHO, E, NU, G = 5e-5, 2650.0, 7e10, 0.3, 9.81


@pytest.mark.parametrize("K", [0.5, 1.0, 5.0])
def test_gamma_gives_K_weights_of_jkr_pull_off(K):
    from dem.contact.theory.adhesion import jkr_constants

    Gam = coh.gamma_for_K(K, D, RHO, G)
    p = coh.pair(D, RHO, E, NU)
    # the theory module's JKR pull-off (force control) for R* = R/2, against K m g
    assert jkr_constants(p["E_star"], p["R_star"], Gam)["N_c"] == pytest.approx(K * p["m"] * G, rel=1e-12)
    assert coh.K_for_gamma(Gam, D, RHO, G) == pytest.approx(K, rel=1e-12)


def test_softening_preserves_what_it_says():
    Gam = coh.gamma_for_K(5.0, D, RHO)
    E_run = 1e5
    # capture_velocity: the theory's elastic JKR capture speed is the same at both moduli
    g_cv = coh.softened_gamma(Gam, E_run, E, "capture_velocity")
    assert coh.capture_velocity(g_cv, D, RHO, E_run, NU) == pytest.approx(coh.capture_velocity(Gam, D, RHO, E, NU),
                                                                          rel=1e-10)
    assert g_cv == pytest.approx(Gam * (E_run / E) ** 0.4, rel=1e-14)
    # pull_off: Gamma (so N_c and K) unchanged, the capture speed rises as (E/E_run)^(1/3)
    g_po = coh.softened_gamma(Gam, E_run, E, "pull_off")
    assert g_po == Gam
    ratio = coh.capture_velocity(g_po, D, RHO, E_run, NU) / coh.capture_velocity(Gam, D, RHO, E, NU)
    assert ratio == pytest.approx((E / E_run) ** (1.0 / 3.0), rel=1e-10)


def test_tabor_matches_the_engine_formula():
    Gam = coh.gamma_for_K(5.0, D, RHO)
    p = coh.pair(D, RHO, E, NU)
    expected = (p["R_star"] * Gam ** 2 / (p["E_star"] ** 2 * 4e-10 ** 3)) ** (1 / 3)
    assert coh.tabor(Gam, D, E, NU) == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize("block, msg", [
    ({"K": -1}, "cohesion.K"), ({"K": "5"}, "cohesion.K"), ({"K": 1, "law": "dmt"}, "cohesion.law"),
    ({"K": 1, "preserve": "energy"}, "cohesion.preserve"), ({"K": 1, "law": "jkr-plastic"}, "yield_pressure"),
    ({"K": 1, "yield_pressure": 1e6}, "yield_pressure"), ({"K": 1, "hold_velocity": 0.0}, "hold_velocity"),
    ({"K": 1, "colour": 1}, "unknown"), ({"K": 1, "walls": "yes"}, "cohesion.walls"),
])
def test_bad_cohesion_block_names_the_entry(block, msg):
    with pytest.raises(ValueError, match=msg):
        load_settings("quick", overrides={"cohesion": block})


def test_dry_settings_carry_no_cohesion_and_keep_the_protocol():
    dry = load_settings("quick")
    assert "cohesion" not in dry.raw and not coh.is_cohesive(dry)
    up, down = coh.protocol_factors(dry, 3.5e-3)
    assert up == dry.raw["protocol"]["factors_up"] and down == dry.raw["protocol"]["factors_down"]
    wet = load_settings("quick", overrides={"cohesion": {"K": 5}})
    up, _ = coh.protocol_factors(wet, 4e-3)
    # 0.01 m/s at U_mf,ref = 4 mm/s: factor 2.5, between the rising 2 and 4
    assert up == [0.3, 0.6, 2.0, 2.5, 4.0, 8.0]


def test_contacts_dry_for_K0_and_pack_stage_adhesive_in_run():
    x = [[1e-4, 1e-4, 3e-4]]
    dry = packing.build_simulation(load_settings("quick"), x=x).to_config()
    k0 = packing.build_simulation(load_settings("quick", overrides={"cohesion": {"K": 0}}), x=x).to_config()
    assert k0 == dry
    s5 = load_settings("quick", overrides={"cohesion": {"K": 5}})
    run = {tuple(c["materials"]): c for c in packing.build_simulation(s5, x=x).to_config()["contacts"]}
    assert run[("glass", "glass")]["normal"] == "jkr"
    assert run[("glass", "glass")]["interface_energy"] == pytest.approx(coh.gamma_for_K(5, D, RHO), rel=1e-14)
    assert run[("glass", "wall")]["normal"] == "hertz"          # walls stay dry by default
    pack = packing.build_simulation(s5, x=x, stage="pack").to_config()
    assert pack == dry                                          # pack: dry by default
    cv = load_settings("quick", overrides={"cohesion": {"K": 5, "preserve": "capture_velocity", "walls": True}})
    c = {tuple(c["materials"]): c for c in packing.build_simulation(cv, x=x).to_config()["contacts"]}
    assert c[("glass", "wall")]["normal"] == "jkr"
    assert c[("glass", "glass")]["interface_energy"] == pytest.approx(
        coh.gamma_for_K(5, D, RHO) * (1e5 / E) ** 0.4, rel=1e-12)


def test_advisor_files_are_generated_from_bed_json(tmp_path):
    from coupler.advisor import advise, cohesion_lines
    from coupler.cases.cohesive_bed.run import write_advisor_files

    paths = write_advisor_files(tmp_path)
    for p in paths:
        committed = ROOT / "foam_cases" / "cohesiveBed" / p.name
        assert json.loads(committed.read_text()) == json.loads(p.read_text()), f"{committed} is stale"
    res = advise(tmp_path / "K5.json")
    c = res["cohesion"]
    assert c["K"] == 5.0 and c["K_run"] == pytest.approx(5.0, rel=1e-12)
    mat = next(iter(res["materials"].values()))
    # the engine's advisor reads the run's Gamma: its Bond number is K (weight of one particle)
    assert any("K = 5" in line for line in cohesion_lines(c))
    assert mat["inputs"]["E"] == 1e5


def test_cohesive_bed_k0_is_the_dry_bed():
    from coupler.cases.cohesive_bed.verification import cohesive_bed_k0

    res = cohesive_bed_k0(quick=True)
    assert res["passed"], res["metrics"]
    assert res["metrics"]["max_abs_difference"] == 0.0
    assert res["metrics"]["sha256_dry"] == res["metrics"]["sha256_K0"]


@pytest.mark.slow
def test_cohesive_bed_trend():
    from coupler.cases.cohesive_bed.verification import cohesive_bed_trend

    res = cohesive_bed_trend()
    c = res["metrics"]["checks"]
    assert c["u_fl_later"] and c["overshoot_larger"] and c["no_channel_K0"], res["metrics"]
    if not c["channel_K5"]:
        # measured 2026-12-16: the 16 dp bed lifts the K = 5 bed as one plug, no channel
        # (docs/cohesive-bed.md); the case reports passed = False until a bed shows one
        pytest.xfail(f"no channel at the hold for K = 5: {res['metrics']['channel_fraction_hold_K5']:.3f}")
    assert res["passed"], res["metrics"]


def test_a_dry_packing_file_starts_a_cohesive_run(tmp_path):
    over = {"n_particles": 30}
    dry = load_settings("quick", overrides=over)
    sim = packing.build_simulation(dry)
    packing.save_packing(sim, tmp_path / "packing.npz")
    wet = load_settings("quick", overrides={**over, "cohesion": {"K": 5}})
    loaded = packing.load_packing(tmp_path / "packing.npz", wet)      # pack = dry: accepted
    assert loaded.to_config()["contacts"] == sim.to_config()["contacts"]
    packed_wet = load_settings("quick", overrides={**over, "cohesion": {"K": 5, "pack": "cohesive"}})
    with pytest.raises(ValueError, match="contacts"):
        packing.load_packing(tmp_path / "packing.npz", packed_wet)


def test_jkr_plastic_yield_pressure_scales_with_the_modulus():
    s = load_settings("quick", overrides={"cohesion": {"K": 1, "law": "jkr-plastic", "yield_pressure": 1e9}})
    c = {tuple(c["materials"]): c for c in packing.build_simulation(s, x=[[1e-4, 1e-4, 3e-4]]).to_config()["contacts"]}
    gg = c[("glass", "glass")]
    assert gg["normal"] == "jkr-plastic"
    # p_y / E kept: 1 GPa at 70 GPa is 1.43 kPa at 0.1 MPa
    assert gg["yield_pressure"] == pytest.approx(1e9 * 1e5 / E, rel=1e-14)
    assert coh.describe(s.raw)["yield_pressure_run_Pa"] == pytest.approx(1e9 * 1e5 / E, rel=1e-14)


def test_full_hold_series_brackets_u_mf_and_ends_at_the_hold():
    # the headline bed's shortest series: two rising steps on each side of U_mf,ref (the knee
    # needs them) and Thornton's hold at 0.01 m/s as the last rising step, none falling
    from coupler.cases.cohesive_bed.protocols import BASE_VARIANT, series_overrides
    from coupler.cases.fluidised_bed import theory as th

    s = load_settings(BASE_VARIANT["full-hold"], overrides=series_overrides("full-hold", 5.0))
    assert s.n_particles == 100_000 and tuple(s.cells) == (10, 10, 50)
    eps = 0.42                                   # a settled bed's bulk void fraction, for U_mf,ref
    u_ref = th.u_mf_di_felice(eps, s.props, s.raw["coupling"]["formulation"])
    up, down = coh.protocol_factors(s, u_ref)
    assert down == []
    assert sum(f < 1.0 for f in up) == 2 and sum(f > 1.0 for f in up) == 3
    assert up == sorted(up) and up[-1] * u_ref == pytest.approx(0.01, rel=1e-12)
    # fixed steps held as long as the dry full protocol holds them: shorter holds let the
    # soft dry bed's creep move its knee (docs/cohesive-bed.md)
    for variant in ("full-hold", "full"):
        series = load_settings(BASE_VARIANT[variant], overrides=series_overrides(variant, 0.0))
        assert series.raw["protocol"]["hold_fixed"] == load_settings("full").raw["protocol"]["hold_fixed"]
