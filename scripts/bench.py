"""Run one benchmark: ``scripts/bench.sh NAME [--json] [--quick]``; the last line is JSON."""
from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from registry import discover  # noqa: E402
from verify import _clean  # noqa: E402


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(prog="scripts/bench.sh")
    ap.add_argument("name", nargs="?")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--quick", action="store_true", help="small sizes, for a smoke run")
    args = ap.parse_args(argv)
    benches = discover("BENCHMARKS")
    if args.list or not args.name:
        for name in sorted(benches):
            doc = (benches[name].__doc__ or "").strip().splitlines()
            print(f"{name:24s} {doc[0] if doc else ''}")
        return 0
    if args.name not in benches:
        print(f"unknown benchmark {args.name!r}; known: {', '.join(sorted(benches))}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    res = benches[args.name](quick=args.quick)
    out = {"benchmark": args.name, **res,
           "command": "scripts/bench.sh " + " ".join(shlex.quote(a) for a in argv),
           "date": time.strftime("%Y-%m-%d"), "wall_s": round(time.perf_counter() - t0, 3)}
    print(json.dumps(_clean(out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
