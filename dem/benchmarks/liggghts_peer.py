"""The peer of the dem-bed benchmark: the same scene in LIGGGHTS 3.8.0 (Debian package).

`ensure_liggghts()` installs Debian's `liggghts` when it is missing and this process may use
apt-get (the benchmark's own install step; it is not part of scripts/setup.sh).
`run_liggghts(...)` writes a data file and an input script for one phase of the scene and
returns LIGGGHTS' own "Loop time" of the timed run (set-up and file reading excluded, as the
engine's timing excludes its set-up), plus the mean height after the run as a check that both
codes ran the same physics.

Scene model in LIGGGHTS: `pair_style gran model hertz tangential history` (Hertz with
Mindlin's no-slip tangential spring, Coulomb limit, restitution through its Tsuji-type
damping), the same six walls as `fix wall/gran ... primitive`, `fix nve/sphere`, gravity,
bin neighbour list with the same skin, checked every step.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

LIGGGHTS_NAME = "LIGGGHTS 3.8.0 (Debian package)"


def ensure_liggghts(allow_install: bool = True) -> str | None:
    """Path of the `liggghts` binary, installing the Debian package if needed and allowed."""
    exe = shutil.which("liggghts")
    if exe or not allow_install:
        return exe
    apt = shutil.which("apt-get")
    if apt is None or (hasattr(os, "geteuid") and os.geteuid() != 0):
        return None
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    try:
        subprocess.run([apt, "install", "-y", "--no-install-recommends", "liggghts"], env=env,
                       check=True, timeout=900, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired):
        return None
    return shutil.which("liggghts")


def write_data(path: Path, x: np.ndarray, radius: float, density: float, lo, hi) -> None:
    """LIGGGHTS data file (atom_style granular: id type diameter density x y z) [SI]."""
    lines = ["LIGGGHTS data file written by dem.benchmarks.dem_bed", "",
             f"{len(x)} atoms", "1 atom types", "",
             f"{lo[0]:.10g} {hi[0]:.10g} xlo xhi", f"{lo[1]:.10g} {hi[1]:.10g} ylo yhi",
             f"{lo[2]:.10g} {hi[2]:.10g} zlo zhi", "", "Atoms", ""]
    d = 2.0 * radius
    body = "\n".join(f"{i + 1} 1 {d:.10g} {density:.10g} {p[0]:.12g} {p[1]:.12g} {p[2]:.12g}"
                     for i, p in enumerate(x))
    path.write_text("\n".join(lines) + "\n" + body + "\n")


def input_script(data_file: str, lo, hi, *, E: float, nu: float, friction: float,
                 restitution: float, dt: float, steps: int, skin: float,
                 gravity: float = 9.81) -> str:
    walls = []
    for k, ax in enumerate("xyz"):
        walls.append(f"fix w{ax}0 all wall/gran model hertz tangential history "
                     f"primitive type 1 {ax}plane {lo[k]:.10g}")
        walls.append(f"fix w{ax}1 all wall/gran model hertz tangential history "
                     f"primitive type 1 {ax}plane {hi[k]:.10g}")
    return "\n".join([
        "atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
        "communicate single vel yes", "units si", "processors 1 1 1",
        f"read_data {data_file}",
        f"neighbor {skin:.10g} bin", "neigh_modify delay 0 every 1 check yes",
        f"fix m1 all property/global youngsModulus peratomtype {E:.10g}",
        f"fix m2 all property/global poissonsRatio peratomtype {nu:.10g}",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 1 {restitution:.10g}",
        f"fix m4 all property/global coefficientFriction peratomtypepair 1 {friction:.10g}",
        "pair_style gran model hertz tangential history", "pair_coeff * *",
        f"timestep {dt:.10g}",
        f"fix grav all gravity {gravity:.10g} vector 0.0 0.0 -1.0",
        *walls,
        "fix integr all nve/sphere",
        "variable zmean equal xcm(all,z)",
        "thermo_style custom step atoms ke v_zmean", f"thermo {steps}",
        "thermo_modify norm no lost error",
        f"run {steps}", ""])


_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def run_liggghts(exe: str, workdir: Path, x: np.ndarray, *, radius: float, density: float,
                 lo, hi, steps: int, timeout: float = 1800.0, **material) -> dict:
    """Run one phase in LIGGGHTS (serial). Returns loop seconds, particle-steps/s, mean z."""
    workdir.mkdir(parents=True, exist_ok=True)
    write_data(workdir / "bed.data", x, radius, density, lo, hi)
    (workdir / "in.bed").write_text(input_script("bed.data", lo, hi, steps=steps, **material))
    proc = subprocess.run([exe, "-in", "in.bed", "-echo", "none", "-log", "log.bed"],
                          cwd=workdir, capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ, OMP_NUM_THREADS="1"))
    out = proc.stdout + proc.stderr
    m = _LOOP.search(out)
    if proc.returncode != 0 or m is None:
        raise RuntimeError(f"LIGGGHTS failed (rc {proc.returncode}): {out[-2000:]}")
    loop_s, nsteps, natoms = float(m.group(1)), int(m.group(3)), int(m.group(4))
    if natoms != len(x):
        raise RuntimeError(f"LIGGGHTS lost particles: {natoms} of {len(x)} left")
    # the thermo line at the last step: step atoms ke zmean
    zmean = float("nan")
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[0] == str(nsteps) and parts[1] == str(natoms):
            zmean = float(parts[3])
    return {"loop_s": loop_s, "particle_steps_per_s": natoms * nsteps / loop_s,
            "mean_z": zmean, "steps": nsteps}
