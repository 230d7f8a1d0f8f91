"""`dem-dry-scene`: a dry elastic scene does not pay for the contact family.

The same dense dem-bed scene (hertz-mindlin + Thornton damping, the dem-bed material) runs
with two copies of the engine:

* ``full``: the engine as it is, with every law of docs/contact-family.md registered;
* ``dry``:  a temporary copy of ``dem/`` with the contact-family law files removed (the
  engine without Thornton's contact family: Hertz, linear spring, the dampings, Mindlin-Deresiewicz).

Each run is a fresh subprocess (1 thread) that times ``sim.run(steps)`` after a warm-up.
Runs alternate full/dry so that a change of machine load hits both alike; the figure is the
best of ``repeats`` runs of each. It also reports whether both copies generated the same
kernel source for the scene (same file name = same hash of the emitted code), which is the
reason the speeds agree: the contact-family code is never compiled into a dry scene.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
# the contact family's laws; removing them gives the engine with the basic laws only
CONTACT_FAMILY_FILES = (
    "contact/normal/thornton_plastic.py", "contact/normal/jkr.py", "contact/normal/dmt.py",
    "contact/normal/jkr_plastic.py", "contact/normal/none.py",
    "contact/tangential/savkoor_briggs.py", "contact/bridge/liquid_bridge.py",
)


def _worker(n: int, steps: int) -> dict:
    import time

    import dem
    from dem.benchmarks.dem_bed import SCENE, build_sim

    d = SCENE["diameter"]
    nx = int(round(n ** (1.0 / 3.0)))
    g = (np.arange(nx) + 0.5) * 0.9995 * d          # touching cubic lattice: 6 contacts each
    zz, yy, xx = np.meshgrid(g, g, g, indexing="ij")
    x = np.stack([xx.ravel(), yy.ravel(), zz.ravel()], axis=1)
    hi = (nx * 0.9995 * d,) * 2 + (1.2 * nx * d,)
    sim = build_sim(x, (0.0, 0.0, 0.0), hi)
    sim.run(20)                                      # JIT and first neighbour build
    t0 = time.perf_counter()
    sim.run(steps)
    wall = time.perf_counter() - t0
    kdir = Path(os.environ["DEMFOAM_KERNEL_DIR"])
    return {"wall_s": wall, "rate": len(x) * steps / wall, "n": len(x),
            "kernels": sorted(p.name for p in kdir.glob("contact_*.py")),
            "dem_file": dem.__file__}


def _run(pythonpath: str | None, kernel_dir: str, n: int, steps: int) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS="1", DEMFOAM_KERNEL_DIR=kernel_dir)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    proc = subprocess.run([sys.executable, "-m", "dem.benchmarks.dry_scene", "--worker",
                           str(n), str(steps)], env=env, capture_output=True, text=True,
                          timeout=1800, cwd=pythonpath or str(ROOT))
    if proc.returncode != 0:
        raise RuntimeError(f"dry-scene worker failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def dry_scene(quick: bool = False) -> dict:
    """Dry hertz-mindlin scene: full engine vs engine without the contact family (1 thread)."""
    n, steps, repeats = (1_000, 200, 2) if quick else (8_000, 1_000, 3)
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "dry"
        shutil.copytree(ROOT / "dem", base / "dem",
                        ignore=shutil.ignore_patterns("__pycache__"))
        for rel in CONTACT_FAMILY_FILES:
            (base / "dem" / rel).unlink()
        kfull, kdry = Path(tmp) / "k_full", Path(tmp) / "k_dry"
        runs = {"full": [], "dry": []}
        for _ in range(repeats):
            runs["full"].append(_run(None, str(kfull), n, steps))
            runs["dry"].append(_run(str(base), str(kdry), n, steps))
    if not runs["dry"][0]["dem_file"].startswith(str(base)):
        raise RuntimeError("the dry copy was not the engine imported by its worker")
    best = {k: max(r["rate"] for r in v) for k, v in runs.items()}
    ratio = best["full"] / best["dry"]
    same_kernel = runs["full"][0]["kernels"] == runs["dry"][0]["kernels"]
    return {"metrics": {"particles": runs["full"][0]["n"], "steps": steps, "repeats": repeats,
                        "full_particle_steps_per_s": best["full"],
                        "dry_particle_steps_per_s": best["dry"],
                        "full_over_dry": ratio, "same_generated_kernel": same_kernel,
                        "all_rates": {k: [r["rate"] for r in v] for k, v in runs.items()}},
            "target": {"full_over_dry_min": 0.97},
            "met": bool(ratio >= 0.97 and same_kernel)}


BENCHMARKS = {"dem-dry-scene": dry_scene}

if __name__ == "__main__":
    if "--worker" in sys.argv:
        i = sys.argv.index("--worker")
        print(json.dumps(_worker(int(sys.argv[i + 1]), int(sys.argv[i + 2]))))
