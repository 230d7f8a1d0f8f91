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


def list_or_check(found: dict, name: str | None, list_all: bool, what: str, width: int) -> int | None:
    """With ``list_all`` or no ``name``, print each entry of ``found`` with the first line of its
    docstring and return 0; for an unknown ``name`` say so on stderr and return 2; else None."""
    if list_all or not name:
        for key in sorted(found):
            doc = (found[key].__doc__ or "").strip().splitlines()
            print(f"{key:{width}s} {doc[0] if doc else ''}")
        return 0
    if name not in found:
        print(f"unknown {what} {name!r}; known: {', '.join(sorted(found))}", file=sys.stderr)
        return 2
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/verify.sh")
    ap.add_argument("name", nargs="?")
    ap.add_argument("--list", action="store_true", help="list the verification cases")
    ap.add_argument("--json", action="store_true", help="end with one JSON line (always done)")
    ap.add_argument("--quick", action="store_true", help="the reduced variant used by the test suite")
    args = ap.parse_args(argv)
    cases = discover("CASES")
    rc = list_or_check(cases, args.name, args.list, "case", 32)
    if rc is not None:
        return rc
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
