"""Engine verification: energy conservation and time-step convergence."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import dem
# t_c = 2 I alpha_max / v with I = int_0^1 (1 - x^(5/2))^(-1/2) dx = (2/5) B(2/5, 1/2)
HERTZ_I = 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)


def hertz_duration(Rs: float, ms: float, Es: float, v: float) -> float:
    """Exact elastic Hertz impact duration [s] (the 2.868 formula to all digits)."""
    amax = (15.0 * ms * v * v / (16.0 * Es * math.sqrt(Rs))) ** 0.4
    return 2.0 * HERTZ_I * amax / v

ENERGY_BOUND = 1e-6
DT_FRACTIONS = (5, 10, 20, 50, 100, 200)
DT_BOUND_AT_50 = 0.01


def energy_conservation(quick: bool = False) -> dict:
    """Undamped frictionless Hertz gas, 300 spheres in a triply periodic box: total energy
    (kinetic + Hertz elastic) over 1e5 velocity-Verlet steps (quick: 1e4) stays within 1e-6
    relative of its initial value (largest deviation over the run, sampled every 1000 steps)."""
    steps = 10_000 if quick else 100_000
    n, r, L = 300, 5e-4, 0.012
    mat = dem.Material("gas", E=1e7, nu=0.3, density=2500.0, friction=0.0)
    sim = dem.Simulation(skin=0.5 * r)
    sim.add_material(mat)
    sim.set_contact("gas", "gas", law="hertz")
    for a in range(3):
        sim.set_periodic(a, 0.0, L)
    x = dem.insertion.random_fill((0, 0, 0), (L, L, L), n, r, seed=1)
    v = np.random.default_rng(2).normal(0.0, 0.5, (n, 3))
    v -= v.mean(axis=0)
    sim.add_particles(x, r, "gas", v=v)
    sim.set_timestep(0.007, impact_velocity=2.0)
    e0 = sim.kinetic_energy() + sim.elastic_energy()
    dev = 0.0
    contacts = 0
    for _ in range(steps // 1000):
        sim.run(1000)
        e = sim.kinetic_energy() + sim.elastic_energy()
        dev = max(dev, abs(e - e0) / e0)
        contacts += len(sim.contacts()["i"])
    drift = (e - e0) / e0
    return {"passed": bool(dev <= ENERGY_BOUND and contacts > 0),
            "metrics": {"max_relative_deviation": dev, "final_relative_drift": drift,
                        "steps": steps, "dt": sim.dt,
                        "steps_per_contact": sim.stats.steps_per_contact,
                        "contacts_sampled": contacts},
            "reference": {"max_relative_deviation": 0.0},
            "tolerance": {"max_relative_deviation": ENERGY_BOUND}}


def _impact(n_per_contact: int, restitution: float | None, v0: float = 1.0):
    """Sphere (R = 1 mm, glass) hitting a glass wall at v0 with dt = t_Hertz / n_per_contact.

    Returns (contact duration [s], restitution, t_Hertz [s]). Entry time is exact (free flight);
    exit is interpolated linearly between the two steps around separation."""
    R = 1e-3
    mat = dem.Material("glass", E=7e10, nu=0.25, density=2500.0, friction=0.0,
                       restitution=restitution)
    sim = dem.Simulation()
    sim.add_material(mat)
    # the damped run uses the hertz-mindlin kernels (frictionless here) so that the test
    # suite compiles one model fewer
    if restitution is None:
        sim.set_contact("glass", "glass", law="hertz")
    else:
        sim.set_contact("glass", "glass", law="hertz-mindlin", damping="thornton")
    m = mat.density * 4.0 / 3.0 * math.pi * R ** 3
    Es = 1.0 / (2.0 * (1.0 - mat.nu ** 2) / mat.E)
    tc = hertz_duration(R, m, Es, v0)
    dt = tc / n_per_contact
    gap = 0.37 * v0 * dt
    sim.add_particles([[0.0, 0.0, R + gap]], R, "glass", v=[[0.0, 0.0, -v0]])
    sim.add_wall(dem.PlaneWall((0, 0, 0), (0, 0, 1), "glass"))
    sim.dt = dt
    t_in = gap / v0
    k0 = max(int((t_in + 0.8 * tc) / dt) - 1, 0)
    sim.run(k0)
    z_prev = sim.state.x[0, 2]
    for k in range(k0 + 1, 20 * n_per_contact):
        sim.run(1)
        z = sim.state.x[0, 2]
        if z >= R and z_prev < R and sim.state.v[0, 2] > 0:
            t_out = (k - 1) * dt + dt * (R - z_prev) / (z - z_prev)
            sim.run(2)
            return t_out - t_in, sim.state.v[0, 2] / v0, tc
        z_prev = z
    raise RuntimeError("the sphere did not rebound")


def dt_convergence(quick: bool = False, out_dir=None) -> dict:
    """Error of the Hertz contact duration (elastic) and of the restitution (Thornton damping,
    target e = 0.5) against dt = t_Hertz/N, N = 5..200. Passes when both errors fall from
    N = 5 to N = 200 and are < 1 % at N = 50. Writes a table and a PNG under results/."""
    fracs = (5, 20, 50) if quick else DT_FRACTIONS
    rows = []
    for nf in fracs:
        dur, _, tc = _impact(nf, None)
        _, e, _ = _impact(nf, 0.5)
        rows.append((nf, abs(dur - tc) / tc, abs(e - 0.5) / 0.5))
    arr = np.array(rows)
    out = Path(out_dir) if out_dir is not None else Path(__file__).resolve().parents[2] / "results"
    out.mkdir(parents=True, exist_ok=True)
    table = ["N = t_Hertz/dt | duration error | restitution error",
             *[f"{int(nf):14d} | {ed:14.3e} | {ee:17.3e}" for nf, ed, ee in rows]]
    (out / "dt_convergence.txt").write_text("\n".join(table) + "\n")
    print("\n".join(table))
    if not quick:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(5, 3.5))
        ax.loglog(arr[:, 0], arr[:, 1], "o-", label="contact duration (e = 1)")
        ax.loglog(arr[:, 0], arr[:, 2], "s-", label="restitution (e = 0.5)")
        ax.set_xlabel("steps per Hertz contact time")
        ax.set_ylabel("relative error")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "dt_convergence.png", dpi=120)
        plt.close(fig)
    i50 = fracs.index(50)
    # each error no larger than the previous one (plus a 1e-5 floor for round-off)
    decreasing = bool(arr[-1, 1] < arr[0, 1] and arr[-1, 2] < arr[0, 2]
                      and np.all(np.diff(arr[:, 1]) <= 1e-5) and np.all(np.diff(arr[:, 2]) <= 1e-5))
    ok = decreasing and arr[i50, 1] < DT_BOUND_AT_50 and arr[i50, 2] < DT_BOUND_AT_50
    metrics = {f"duration_error_N{int(nf)}": ed for nf, ed, _ in rows}
    metrics.update({f"restitution_error_N{int(nf)}": ee for nf, _, ee in rows})
    metrics["errors_decrease"] = decreasing
    return {"passed": bool(ok), "metrics": metrics,
            "reference": {"duration": "2 I alpha_max / v, I = (2/5) B(2/5, 1/2) (Hertz)", "restitution": 0.5},
            "tolerance": {"duration_error_N50": DT_BOUND_AT_50,
                          "restitution_error_N50": DT_BOUND_AT_50}}


CASES = {"energy-conservation": energy_conservation, "dt-convergence": dt_convergence}
