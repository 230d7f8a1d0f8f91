"""The fluidised-bed trade sweep's --quick plumbing (the CI-sized sweep), without running a bed:
the case's run is replaced by a closed form of the setting, so each row's error is known
exactly. Checked: the quick labels exist on their axes and are all run (none is left pending
as expensive); each quick axis yields at least two measured values, its reference being the
most accurate quick value (error 0) and the other's error the closed form's; the shipped
setting is one run shared by every axis; the warm-up runs once, before the first run and
never when nothing is left to run; the last stdout line is the JSON summary; and merging a
quick sweep into the shipped rules file keeps every value the full sweep measured."""
from __future__ import annotations

import dataclasses
import json
import math
import shutil

import pytest

from coupler.trade import bed, cases, rules
from coupler.trade.sweep import _is_shipped, main, setting_key, sweep

BED = cases.CASES["fluidised-bed"]
BASE = {"u_mf": 4.0e-3, "slope": 6.4, "plateau": 25.6, "expansion": 1.18, "mean_overlap": 4.3e-3,
        "coordination": 4.8}


def _offset(setting: dict) -> float:
    """The fake figures' relative offset from the shipped run's: one term per setting entry."""
    s = {**bed.DEFAULTS, **setting}
    return (0.02 * math.log10(s["E_factor"] / bed.DEFAULTS["E_factor"])
            + 0.01 * (20.0 / s["steps_per_contact"] - 1.0)
            + 0.001 * (s["coupling_interval"] / 50 - 1.0)
            + 0.03 * (s["void_fraction"] != "divided") + 0.1 * (s["drag"] != "di-felice")
            + 0.005 * (s["cell_dp"] != 4) + 0.002 * (s["seed"] != 20021))


def _fake_run(calls):
    def run(setting, out_dir):
        bed.check_setting(setting)
        calls.append(("run", setting_key(BED, setting)))
        f = 1.0 + _offset(setting)
        cpu = 28.5 * 20.0 / {**bed.DEFAULTS, **setting}["steps_per_contact"]
        return {"figures": {k: v * f for k, v in BASE.items()},
                "analytic": {"u_mf": BASE["u_mf"], "slope": BASE["slope"], "plateau": BASE["plateau"]},
                "cost": {"wall_s": cpu, "cpu_s": cpu, "particle_steps_per_s": 1e6, "dt_s": 2.6e-6,
                         "dem_steps_per_coupling_step": 50.0, "wall_per_sim_s": cpu / 0.046,
                         "tau_p_over_fluid_dt": 157.0}}
    return run


@pytest.fixture()
def fake_bed(monkeypatch):
    calls = []
    case = dataclasses.replace(BED, run=_fake_run(calls), warmup=lambda out: calls.append(("warmup", str(out))))
    monkeypatch.setitem(cases.CASES, "fluidised-bed", case)
    return calls


def _quick_axes():
    return {n: ax for n, ax in BED.axes.items() if ax.quick}


def test_quick_labels_are_values_of_their_axes():
    for case in cases.CASES.values():
        for name, ax in case.axes.items():
            labels = [v.label for v in ax.values]
            assert len(set(labels)) == len(labels), (case.name, name)
            assert set(ax.quick) <= set(labels), (case.name, name, ax.quick)
            # a quick value marked expensive would stay pending in the quick sweep
            assert not any(v.expensive for v in ax.values if v.label in ax.quick), (case.name, name)
    quick = _quick_axes()
    # every advised axis of the bed and the drag spread are in the quick sweep, each with an
    # error (or spread) against cost pair; the shipped run is one of each pair
    assert set(quick) == {"E", "dt", "coupling", "cells", "drag"}
    for name, ax in quick.items():
        assert len(ax.quick) >= 2, name
        assert sum(_is_shipped(BED, ax, lab) for lab in ax.quick) == 1, name


def test_quick_sweep_rows_references_and_errors(fake_bed, tmp_path):
    res = sweep("fluidised-bed", quick=True, out=tmp_path / "q", rules=tmp_path / "rules.json", plots=False,
                log=lambda *a: None)
    quick = _quick_axes()
    assert res["rows"] == res["done"] == sum(len(ax.quick) for ax in quick.values())
    assert res["pending"] == res["failed"] == 0
    # one run per distinct setting, the shipped one shared; the warm-up first, once
    runs = [c for c in fake_bed if c[0] == "run"]
    assert len(runs) == len({k for _, k in runs}) == res["runs_executed"] == res["rows"] - (len(quick) - 1)
    assert [c[0] for c in fake_bed].count("warmup") == 1 and fake_bed[0][0] == "warmup"
    data = json.loads((tmp_path / "q" / "trade.json").read_text())
    assert set(data["axes"]) == set(quick)
    rows = data["rows"]
    assert [(r["axis"], r["label"]) for r in rows] == [(n, v.label) for n, ax in quick.items()
                                                      for v in ax.values if v.label in ax.quick]
    for name, ax in quick.items():
        mine = [r for r in rows if r["axis"] == name]
        settings = {v.label: v.setting for v in ax.values}
        if ax.kind == "spread":
            ship = next(r for r in mine if _is_shipped(BED, ax, r["label"]))
            for r in mine:
                expect = abs((1 + _offset(settings[r["label"]])) / (1 + _offset(settings[ship["label"]])) - 1)
                assert r["deviation"] == pytest.approx(expect, rel=1e-9, abs=1e-15)
            continue
        if ax.reference == "analytic":
            assert not any(r["is_reference"] for r in mine)
            for r in mine:
                assert r["error"] == pytest.approx(abs(_offset(settings[r["label"]])), rel=1e-9, abs=1e-15)
            continue
        # most-accurate: the most accurate quick value (the last listed) is the run compared against
        ref = [r for r in mine if r["is_reference"]]
        assert [r["label"] for r in ref] == [mine[-1]["label"]] == [data["axes"][name]["reference_run"]]
        assert ref[0]["error"] == 0.0
        f_ref = 1 + _offset(settings[ref[0]["label"]])
        for r in mine[:-1]:
            expect = abs((1 + _offset(settings[r["label"]])) / f_ref - 1)
            assert expect > 1e-4 and r["error"] == pytest.approx(expect, rel=1e-9)
    # a second sweep on the same directory runs nothing, and compiles nothing
    n = len(fake_bed)
    again = sweep("fluidised-bed", quick=True, out=tmp_path / "q", rules=None, plots=False, log=lambda *a: None)
    assert len(fake_bed) == n and again["runs_executed"] == 0 and again["warmup_s"] is None
    assert again["done"] == res["done"]


def test_quick_sweep_keeps_the_full_rules(fake_bed, tmp_path, capsys):
    """A quick sweep merged into the shipped rules file changes none of the values the full
    sweep measured (its references differ: its errors would be worse data), and the last
    stdout line is the sweep's JSON summary."""
    path = tmp_path / "rules.json"
    shutil.copy(rules.RULES, path)
    before = json.loads(path.read_text())["cases"]["fluidised-bed"]
    assert main(["fluidised-bed", "--quick", "--out", str(tmp_path / "q"), "--rules", str(path)]) == 0
    last = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert last["case"] == "fluidised-bed" and last["done"] == last["rows"] > 0
    assert set(last["plots"]) == set(_quick_axes()) | {"pareto"}
    after = json.loads(path.read_text())["cases"]["fluidised-bed"]
    assert after == before
    # into an empty rules file the quick values go in, marked; a full sweep then replaces them
    fresh = tmp_path / "fresh.json"
    sweep("fluidised-bed", quick=True, out=tmp_path / "q", rules=fresh, plots=False, log=lambda *a: None)
    dt = json.loads(fresh.read_text())["cases"]["fluidised-bed"]["axes"]["dt"]
    assert [v["label"] for v in dt["values"]] == list(BED.axes["dt"].quick)
    assert all(v["quick"] and v["status"] == "done" for v in dt["values"])
    sweep("fluidised-bed", axes=["dt"], out=tmp_path / "full", rules=fresh, plots=False, log=lambda *a: None)
    dt = json.loads(fresh.read_text())["cases"]["fluidised-bed"]["axes"]["dt"]
    done = {v["label"]: v for v in dt["values"] if v["status"] == "done"}
    assert set(BED.axes["dt"].quick) <= set(done) and not any(v["quick"] for v in done.values())
    # against the full axis's most accurate run measured (N=40; N=80 is --all): N=20's error is now larger
    assert dt["reference_run"] == "N=40"
    assert done["N=20"]["error"] == pytest.approx(abs((1 + _offset({"steps_per_contact": 20.0}))
                                                      / (1 + _offset({"steps_per_contact": 40.0})) - 1), rel=1e-9)
    # with --all the reference is the value the axis names (N=80), not the finest run (N=100)
    sweep("fluidised-bed", axes=["dt"], out=tmp_path / "full", rules=fresh, plots=False, log=lambda *a: None,
          all_values=True)
    dt = json.loads(fresh.read_text())["cases"]["fluidised-bed"]["axes"]["dt"]
    assert BED.axes["dt"].most_accurate == dt["reference_run"] == "N=80" != BED.axes["dt"].values[-1].label
    errs = {v["label"]: v["error"] for v in dt["values"]}
    assert errs["N=80"] == 0.0 and errs["N=100"] == pytest.approx(abs((1 + _offset({"steps_per_contact": 100.0}))
                                                                      / (1 + _offset({"steps_per_contact": 80.0})) - 1))
