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
from verify import _clean, list_or_check  # noqa: E402


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(prog="scripts/bench.sh")
    ap.add_argument("name", nargs="?")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--quick", action="store_true", help="small sizes, for a smoke run")
    args = ap.parse_args(argv)
    benches = discover("BENCHMARKS")
    rc = list_or_check(benches, args.name, args.list, "benchmark", 24)
    if rc is not None:
        return rc
    t0 = time.perf_counter()
    res = benches[args.name](quick=args.quick)
    out = {"benchmark": args.name, **res,
           "command": "scripts/bench.sh " + " ".join(shlex.quote(a) for a in argv),
           "date": time.strftime("%Y-%m-%d"), "wall_s": round(time.perf_counter() - t0, 3)}
    print(json.dumps(_clean(out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
