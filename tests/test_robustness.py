"""The robustness table (coupler/verification/robustness_table.json): every bad input and fault
ends in a clear error naming its entry within 30 s, leaves no process behind and loses nothing."""
import json

from coupler.verification.robustness_cases import load_table, robustness


def test_table_has_both_bridges_and_every_category():
    rows = load_table()
    assert len(rows) >= 60
    cats = {r["category"] for r in rows}
    assert {"unknown key", "type", "missing", "range", "case", "fault", "restart", "api"} <= cats
    for cat in ("case", "fault"):
        assert {r.get("bridge") for r in rows if r["category"] == cat} == {"file", "mpi"}
    # every error row names something the user can find in their input
    assert all(r["expect"] for r in rows if r.get("outcome", "error") == "error" and r["category"] != "fault")


def test_every_bad_input_and_fault_ends_clearly(tmp_path):
    res = robustness(out_dir=str(tmp_path))
    recs = json.loads((tmp_path / "robustness.json").read_text())
    bad = [(r["name"], r["rc"], r["missing"], r["leftover_pids"], r["lost"], r.get("tail", "")[-300:])
           for r in recs if not r["passed"]]
    assert not bad, bad
    assert res["passed"] and res["metrics"]["cases"] == len(load_table())
    assert max(r["wall_s"] for r in recs) < 30.0
