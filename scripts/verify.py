"""Run one verification case: ``scripts/verify.sh NAME [--json] [--quick]``.

The last line printed is always one JSON object:
``{"case": NAME, "passed": ..., "metrics": ..., "reference": ..., "tolerance": ...}``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from registry import discover  # noqa: E402


def _clean(obj):
    """JSON cannot hold NaN/inf: write them as strings so the line stays parseable."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        try:
            obj = obj.item()
        except (ValueError, AttributeError):
            obj = obj.tolist()
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    return obj


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/verify.sh")
    ap.add_argument("name", nargs="?")
    ap.add_argument("--list", action="store_true", help="list the verification cases")
    ap.add_argument("--json", action="store_true", help="end with one JSON line (always done)")
    ap.add_argument("--quick", action="store_true", help="the reduced variant used by the test suite")
    args = ap.parse_args(argv)
    cases = discover("CASES")
    if args.list or not args.name:
        for name in sorted(cases):
            doc = (cases[name].__doc__ or "").strip().splitlines()
            print(f"{name:32s} {doc[0] if doc else ''}")
        return 0
    if args.name not in cases:
        print(f"unknown case {args.name!r}; known: {', '.join(sorted(cases))}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    try:
        res = cases[args.name](quick=args.quick)
    except Exception as exc:  # a crash is a failed case, still reported as JSON
        traceback.print_exc()
        res = {"passed": False, "metrics": {}, "reference": {}, "tolerance": {},
               "error": f"{type(exc).__name__}: {exc}"}
    out = {"case": args.name, "passed": bool(res.get("passed")),
           "metrics": res.get("metrics", {}), "reference": res.get("reference", {}),
           "tolerance": res.get("tolerance", {})}
    for k, v in res.items():
        if k not in out and k != "passed":
            out[k] = v
    out["wall_s"] = round(time.perf_counter() - t0, 3)
    print(json.dumps(_clean(out)))
    return 0 if out["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
