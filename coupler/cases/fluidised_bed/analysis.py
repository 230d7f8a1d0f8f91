"""Reading a fluidisation experiment: per-step means of dP(t), U_mf from the fixed-bed line
and the plateau, bed height, and bubble statistics from void-fraction fields.

Units: U superficial velocity [m/s], dP frictional pressure drop [Pa], t [s], z heights [m].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .theory import slope_through_origin


@dataclass(frozen=True)
class StepRecord:
    """Statistics of dP over the averaging window of one velocity step.

    mean, std [Pa]; drift [Pa]: mean of the window's second half less that of its first half
    (a settled step drifts by no more than its fluctuations); n_samples in the window.
    """

    mean: float
    std: float
    drift: float
    n_samples: int

    def settled(self, tolerance: float) -> bool:
        """True when |drift| is within `tolerance` [Pa] or within two standard errors."""
        sem = self.std / max(np.sqrt(self.n_samples / 2.0), 1.0)
        return abs(self.drift) <= max(tolerance, 2.0 * sem)


def step_statistics(t, dP, t_start: float, t_end: float, average_fraction: float = 0.5) -> StepRecord:
    """Statistics of dP(t) over the last `average_fraction` of the step [t_start, t_end].

    t: ndarray(float, shape=(m,)) [s], increasing; dP: ndarray(float, shape=(m,)) [Pa].
    """
    if not 0.0 < average_fraction <= 1.0:
        raise ValueError(f"average_fraction must lie in (0, 1], got {average_fraction!r}")
    if not t_end > t_start:
        raise ValueError(f"t_end ({t_end}) must exceed t_start ({t_start})")
    t = np.asarray(t, dtype=float)
    dP = np.asarray(dP, dtype=float)
    if t.shape != dP.shape:
        raise ValueError(f"t and dP must have the same shape: {t.shape} vs {dP.shape}")
    t_from = t_end - average_fraction * (t_end - t_start)
    sel = (t > t_from) & (t <= t_end)
    window = dP[sel]
    if window.size < 2:
        raise ValueError(f"fewer than 2 samples of dP in ({t_from:.6g}, {t_end:.6g}] s: "
                         "write dP more often or hold the step longer")
    half = window.size // 2
    return StepRecord(mean=float(window.mean()), std=float(window.std()),
                      drift=float(window[half:].mean() - window[:half].mean()),
                      n_samples=int(window.size))


@dataclass(frozen=True)
class KneeFit:
    """The fixed-bed line dP = slope U through the origin and the plateau dP = plateau.

    slope [Pa s/m], plateau [Pa], u_mf = plateau / slope [m/s]; n_fixed: how many of the
    lowest velocities were on the line; residual: root-mean-square misfit [Pa].
    """

    slope: float
    plateau: float
    u_mf: float
    n_fixed: int
    residual: float


def fit_knee(U, dP, min_points: int = 2) -> KneeFit:
    """Split the rising curve into a fixed-bed line through the origin and a plateau.

    Every split with at least `min_points` on each side is tried; the one with the least
    total squared misfit wins (the line by least squares through the origin, the plateau by
    its mean). U_mf is where the two intersect. For a curve that is exactly
    min(k U, P) sampled on both sides of the knee, k, P and P/k come back to rounding.
    """
    U = np.asarray(U, dtype=float)
    dP = np.asarray(dP, dtype=float)
    if U.shape != dP.shape or U.ndim != 1:
        raise ValueError(f"U and dP must be 1-d arrays of equal length: {U.shape} vs {dP.shape}")
    if min_points < 1:
        raise ValueError(f"min_points must be >= 1, got {min_points}")
    if U.size < 2 * min_points:
        raise ValueError(f"need at least {2 * min_points} velocities to fit a knee, got {U.size}")
    order = np.argsort(U, kind="stable")
    U, dP = U[order], dP[order]
    if np.any(U <= 0.0):
        raise ValueError("U must be > 0 at every point of the curve")
    best = None
    for k in range(min_points, U.size - min_points + 1):
        slope = slope_through_origin(U[:k], dP[:k])
        plateau = float(dP[k:].mean())
        sse = float(np.sum((dP[:k] - slope * U[:k]) ** 2) + np.sum((dP[k:] - plateau) ** 2))
        if best is None or sse < best[0]:
            best = (sse, k, slope, plateau)
    sse, k, slope, plateau = best
    if slope <= 0.0:
        raise ValueError("the fixed-bed points do not rise with U: no fixed-bed line")
    return KneeFit(slope=slope, plateau=plateau, u_mf=plateau / slope, n_fixed=k,
                   residual=float(np.sqrt(sse / U.size)))


def bed_height(z, floor: float = 0.0) -> float:
    """Equivalent bed height [m]: twice the mean particle-centre height above `floor`.

    Exact for a bed of uniform solid fraction resting on the floor; insensitive to the few
    particles a bursting bubble throws up. z: ndarray(float, shape=(n,)) [m].
    """
    z = np.asarray(z, dtype=float)
    if z.size == 0:
        raise ValueError("bed_height needs at least one particle")
    return 2.0 * float(np.mean(z - floor))


def solids_velocity(t, height) -> float:
    """Mean vertical velocity of the particles [m/s] over samples of the bed height.

    With the height H = 2 <z> (:func:`bed_height`), d<z>/dt = (1/2) dH/dt: half the slope of a
    least-squares line through (t [s], H [m]). A soft bed keeps rising for a while after each
    velocity step while the gas takes up its weight (its contacts unload), and the gas sees
    that motion: see :func:`theory.slip_velocity`.
    """
    t = np.asarray(t, dtype=float)
    h = np.asarray(height, dtype=float)
    if t.shape != h.shape or t.size < 2:
        raise ValueError(f"t and height must be 1-D of the same length >= 2, got {t.shape} and {h.shape}")
    tc = t - t.mean()
    denom = float(np.dot(tc, tc))
    if denom == 0.0:
        raise ValueError("the height samples must span a time interval")
    return 0.5 * float(np.dot(tc, h - h.mean())) / denom


def in_bed_mask(cell_z_top, height: float):
    """Cells whose whole extent lies below the bed surface: ndarray(bool, shape=(ncell,)).

    cell_z_top: ndarray(float, shape=(ncell,)) [m], top face height of each cell.
    """
    return np.asarray(cell_z_top, dtype=float) <= height


def bubble_fraction(eps, mask, threshold: float = 0.8):
    """Fraction of the in-bed cells with eps > threshold, per snapshot.

    eps: ndarray(float, shape=(nt, ncell)) or (ncell,) [-]; mask: ndarray(bool,
    shape=(ncell,)) or (nt, ncell). Returns ndarray(float, shape=(nt,)) (NaN where no cell
    is in the bed).
    """
    if not 0.0 < threshold < 1.0:
        raise ValueError(f"threshold must lie in (0, 1), got {threshold!r}")
    eps = np.atleast_2d(np.asarray(eps, dtype=float))
    mask = np.broadcast_to(np.asarray(mask, dtype=bool), eps.shape)
    counts = mask.sum(axis=1)
    hits = ((eps > threshold) & mask).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, hits / np.maximum(counts, 1), np.nan)


def eps_fluctuation(eps, mask) -> float:
    """Mean over the in-bed cells of the standard deviation of eps in time [-].

    eps: ndarray(float, shape=(nt, ncell)); mask: ndarray(bool, shape=(ncell,)).
    A fixed bed gives 0; passing bubbles make it rise.
    """
    eps = np.asarray(eps, dtype=float)
    mask = np.asarray(mask, dtype=bool)
    if eps.ndim != 2 or eps.shape[0] < 2:
        raise ValueError("eps must be (nt >= 2, ncell) for a fluctuation in time")
    if not mask.any():
        return float("nan")
    return float(eps[:, mask].std(axis=0).mean())


def wall_vertical_forces(contacts: dict) -> tuple[float, float]:
    """Vertical force the walls exert on the particles [N]: (side walls, floor and lid).

    contacts: ``sim.contacts()``. A wall's rows have j < 0; a side wall is one whose normal is
    more horizontal than vertical. In a narrow column the side walls carry part of the bed by
    friction (and the floor all of it at rest), so the pressure drop of a fluidised bed is the
    weight less these forces (averaged over a hold, where the bed's momentum does not grow).
    """
    w = np.asarray(contacts["j"]) < 0
    if not w.any():
        return 0.0, 0.0
    n = np.asarray(contacts["normal"])[w]
    fz = np.asarray(contacts["normal_force"])[w] * n[:, 2] + np.asarray(contacts["tangential_force"])[w][:, 2]
    side = np.abs(n[:, 2]) < 0.5
    return float(fz[side].sum()), float(fz[~side].sum())
