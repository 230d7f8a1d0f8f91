"""The speed/accuracy trade study: one setting varied at a time around a case's shipped run.

``python -m coupler.trade.sweep CASE [--axes A,B] [--quick] [--out DIR] [--collect] [--rules PATH]``
(``scripts/trade.sh``). Each distinct setting runs once (the shipped setting is shared by all
axes) and is kept as ``OUT/runs/<key>.json``, so a sweep cut off, or run axis by axis in the
background, resumes where it stopped; ``--collect`` runs nothing and reports what is there
(the rest as pending). Writes ``OUT/trade.csv`` (one row per axis value), one PNG per axis
(error against cost, log-log), ``OUT/pareto.png`` (every run), ``OUT/trade.json``, merges the
measured values into the rules file the advisor reads (coupler/trade/rules.json) and prints
one JSON object as its last line.

Error of a figure f: |f / f_ref - 1|, f_ref the analytic value (axes with reference
"analytic") or the figure of the axis's most accurate run (the value it names, or where that
is not run the most accurate one run); a run's error is the largest over
the figures with a reference. Cost: the case's wall per simulated second [s/s] (coupled bed),
the CPU seconds of one whole run (coupled bed: packing, coupled protocol and solver; less
sensitive than the wall to the other jobs of a shared machine), or for the single-particle
impact 1/dt at the sweep's median particle-step rate (its wall of a few milliseconds is timer
noise; what a long run pays scales with 1/dt).
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import os
import statistics
import sys
import time
import traceback
import warnings
from pathlib import Path

from .cases import CASES, get_case

ROOT = Path(__file__).resolve().parents[2]
RULES = Path(__file__).resolve().parent / "rules.json"


def clean(obj):
    """obj with every non-finite float as None (strict JSON)."""
    if isinstance(obj, dict):
        return {k: clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        return clean(obj.item())
    return obj


def setting_key(case, setting: dict) -> str:
    full = {**case.defaults, **setting}
    full = {k: v for k, v in full.items() if not (k in case.late_keys and v == case.defaults[k])}
    text = json.dumps(full, sort_keys=True, default=float)
    return hashlib.sha1(f"{case.name}:{text}".encode()).hexdigest()[:12]


def _axes(case, names, quick: bool) -> list:
    if names:
        bad = [n for n in names if n not in case.axes]
        if bad:
            raise ValueError(f"--axes {','.join(bad)}: not an axis of {case.name}; its axes: {list(case.axes)}")
    out = []
    for name in names or list(case.axes):
        ax = case.axes[name]
        vals = [v for v in ax.values if not quick or v.label in ax.quick]
        if quick and not vals and not names:
            continue        # an axis with no quick values (a study, the seeds) is left out of --quick
        out.append((ax, vals))
    return out


def run_one(case, setting: dict, out: Path, execute: bool = True, log=print) -> dict:
    """The record of one setting: from OUT/runs/<key>.json, or run now (execute) and saved."""
    key = setting_key(case, setting)
    path = out / "runs" / f"{key}.json"
    if path.is_file():
        return json.loads(path.read_text())
    if not execute:
        return {"key": key, "setting": setting, "status": "pending"}
    path.parent.mkdir(parents=True, exist_ok=True)
    holder = _lock(path.with_suffix(".lock"))
    if holder:
        # another sweep on this directory runs the setting now (its run directory is replaced
        # at the start of a run, so two at once would destroy each other's case)
        log(f"[trade] {key}: running in pid {holder}, left to it")
        return {"key": key, "setting": setting, "status": "pending", "note": f"running in pid {holder}"}
    try:
        if path.is_file():      # finished by another sweep while this one waited
            return json.loads(path.read_text())
        return _run_and_save(case, setting, out, key, path, log)
    finally:
        path.with_suffix(".lock").unlink(missing_ok=True)


def _lock(lock: Path) -> int:
    """Take the run's lock file; 0 when taken, else the pid of the live holder (a dead
    holder's lock is taken over)."""
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                pid = int(lock.read_text().strip() or 0)
                os.kill(pid, 0)
                return pid
            except (ValueError, ProcessLookupError, FileNotFoundError):
                lock.unlink(missing_ok=True)
                continue
            except PermissionError:
                return pid
        with os.fdopen(fd, "w") as fh:
            fh.write(str(os.getpid()))
        return 0
    return -1


def _run_and_save(case, setting, out, key, path, log) -> dict:
    log(f"[trade] {case.name}: running {setting or 'the shipped setting'} ({key})")
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    try:
        with warnings.catch_warnings():
            # the dt axis resolves contacts with fewer steps than the engine's 20 on purpose
            warnings.simplefilter("ignore", RuntimeWarning)
            res = case.run(setting, out / "runs" / key)
        rec = {"key": key, "setting": setting, "status": "done", "figures": res["figures"],
               "analytic": res.get("analytic") or {}, "cost": res["cost"],
               "wall_total_s": time.perf_counter() - t0,
               # the shared machine's 1-minute load at start and end: walls under load are upper bounds
               "load_average": f"{load0:.1f}-{os.getloadavg()[0]:.1f}", "finished": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}
    except Exception as exc:  # a setting that fails is a result (e.g. unstable): recorded, not fatal
        rec = {"key": key, "setting": setting, "status": "failed", "error": f"{type(exc).__name__}: {exc}",
               "trace": traceback.format_exc()[-2000:], "wall_total_s": time.perf_counter() - t0}
        log(f"[trade] {key} failed: {rec['error']}")
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(rec, indent=1, default=float))
    tmp.replace(path)
    return rec


def _rel(a, b) -> float:
    if a is None or b is None or not math.isfinite(a) or not math.isfinite(b) or b == 0:
        return math.nan
    return abs(a / b - 1.0)


def axis_rows(case, ax, vals, recs: dict) -> list:
    """One row per value: figures, per-figure errors (or deviations for a spread), cost."""
    figs = ax.figures or case.default_figures or case.figures
    shared = case.analytic() if case.analytic else {}
    ref_rec = None
    if ax.reference == "most-accurate":
        # the value the axis names most accurate; where it is not run (--quick, or a sweep
        # without --all), the most accurate one run (values are listed from the least to the most
        # accurate). A value past the named one (the bed's N = 100) is a row, not the reference
        named = recs.get(ax.most_accurate)
        ref_rec = named if named is not None and named.get("status") == "done" else next(
            (recs[v.label] for v in reversed(ax.values) if v.label in recs and recs[v.label].get("status") == "done"),
            None)
    rows = []
    for v in vals:
        rec = recs[v.label]
        row = {"case": case.name, "axis": ax.name, "kind": ax.kind, "label": v.label,
               "setting": json.dumps(v.setting, sort_keys=True), "key": rec["key"], "status": rec["status"],
               "is_reference": bool(ref_rec is not None and rec is ref_rec)}
        if rec["status"] == "done":
            f = rec["figures"]
            if ax.kind == "spread":
                ship = next((recs[w.label] for w in ax.values if w.label in recs and _is_shipped(case, ax, w.label)),
                            None)
                ref = ship["figures"] if ship and ship["status"] == "done" else {}
            elif ax.reference == "analytic":
                ref = {**shared, **rec.get("analytic", {})}
            else:
                ref = ref_rec["figures"] if ref_rec else {}
            errs = {k: _rel(f.get(k), ref.get(k)) for k in figs}
            finite = [e for e in errs.values() if math.isfinite(e)]
            row.update({k: f.get(k) for k in case.figures})
            row.update({f"err_{k}": errs[k] for k in figs})
            # per-figure errors of every figure (the advisor may select any); the run's error over figs
            for k in case.figures:
                if k not in figs:
                    row[f"err_{k}"] = _rel(f.get(k), ref.get(k))
            row["error"] = max(finite) if finite and ax.kind == "error" else math.nan
            row["deviation"] = max(finite) if finite and ax.kind == "spread" else math.nan
            row.update({k: rec["cost"].get(k) for k in ("wall_s", "particle_steps_per_s", "dem_steps_per_coupling_step",
                                                         "dt_s", "wall_per_sim_s", "tau_p_over_fluid_dt", "cpu_s")})
            row["load_average"] = rec.get("load_average")
            for k, a in rec.get("analytic", {}).items():
                row[f"over_analytic_{k}"] = f.get(k) / a if a else math.nan
        elif rec["status"] == "failed":
            row["note"] = rec.get("error", "")
        rows.append(row)
    return rows


def add_cost(case, rows: list) -> None:
    """The cost column (see the module doc)."""
    if case.cost_model == "steps":
        rates = [r["particle_steps_per_s"] for r in rows if r.get("particle_steps_per_s")]
        rate = statistics.median(rates) if rates else math.nan
        for r in rows:
            if r.get("dt_s"):
                r["cost"] = 1.0 / (r["dt_s"] * rate)
    elif case.cost_model == "cpu":
        for r in rows:
            if r.get("cpu_s"):
                r["cost"] = r["cpu_s"]
    else:
        for r in rows:
            if r.get("wall_per_sim_s"):
                r["cost"] = r["wall_per_sim_s"]


def summary(case, axes_rows: dict, quick: bool = False) -> dict:
    """Per axis: the values (error, cost, ratio to the shipped value's cost) and the rule.
    quick: each value is marked as measured by a --quick sweep (its error is against the most
    accurate quick value, not the axis's most accurate one), which the rules file never lets
    replace a full sweep's value."""
    out = {}
    for name, rows in axes_rows.items():
        ax = case.axes[name]
        ship = next((r for r in rows if _is_shipped(case, ax, r["label"])), None)
        base = ship.get("cost") if ship else None
        vals = []
        for r in rows:
            vals.append({"label": r["label"], "setting": json.loads(r["setting"]), "status": r["status"],
                         "quick": bool(quick),
                         "error": r.get("error"), "deviation": r.get("deviation"),
                         "errors": {k[4:]: r[k] for k in r if k.startswith("err_")},
                         "figures": {k: r.get(k) for k in case.figures if k in r},
                         "cost": r.get("cost"), "wall_s": r.get("wall_s"),
                         "cost_ratio": (r["cost"] / base) if base and r.get("cost") else None,
                         "tau_p_over_fluid_dt": r.get("tau_p_over_fluid_dt")})
        ref = next((r["label"] for r in rows if r.get("is_reference")), None)
        out[name] = {"kind": ax.kind, "advised": ax.advised, "reference": ax.reference,
                     "most_accurate": ax.most_accurate, "reference_run": ref,
                     "doc": ax.doc, "shipped": ship["label"] if ship else None, "values": vals,
                     "rule": rule_text(ax, vals)}
    return out


def _is_shipped(case, ax, label) -> bool:
    v = next(v for v in ax.values if v.label == label)
    return all(case.defaults.get(k) == val for k, val in v.setting.items())


def rule_text(ax, vals) -> str:
    done = [v for v in vals if v["status"] == "done"]
    if not done:
        return "pending: no value measured"
    if ax.kind == "spread":
        devs = [v["deviation"] for v in done if v["deviation"] is not None and math.isfinite(v["deviation"])]
        return (f"spread: figures move by up to {100 * max(devs):.3g} % from the shipped value"
                if devs else "spread: one value measured")
    if not ax.advised:   # a study: each value's largest error and cost, nothing to choose
        return "study: largest error " + ", ".join(
            f"{v['label']} {100 * v['error']:.2g} %" + (f" (cost x{v['cost_ratio']:.2g})" if v.get("cost_ratio") else "")
            for v in done if v["error"] is not None and math.isfinite(v["error"]))
    parts = []
    for budget in (0.01, 0.05):
        ok = [v for v in done if v["error"] is not None and math.isfinite(v["error"]) and v["error"] <= budget
              and v["cost"]]
        if ok:
            best = min(ok, key=lambda v: v["cost"])
            parts.append(f"cheapest within {100 * budget:g} %: {best['label']} (error {100 * best['error']:.2g} %)")
        else:
            parts.append(f"no measured value within {100 * budget:g} %")
    return "; ".join(parts)


def write_csv(path: Path, rows: list) -> None:
    cols = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else (f"{v:.12g}" if isinstance(v, float) else v)) for k, v in r.items()})


def sweep(case_name: str, axes=None, quick: bool = False, out=None, collect: bool = False, rules=RULES,
          plots: bool = True, log=print, all_values: bool = False) -> dict:
    case = get_case(case_name)
    out = Path(out) if out else ROOT / "results" / "trade" / (case.name + ("-quick" if quick else ""))
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    chosen = _axes(case, axes, quick)
    axes_rows, executed = {}, set()
    warmup_s = None
    for ax, vals in chosen:
        recs = {}
        for v in vals:
            run_it = not collect and (all_values or not v.expensive)
            before = (out / "runs" / f"{setting_key(case, v.setting)}.json").is_file()
            if run_it and not before and case.warmup is not None and warmup_s is None:
                # compile first, so that the first run's cost is its own (a cold numba cache
                # would otherwise bill its compile to whichever setting runs first)
                log(f"[trade] {case.name}: warm-up (compiling the kernels)")
                t_w = time.perf_counter()
                case.warmup(out / "warmup")
                warmup_s = time.perf_counter() - t_w
            recs[v.label] = run_one(case, v.setting, out, execute=run_it, log=log)
            if not before and recs[v.label]["status"] != "pending":
                executed.add(recs[v.label]["key"])
        axes_rows[ax.name] = axis_rows(case, ax, vals, recs)
    all_rows = [r for rows in axes_rows.values() for r in rows]
    add_cost(case, all_rows)
    summ = summary(case, axes_rows, quick)
    write_csv(out / "trade.csv", all_rows)
    pngs = {}
    if plots:
        from . import plots as pl
        pngs = pl.write_all(case, axes_rows, out)
    meta = {"case": case.name, "quick": quick, "measured": time.strftime("%Y-%m-%d", time.gmtime()),
            "shipped": case.shipped_note, "cost_model": case.cost_model, "figures": list(case.figures)}
    (out / "trade.json").write_text(json.dumps(clean({**meta, "axes": summ, "rows": all_rows}), indent=1))
    rules_path = None
    if rules:
        from . import rules as rl
        rules_path = str(rl.merge(rules, case, meta, clean(summ)))
    n_done = sum(r["status"] == "done" for r in all_rows)
    return {"case": case.name, "out_dir": str(out), "csv": str(out / "trade.csv"), "rows": len(all_rows),
            "done": n_done, "pending": sum(r["status"] == "pending" for r in all_rows),
            "failed": sum(r["status"] == "failed" for r in all_rows), "runs_executed": len(executed),
            "plots": {k: str(v) for k, v in pngs.items()}, "rules": rules_path, "warmup_s": warmup_s,
            "axes": {a: {"rule": s["rule"], "values": [{k: v[k] for k in ("label", "status", "error", "deviation", "cost")}
                                                      for v in s["values"]]} for a, s in summ.items()},
            "wall_s": time.perf_counter() - t0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/trade.sh", description=__doc__.splitlines()[0])
    ap.add_argument("case", help=f"trade case: {sorted(CASES)} (or a case directory of one)")
    ap.add_argument("--axes", default="", help="comma-separated axes (default: all of the case's)")
    ap.add_argument("--quick", action="store_true", help="the quick values of each axis")
    ap.add_argument("--out", default=None, help="output directory (default results/trade/CASE[-quick])")
    ap.add_argument("--collect", action="store_true", help="run nothing: report the runs already in OUT")
    ap.add_argument("--rules", default=str(RULES), help="rules file to merge into ('' for none)")
    ap.add_argument("--all", action="store_true", help="also the values marked expensive (otherwise pending)")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args(argv)
    axes = [a for a in args.axes.split(",") if a] or None
    try:
        res = sweep(args.case, axes, args.quick, args.out, args.collect, args.rules or None, not args.no_plots,
                    all_values=args.all)
    except ValueError as exc:
        print(json.dumps({"error": str(exc)}))
        return 2
    print(json.dumps(clean(res)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
