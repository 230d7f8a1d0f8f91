"""Benchmark `dem-bed`: throughput, memory and JIT time of the DEM engine on a walled bed.

Scene: monodisperse spheres d = 1 mm, density 2500 kg/m^3, E = 5 MPa,
nu = 0.3, friction 0.5, restitution 0.9 (particles and walls alike), a closed box of six
plane walls, gravity 9.81 m/s^2, dt = 1e-5 s, skin 0.1 d, N = 20,000 and 100,000.

- phase (a): 2,000 steps of free settling from a cubic lattice of spacing 1.1 d (each point
  jittered by up to +-0.04 d with a fixed seed, so the columns can collapse); neighbour-list
  rebuilds dominate.
- phase (b): 2,000 steps of the settled dense bed. The bed is settled once, untimed, by the
  engine from the phase (a) lattice with restitution 0.3 (damps the pour quickly) and
  friction 0.1 (packs densely), until the kinetic energy is below 1e-11 J per particle; it is
  cached under build/bench-cache/. Both codes start phase (b) from the same positions at
  rest with the benchmark's material (friction 0.5, restitution 0.9).
The bed is twice as wide as deep (box 1.1 d * ceil((2N)^(1/3)) wide) to keep settling short.

Each engine measurement runs in a fresh subprocess with NUMBA_NUM_THREADS = 1 or 2, JIT
warmed on two small scenes first (64 spheres, and one just above SMALL_SCENE for the parallel
loops); the timed call is `sim.run(2000)` after a one-step set-up
(the first neighbour build). The peer, LIGGGHTS 3.8.0 (Debian package), runs the same
positions and steps serially in the same invocation; its own "Loop time" is used.
Peak memory: the worker's peak resident size during the run (VmHWM, reset after the warm-up
through /proc/self/clear_refs) minus its resident size at that point, per particle; where the
reset is refused, ru_maxrss after the run minus after the warm-up (which can hide part of the
run under the warm-up's own peak, and reads low). JIT: time from a fresh interpreter to the
end of a 10-step run of a small scene, with an empty NUMBA_CACHE_DIR and kernel directory
(cold) and again with them filled (warm).

`--quick`: N = 2,000, 200 steps per phase (a smoke run; the figures mean little).
"""
from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from dem.benchmarks.liggghts_peer import LIGGGHTS_NAME, ensure_liggghts, run_liggghts

ROOT = Path(__file__).resolve().parents[2]
CACHE = ROOT / "build" / "bench-cache"

SCENE = {"diameter": 1.0e-3, "density": 2500.0, "E": 5.0e6, "nu": 0.3, "friction": 0.5,
         "restitution": 0.9, "dt": 1.0e-5, "gravity": 9.81, "spacing_factor": 1.1,
         "jitter_factor": 0.04, "skin_factor": 0.1, "seed": 12345}
SETTLE_RESTITUTION = 0.3          # untimed settling only: damps the pour quickly
SETTLE_FRICTION = 0.1             # and lets it pack densely (coordination 5-6)
SETTLE_MAX_STEPS = 60_000
SETTLE_KE_PER_PARTICLE = 1e-11    # [J] (v_rms about 4 mm/s)
TARGETS = {"speed_vs_liggghts_serial": 1.5, "two_thread_speedup": 1.8,
           "bytes_per_particle": 1000.0, "jit_cold_s": 30.0, "jit_warm_s": 3.0}


# ------------------------------------------------------------------------ scene geometry
def box_and_lattice(n: int) -> tuple[np.ndarray, tuple, tuple]:
    """Jittered cubic lattice of n points [m] and the box (lo, hi) [m] that holds it.

    nx = ny = ceil((2 n)^(1/3)), nz = ceil(n / nx^2) (a bed twice as wide as deep, so that
    the untimed settling is short), filled from the bottom; the box is the lattice's
    footprint and 1.3x its height.
    """
    d = SCENE["diameter"]
    s = SCENE["spacing_factor"] * d
    nx = int(np.ceil((2.0 * n) ** (1.0 / 3.0)))
    nz = int(np.ceil(n / nx ** 2))
    g = (np.arange(nx) + 0.5) * s
    gz = (np.arange(nz) + 0.5) * s
    zz, yy, xx = np.meshgrid(gz, g, g, indexing="ij")            # z slowest: bottom first
    x = np.stack([xx.ravel(), yy.ravel(), zz.ravel()], axis=1)[:n].copy()
    rng = np.random.default_rng(SCENE["seed"])
    x += rng.uniform(-1.0, 1.0, size=x.shape) * SCENE["jitter_factor"] * d
    lo = (0.0, 0.0, 0.0)
    hi = (nx * s, nx * s, 1.3 * nz * s)
    return x, lo, hi


def build_sim(x, lo, hi, restitution=None, friction=None):
    """The benchmark scene in the engine (imported here: workers set threads first)."""
    import dem
    e = SCENE["restitution"] if restitution is None else restitution
    mu = SCENE["friction"] if friction is None else friction
    mat = dem.Material("bed", E=SCENE["E"], nu=SCENE["nu"], density=SCENE["density"],
                       friction=mu, restitution=e)
    sim = dem.Simulation(gravity=(0.0, 0.0, -SCENE["gravity"]),
                         skin=SCENE["skin_factor"] * SCENE["diameter"])
    sim.add_material(mat)
    sim.set_contact("bed", "bed", law="hertz-mindlin", damping="thornton")
    sim.overlap_tolerance = 0.05      # a settled bed under its own weight overlaps ~1 % of R
    sim.add_particles(x=np.ascontiguousarray(x, dtype=float), radius=0.5 * SCENE["diameter"],
                      material="bed")
    sim.add_box(lo=lo, hi=hi, material="bed")
    sim.dt = SCENE["dt"]
    return sim


def _maxrss_bytes() -> int:
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024   # Linux: kB


def _proc_status(key: str) -> int:
    """A size field of /proc/self/status (VmRSS, VmHWM) [bytes]."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    raise KeyError(key)


def _reset_peak() -> int | None:
    """Reset the peak resident size to the current one (Linux >= 4.0); that size [bytes], or
    None where the kernel refuses."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return _proc_status("VmRSS")
    except OSError:
        return None


# --------------------------------------------------------------------------- worker side
def _worker(spec: dict) -> dict:
    """Runs in a subprocess: one timed phase, or a settle, or a JIT-time probe."""
    t_start = time.perf_counter()
    import numba
    mode = spec["mode"]
    if mode == "jit":
        xs, lo, hi = box_and_lattice(spec.get("n", 64))
        sim = build_sim(xs, lo, hi)
        sim.run(10)
        return {"seconds": time.perf_counter() - t_start}
    # warm-up: compiles (or loads) every kernel the big run uses; the second scene is above
    # SMALL_SCENE, so the parallel loops (and the threading layer) are loaded before rss0 too,
    # and the memory figure is the run's data, not code
    from dem.integrator import SMALL_SCENE
    for n_warm in (64, SMALL_SCENE + 500):
        xs, lo_s, hi_s = box_and_lattice(n_warm)
        build_sim(xs, lo_s, hi_s).run(10)
    import gc
    gc.collect()
    rss0 = _maxrss_bytes()
    base = _reset_peak()
    data = np.load(spec["x_file"])
    x, lo, hi = data["x"], tuple(data["lo"]), tuple(data["hi"])
    if mode == "settle":
        import dem
        sim = build_sim(x, lo, hi, restitution=SETTLE_RESTITUTION, friction=SETTLE_FRICTION)
        steps = dem.insertion.pour_and_settle(sim, SETTLE_MAX_STEPS,
                                              ke_per_particle=SETTLE_KE_PER_PARTICLE,
                                              check_every=1000)
        order = sim.state.sorted_by_pid()
        np.savez(spec["out_file"], x=sim.state.x[order], lo=np.array(lo), hi=np.array(hi),
                 steps=steps)
        return {"steps": int(steps), "seconds": time.perf_counter() - t_start,
                "ke_per_particle": sim.kinetic_energy() / len(x)}
    sim = build_sim(x, lo, hi)
    sim.run(1)                                        # set-up: first neighbour build
    rebuilds0 = sim.stats.rebuilds
    t0 = time.perf_counter()
    sim.run(spec["steps"])
    seconds = time.perf_counter() - t0
    rss1 = _maxrss_bytes()
    peak = _proc_status("VmHWM") - base if base is not None else rss1 - rss0
    out = {"seconds": seconds, "threads": numba.get_num_threads(), "n": len(x),
           "steps": spec["steps"], "particle_steps_per_s": len(x) * spec["steps"] / seconds,
           "rebuilds": sim.stats.rebuilds - rebuilds0, "mean_z": float(sim.state.x[:, 2].mean()),
           "maxrss_after_warmup": rss0, "maxrss_after_run": rss1,
           "memory_measure": "VmHWM reset" if base is not None else "maxrss delta",
           "maxrss_delta_per_particle": (rss1 - rss0) / len(x),
           "bytes_per_particle": peak / len(x)}
    if spec.get("coordination"):
        out["coordination"] = float(np.mean(sim.coordination()))
    return out


def _spawn(spec: dict, threads: int, env_extra: dict | None = None, timeout=3600) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS="1")
    env.update(env_extra or {})
    proc = subprocess.run([sys.executable, "-m", "dem.benchmarks.dem_bed", "--worker",
                           json.dumps(spec)], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=timeout)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"benchmark worker failed (rc {proc.returncode}):\n"
                           f"{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    return json.loads(lines[-1])


# --------------------------------------------------------------------------- driver side
def _scene_key(n: int) -> str:
    text = json.dumps([SCENE, SETTLE_RESTITUTION, SETTLE_FRICTION, SETTLE_MAX_STEPS,
                       SETTLE_KE_PER_PARTICLE, n],
                      sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def _lattice_file(n: int, workdir: Path) -> Path:
    x, lo, hi = box_and_lattice(n)
    path = workdir / f"lattice-{n}.npz"
    np.savez(path, x=x, lo=np.array(lo), hi=np.array(hi))
    return path


def _settled_file(n: int, lattice: Path, log) -> tuple[Path, dict]:
    CACHE.mkdir(parents=True, exist_ok=True)
    path = CACHE / f"dem-bed-settled-{n}-{_scene_key(n)}.npz"
    if path.exists():
        return path, {"cached": True}
    log(f"settling N={n} (untimed, cached in {path.relative_to(ROOT)}) ...")
    tmp = path.with_suffix(".tmp.npz")
    info = _spawn({"mode": "settle", "x_file": str(lattice), "out_file": str(tmp)}, threads=2,
                  timeout=7200)
    os.replace(tmp, path)
    return path, info


def _jit_times() -> dict:
    with tempfile.TemporaryDirectory(prefix="dem-bed-jit-") as tmp:
        env = {"NUMBA_CACHE_DIR": str(Path(tmp) / "numba"),
               "DEMFOAM_KERNEL_DIR": str(Path(tmp) / "kernels")}
        t0 = time.perf_counter()
        cold = _spawn({"mode": "jit"}, threads=2, env_extra=env)
        cold_wall = time.perf_counter() - t0
        warm, warm_wall = [], []
        for _ in range(2):           # best of two: a warm run recompiles if sources changed
            t0 = time.perf_counter()
            warm.append(_spawn({"mode": "jit"}, threads=2, env_extra=env)["seconds"])
            warm_wall.append(time.perf_counter() - t0)
    return {"jit_cold_s": cold["seconds"], "jit_warm_s": min(warm),
            "jit_cold_process_s": cold_wall, "jit_warm_process_s": min(warm_wall)}


def dem_bed(quick: bool = False, log=None) -> dict:
    """dem-bed: particle-steps/s (1, 2 threads) vs LIGGGHTS, memory, JIT cold/warm."""
    log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    sizes = (2_000,) if quick else (20_000, 100_000)
    steps = 200 if quick else 2_000
    exe = ensure_liggghts()
    if exe is None:
        log("liggghts is not installed and could not be installed: no peer figures")
    metrics: dict = {}
    details: dict = {"scene": SCENE, "steps": steps, "peer": LIGGGHTS_NAME if exe else None,
                     "loadavg_start": os.getloadavg(), "cpus": os.cpu_count()}
    material = {"E": SCENE["E"], "nu": SCENE["nu"], "friction": SCENE["friction"],
                "restitution": SCENE["restitution"], "dt": SCENE["dt"],
                "skin": SCENE["skin_factor"] * SCENE["diameter"], "gravity": SCENE["gravity"]}
    with tempfile.TemporaryDirectory(prefix="dem-bed-") as tmpdir:
        work = Path(tmpdir)
        for n in sizes:
            lattice = _lattice_file(n, work)
            settled, settle_info = _settled_file(n, lattice, log)
            details[f"settle_{n}"] = settle_info
            for phase, xfile in (("a", lattice), ("b", settled)):
                key = f"n{n}_{phase}"
                spec = {"mode": "phase", "x_file": str(xfile), "steps": steps,
                        "coordination": phase == "b"}
                for threads in (1, 2):
                    log(f"engine N={n} phase ({phase}) {threads} thread(s) ...")
                    r = _spawn(spec, threads)
                    details[f"{key}_{threads}t"] = r
                    metrics[f"{key}_pss_{threads}t"] = r["particle_steps_per_s"]
                metrics[f"{key}_two_thread_speedup"] = (metrics[f"{key}_pss_2t"]
                                                        / metrics[f"{key}_pss_1t"])
                metrics[f"{key}_bytes_per_particle"] = details[f"{key}_1t"]["bytes_per_particle"]
                metrics[f"{key}_rebuilds"] = details[f"{key}_1t"]["rebuilds"]
                if phase == "b":
                    metrics[f"{key}_coordination"] = details[f"{key}_1t"]["coordination"]
                if exe:
                    log(f"LIGGGHTS N={n} phase ({phase}) serial ...")
                    data = np.load(xfile)
                    lr = run_liggghts(exe, work / f"lig-{key}", data["x"],
                                      radius=0.5 * SCENE["diameter"], density=SCENE["density"],
                                      lo=tuple(data["lo"]), hi=tuple(data["hi"]), steps=steps,
                                      **material)
                    details[f"{key}_liggghts"] = lr
                    metrics[f"{key}_liggghts_pss"] = lr["particle_steps_per_s"]
                    metrics[f"{key}_ratio_1t_vs_liggghts"] = (metrics[f"{key}_pss_1t"]
                                                              / lr["particle_steps_per_s"])
                    metrics[f"{key}_ratio_2t_vs_liggghts"] = (metrics[f"{key}_pss_2t"]
                                                              / lr["particle_steps_per_s"])
                    metrics[f"{key}_mean_z_engine"] = details[f"{key}_1t"]["mean_z"]
                    metrics[f"{key}_mean_z_liggghts"] = lr["mean_z"]
        log("JIT cold / warm ...")
        metrics.update(_jit_times())
    metrics["bytes_per_particle_max"] = max(v for k, v in metrics.items()
                                            if k.endswith("_bytes_per_particle"))
    details["loadavg_end"] = os.getloadavg()
    targets = _check_targets(metrics, sizes, bool(exe))
    return {"metrics": metrics, "targets": targets, "details": details,
            "all_targets_met": all(t["met"] for t in targets.values())}


def _check_targets(m: dict, sizes, have_peer: bool) -> dict:
    out = {}
    for n in sizes:
        for ph in ("a", "b"):
            k = f"n{n}_{ph}"
            if have_peer:
                out[f"{k}_vs_liggghts"] = {
                    "value": m[f"{k}_ratio_1t_vs_liggghts"],
                    "target": f">= {TARGETS['speed_vs_liggghts_serial']}",
                    "met": m[f"{k}_ratio_1t_vs_liggghts"] >= TARGETS["speed_vs_liggghts_serial"]}
            out[f"{k}_two_threads"] = {
                "value": m[f"{k}_two_thread_speedup"],
                "target": f">= {TARGETS['two_thread_speedup']}",
                "met": m[f"{k}_two_thread_speedup"] >= TARGETS["two_thread_speedup"]}
    out["memory"] = {"value": m["bytes_per_particle_max"],
                     "target": f"<= {TARGETS['bytes_per_particle']} B/particle",
                     "met": m["bytes_per_particle_max"] <= TARGETS["bytes_per_particle"]}
    out["jit_cold"] = {"value": m["jit_cold_s"], "target": f"<= {TARGETS['jit_cold_s']} s",
                       "met": m["jit_cold_s"] <= TARGETS["jit_cold_s"]}
    out["jit_warm"] = {"value": m["jit_warm_s"], "target": f"<= {TARGETS['jit_warm_s']} s",
                       "met": m["jit_warm_s"] <= TARGETS["jit_warm_s"]}
    return out


BENCHMARKS = {"dem-bed": dem_bed}


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        print(json.dumps(_worker(json.loads(sys.argv[2]))), flush=True)
    else:
        print(json.dumps(dem_bed(quick="--quick" in sys.argv)))
