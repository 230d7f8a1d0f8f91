"""CSV and PNG outputs of a fluidisation run (matplotlib with the Agg backend: no display).

Every function takes plain arrays in SI units and writes one file; plots show velocities in
mm/s and pressures in Pa for legibility.
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

CSV_COLUMNS = ("branch", "U_m_per_s", "U_over_Umf_ref", "dP_mean_Pa", "dP_std_Pa", "dP_drift_Pa",
               "bed_height_m", "bubble_fraction", "eps_fluctuation", "solids_velocity_m_per_s", "eps_bulk",
               "dP_over_di_felice_at_slip")


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(plt, fig, path, dpi: int) -> Path:
    """Lay out, write the PNG and free the figure (matplotlib keeps every open one)."""
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def write_steps_csv(path, rows) -> Path:
    """Write one row per velocity step; `rows` are dicts keyed by CSV_COLUMNS."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        for row in rows:
            missing = set(CSV_COLUMNS) - set(row)
            if missing:
                raise ValueError(f"CSV row lacks {sorted(missing)}")
            writer.writerow({k: (repr(float(row[k])) if isinstance(row[k], float) else row[k])
                             for k in CSV_COLUMNS})
    return path


def read_steps_csv(path) -> list[dict]:
    """Read a file written by write_steps_csv; numbers come back as float."""
    out = []
    with Path(path).open() as fh:
        for row in csv.DictReader(fh):
            out.append({k: (v if k == "branch" else float(v)) for k, v in row.items()})
    return out


def plot_pressure_drop(path, rows, fit=None, predicted: dict | None = None,
                       weight: float | None = None) -> Path:
    """dP against U, rising and falling, with the fitted line and plateau and the predictions.

    fit: analysis.KneeFit of the rising branch or None; predicted: {"label": (U, dP)} curves;
    weight: buoyant bed weight per area [Pa].
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for branch, marker, colour in (("up", "o", "tab:blue"), ("down", "s", "tab:orange")):
        sel = [r for r in rows if r["branch"] == branch]
        if sel:
            U = np.array([r["U_m_per_s"] for r in sel]) * 1e3
            dP = np.array([r["dP_mean_Pa"] for r in sel])
            err = np.array([r["dP_std_Pa"] for r in sel])
            ax.errorbar(U, dP, yerr=err, marker=marker, ls="-" if branch == "up" else "--",
                        color=colour, capsize=2, label=f"{'rising' if branch == 'up' else 'falling'} U")
    U_all = np.array([r["U_m_per_s"] for r in rows])
    u_grid = np.linspace(0.0, U_all.max() * 1.05, 200)
    for label, (u, dp) in (predicted or {}).items():
        ax.plot(np.asarray(u) * 1e3, dp, ls=":", lw=1.2, label=label)
    if weight is not None:
        ax.axhline(weight, color="k", lw=0.8, ls="-.", label=f"bed weight / area = {weight:.2f} Pa")
    if fit is not None:
        ax.plot(u_grid * 1e3, np.minimum(fit.slope * u_grid, fit.plateau), color="tab:green", lw=1.0,
                label=f"fit: U_mf = {fit.u_mf * 1e3:.2f} mm/s")
        ax.axvline(fit.u_mf * 1e3, color="tab:green", lw=0.6, ls=":")
    ax.set_xlabel("superficial gas velocity U [mm/s]")
    ax.set_ylabel("pressure drop [Pa]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(plt, fig, path, dpi=120)


def plot_versus_u(path, rows, key: str, ylabel: str, threshold: float | None = None,
                  u_mf: float | None = None) -> Path:
    """Any per-step column (bed height, bubble fraction, ...) against U, both branches."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    scale = 1e3 if key == "bed_height_m" else 1.0
    for branch, marker in (("up", "o-"), ("down", "s--")):
        sel = [r for r in rows if r["branch"] == branch]
        if sel:
            ax.plot([r["U_m_per_s"] * 1e3 for r in sel], [r[key] * scale for r in sel], marker,
                    label="rising U" if branch == "up" else "falling U")
    if threshold is not None:
        ax.axhline(threshold, color="k", lw=0.8, ls="-.", label=f"detection threshold {threshold:g}")
    if u_mf is not None:
        ax.axvline(u_mf * 1e3, color="tab:green", lw=0.8, ls=":", label=f"U_mf = {u_mf * 1e3:.2f} mm/s")
    ax.set_xlabel("superficial gas velocity U [mm/s]")
    ax.set_ylabel(ylabel)
    ax.set_xlim(left=0.0)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(plt, fig, path, dpi=120)


def plot_pressure_history(path, t, dP, schedule=None) -> Path:
    """dP against time, with the inlet velocity on a second axis when a schedule is given."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    ax.plot(np.asarray(t), np.asarray(dP), lw=0.7, color="tab:blue")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("pressure drop [Pa]", color="tab:blue")
    if schedule is not None:
        ax2 = ax.twinx()
        times, values = schedule.table()
        ax2.plot(times, np.asarray(values) * 1e3, color="tab:red", lw=0.8)
        ax2.set_ylabel("inlet U [mm/s]", color="tab:red")
        ax2.set_xlim(ax.get_xlim())
    ax.grid(alpha=0.3)
    return _save(plt, fig, path, dpi=120)


def plot_eps_slice(path, eps_xz, extent, title: str = "") -> Path:
    """A mid-plane void-fraction slice, eps_xz: ndarray(float, shape=(nz, nx)) [-];
    extent = (x0, x1, z0, z1) [m]."""
    plt = _pyplot()
    eps_xz = np.asarray(eps_xz, dtype=float)
    x0, x1, z0, z1 = extent
    height = 4.5
    width = max(1.6, height * (x1 - x0) / (z1 - z0) + 1.2)
    fig, ax = plt.subplots(figsize=(width, height))
    im = ax.imshow(eps_xz, origin="lower", extent=(x0 * 1e3, x1 * 1e3, z0 * 1e3, z1 * 1e3),
                   vmin=0.35, vmax=1.0, cmap="viridis", interpolation="nearest", aspect="equal")
    fig.colorbar(im, ax=ax, label="eps")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    if title:
        ax.set_title(title, fontsize=8)
    return _save(plt, fig, path, dpi=110)
