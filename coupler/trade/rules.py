"""The measured speed/accuracy rules (``coupler/trade/rules.json``): written by the trade study
(scripts/trade.sh), read by the advisor (scripts/advise.sh CASE --error E).

File layout: ``{"cases": {case: {"measured", "quick", "shipped", "cost_model", "figures",
"axes": {axis: {"kind", "reference", "shipped", "rule", "values": [{"label", "setting",
"status", "quick", "error", "errors", "cost", "cost_ratio", "wall_s", ...}]}}}}}``. A sweep merges
value by value: a measured value replaces the one before, except that a value a quick sweep
measured (``"quick": true``: its error is against the most accurate quick value) never
replaces one a full sweep measured; a quick sweep does not erase or overwrite what a full one
measured, and a later full sweep replaces its values.

Advice for an error budget B over the figures F (all of the case's by default): the error
axes share the budget equally (errors of axes assumed to add: each axis gets B / n); on each
the cheapest measured value whose largest error over F is within its share is chosen (none:
the most accurate measured value, flagged); costs multiply, so the predicted cost is the
shipped run's times the product of the chosen values' cost ratios. Spread axes (the drag law)
are reported as spreads, never chosen; so are studies (``"advised": false``: an axis whose
settings another axis spans, such as the bed's packing modulus against its E axis).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

RULES = Path(__file__).resolve().parent / "rules.json"


def load(path=RULES) -> dict:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no measured rules; run scripts/trade.sh CASE first")
    return json.loads(path.read_text())


def merge(path, case, meta: dict, summary: dict) -> Path:
    """Merge one sweep's summary into the rules file (atomic write)."""
    path = Path(path)
    data = json.loads(path.read_text()) if path.is_file() else {"_doc": __doc__.splitlines()[0], "cases": {}}
    entry = data["cases"].setdefault(case.name, {"axes": {}})
    quick = bool(meta.get("quick"))
    if not (quick and any(_full(v) for ax in entry["axes"].values() for v in ax.get("values", []))):
        entry.update({k: v for k, v in meta.items() if k != "quick"})
    for name, ax in summary.items():
        old = entry["axes"].get(name, {})
        by_label = {v["label"]: v for v in old.get("values", [])}
        for v in ax["values"]:
            prev = by_label.get(v["label"])
            if prev is None or prev["status"] != "done" or (v["status"] == "done" and not (v.get("quick") and _full(prev))):
                by_label[v["label"]] = v
        # the axis's own entries (shipped, reference_run) stay those of the full sweep
        head = {k: ax[k] for k in ax if k != "values"}
        if quick and any(_full(v) for v in old.get("values", [])):
            head = {k: v for k, v in old.items() if k not in ("values", "rule")}
        order = [v.label for v in case.axes[name].values]
        vals = [by_label[k] for k in order if k in by_label]
        # cost ratios against the shipped value of the merged set
        ship = next((v for v in vals if v["label"] == ax["shipped"]), None)
        if ship and ship.get("cost"):
            for v in vals:
                v["cost_ratio"] = v["cost"] / ship["cost"] if v.get("cost") else None
        from .sweep import rule_text

        entry["axes"][name] = {**head, "values": vals, "rule": rule_text(case.axes[name], vals)}
    tmp = path.with_suffix(".tmp")
    from .sweep import clean

    tmp.write_text(json.dumps(clean(data), indent=1) + "\n")
    tmp.replace(path)
    return path


def _full(v: dict) -> bool:
    """A value a full sweep measured (values written before the quick mark count as full)."""
    return v.get("status") == "done" and not v.get("quick", False)


def _err(v: dict, figures) -> float:
    if v.get("status") != "done":
        return math.nan
    errs = v.get("errors") or {}
    if figures:
        vals = [errs[f] for f in figures if f in errs and errs[f] is not None and math.isfinite(errs[f])]
        return max(vals) if vals else math.nan
    e = v.get("error")
    return e if e is not None else math.nan


def advise(case_name: str, budget: float, figures=None, path=RULES) -> dict:
    """The cheapest measured settings whose summed error stays within ``budget`` (relative)."""
    from .cases import get_case

    if not (isinstance(budget, (int, float)) and 0.0 < budget < 1.0):
        raise ValueError(f"--error = {budget}: must be a relative error in (0, 1), e.g. 0.02 for 2 %")
    case = get_case(case_name)
    data = load(path)
    entry = data["cases"].get(case.name)
    if entry is None:
        raise ValueError(f"{path}: no measured rules for {case.name}; run scripts/trade.sh {case.name}")
    figures = list(figures or case.default_figures or [])
    bad = [f for f in figures if f not in case.figures]
    if bad:
        raise ValueError(f"--figures {','.join(bad)}: not figures of {case.name}; its figures: {list(case.figures)}")
    axes = entry["axes"]
    err_axes = [a for a, ax in axes.items() if ax["kind"] == "error" and ax.get("advised", True)
                and any(math.isfinite(_err(v, figures)) for v in ax["values"])]
    share = budget / max(len(err_axes), 1)
    chosen, ratio, total, skipped = {}, 1.0, 0.0, []
    for name in err_axes:
        ax = axes[name]
        done = [v for v in ax["values"] if math.isfinite(_err(v, figures)) and v.get("cost_ratio")]
        if not done:        # errors but no cost ratio (the shipped value's cost not measured): not advised
            skipped.append(name)
            continue
        ok = [v for v in done if _err(v, figures) <= share]
        if ok:
            pick, met = min(ok, key=lambda v: v["cost_ratio"]), True
        else:
            pick, met = min(done, key=lambda v: _err(v, figures)), False
        chosen[name] = {"label": pick["label"], "setting": pick["setting"], "error": _err(pick, figures),
                        "cost_ratio": pick["cost_ratio"], "meets_share": met, "share": share,
                        "shipped": ax.get("shipped"),
                        "pending": [v["label"] for v in ax["values"] if v.get("status") == "pending"],
                        "failed": [v["label"] for v in ax["values"] if v.get("status") == "failed"]}
        ratio *= pick["cost_ratio"]
        total += _err(pick, figures)
    spreads = {a: ax["rule"] for a, ax in axes.items() if ax["kind"] == "spread"}
    studies = {a: ax["rule"] for a, ax in axes.items() if ax["kind"] == "error" and not ax.get("advised", True)}
    ship_cost = None
    for ax in axes.values():
        ship = next((v for v in ax["values"] if v["label"] == ax.get("shipped") and v.get("cost")), None)
        if ship:
            ship_cost = ship["cost"]
            break
    setting = {}
    for c in chosen.values():
        setting.update(c["setting"])
    pred = {"cost_ratio_to_shipped": ratio}
    if ship_cost:
        pred["cost"] = ship_cost * ratio
        if case.cost_model == "cpu":
            pred["cpu_s_of_trade_run"] = ship_cost * ratio
    return {"case": case.name, "budget": budget, "figures": figures or list(case.figures), "setting": setting,
            "axes": chosen, "not_advised": skipped, "predicted_error_sum": total, "meets_budget": all(c["meets_share"] for c in chosen.values()),
            "predicted": pred, "cost_model": case.cost_model, "spreads": spreads, "studies": studies, "measured": entry.get("measured"),
            "rules_file": str(path)}


def format_advice(a: dict) -> str:
    unit = {"steps": "s of wall per simulated second of one particle",
            "cpu": "CPU s for one trade run (one core: about its wall on a quiet machine)"}.get(
        a["cost_model"], "s of wall per simulated second")
    where = a["rules_file"]
    root = str(Path(__file__).resolve().parents[2]) + "/"
    where = where[len(root):] if where.startswith(root) else where
    lines = [f"trade rules for {a['case']} (measured {a['measured']}, {where}): error budget "
             f"{100 * a['budget']:g} % over {', '.join(a['figures'])}, shared by {len(a['axes'])} axes"]
    for name, c in a["axes"].items():
        flag = "" if c["meets_share"] else f"  (none within {100 * c['share']:.2g} %: the most accurate measured)"
        lines.append(f"  {name:9s} {c['label']:16s} error {100 * c['error']:.3g} %  cost x{c['cost_ratio']:.3g} "
                     f"of the shipped ({c['shipped']}){flag}"
                     + (f"  [not measured: {', '.join(c['pending'])}]" if c["pending"] else "")
                     + (f"  [failed: {', '.join(c['failed'])}]" if c.get("failed") else ""))
    p = a["predicted"]
    lines.append(f"  predicted: error <= {100 * a['predicted_error_sum']:.3g} % (sum), cost x{p['cost_ratio_to_shipped']:.3g}"
                 + (f", {p['cost']:.3g} {unit}" if p.get("cost") else ""))
    if a.get("not_advised"):
        lines.append(f"  not advised (no measured cost ratio): {', '.join(a['not_advised'])}")
    for name, text in a["spreads"].items():
        lines.append(f"  {name}: {text}")
    for name, text in a.get("studies", {}).items():
        lines.append(f"  {name} (not chosen, docs/trade-offs.md): {text}")
    return "\n".join(lines)
