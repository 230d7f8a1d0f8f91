"""Particle insertion: lattice, random non-overlapping fill, pour and settle."""
from __future__ import annotations

import numpy as np


def lattice(lo, hi, spacing: float, offset: float | None = None) -> np.ndarray:
    """Points of a cubic lattice of ``spacing`` [m] inside the box [lo, hi] (n,3) [m].

    The first point sits ``offset`` (default spacing/2) inside lo on every axis."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    if not spacing > 0:
        raise ValueError(f"lattice spacing must be > 0 m, got {spacing}")
    if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
        raise ValueError(f"lattice box needs lo < hi, got {lo}, {hi}")
    off = 0.5 * spacing if offset is None else float(offset)
    axes = [np.arange(lo[a] + off, hi[a] - off + 1e-12 * spacing, spacing) for a in range(3)]
    g = np.meshgrid(*axes, indexing="ij")
    return np.stack([c.ravel() for c in g], axis=1)


def random_fill(lo, hi, n: int, radius, seed: int = 0, max_tries: int = 200) -> np.ndarray:
    """n non-overlapping sphere centres in [lo + r, hi - r] (n,3) [m], deterministic per seed.

    radius: scalar or (n,) [m]. Random sequential addition with a cell grid; raises
    ValueError when a sphere cannot be placed after max_tries attempts (too dense: RSA
    jams near a solid fraction of 0.38)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    r = np.broadcast_to(np.asarray(radius, float), (n,)).copy()
    if np.any(r <= 0):
        raise ValueError("radius must be > 0 m")
    if np.any(hi - lo <= 2 * r.max()):
        raise ValueError("random_fill box is smaller than one particle")
    rng = np.random.default_rng(seed)
    cs = 2.0 * r.max()
    nc = np.maximum(1, ((hi - lo) // cs).astype(int))
    cells: dict = {}
    x = np.empty((n, 3))
    for i in range(n):
        for _ in range(max_tries):
            p = lo + r[i] + rng.random(3) * (hi - lo - 2 * r[i])
            c = np.minimum(((p - lo) // cs).astype(int), nc - 1)
            ok = True
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    for dz in (-1, 0, 1):
                        for j in cells.get((c[0] + dx, c[1] + dy, c[2] + dz), ()):
                            if np.sum((x[j] - p) ** 2) < (r[i] + r[j]) ** 2:
                                ok = False
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                x[i] = p
                cells.setdefault(tuple(c), []).append(i)
                break
        else:
            raise ValueError(f"random_fill placed only {i} of {n} particles; use a larger box")
    return x


def pour_and_settle(sim, max_steps: int, ke_per_particle: float = 1e-9,
                    check_every: int = 500) -> int:
    """Run ``sim`` until the mean kinetic energy per particle [J] falls below the threshold
    (checked every ``check_every`` steps) or max_steps. Returns the number of steps run."""
    if max_steps <= 0 or check_every <= 0:
        raise ValueError("max_steps and check_every must be > 0")
    done = 0
    while done < max_steps:
        k = min(check_every, max_steps - done)
        sim.run(k)
        done += k
        if sim.kinetic_energy() / max(sim.state.n, 1) < ke_per_particle:
            break
    return done
