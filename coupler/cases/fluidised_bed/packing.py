"""The settled bed: random fill of the column, settling under gravity with no gas, and the
measured void fraction and coordination number of the packing.

How the packing is made: ``n`` spheres are placed without overlap at random (a fixed seed)
in the lower part of the column, loose (solid fraction ``fill_solid_fraction``), at rest;
gravity pulls them down onto the distributor and the material's own restitution and
friction dissipate the energy, until the mean kinetic energy per particle falls below
``settle_ke_per_particle`` or ``settle_time`` has passed. Walls: the four sides, the
distributor plate (``distributor_cells`` fluid cells above the inlet patch, default one: the
cells below it are a gas-only windbox) and a lid at the column top, all of the wall material.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from . import cohesion


def pair_contact_time(E: float, nu: float, density: float, radius: float, v: float) -> float:
    """Duration [s] of a Hertz impact of two equal spheres at relative speed v [m/s]
    (dem.timestep.hertz_contact_time with m* = m/2, R* = R/2, E* = E / (2 (1 - nu^2)))."""
    from dem.timestep import hertz_contact_time

    m = density * 4.0 / 3.0 * math.pi * radius**3
    return hertz_contact_time(radius / 2.0, m / 2.0, E / (2.0 * (1.0 - nu**2)), v)


def dem_timestep(settings, E: float | None = None, impact_velocity: float | None = None) -> float:
    """DEM step [s] at Young's modulus E [Pa] (default the run's, stiffness.E_run): the Hertz
    contact time at the impact speed [m/s] (default the design one, dem.impact_velocity) over
    the wanted number of steps per contact, and never above 0.2 Rayleigh times."""
    p = settings.raw["particles"]
    E = settings.raw["stiffness"]["E_run"] if E is None else E
    d = settings.raw["dem"]
    r = 0.5 * p["diameter"]
    v = d["impact_velocity"] if impact_velocity is None else max(impact_velocity, d["impact_velocity"])
    from dem.timestep import rayleigh_time

    t_c = pair_contact_time(E, p["nu"], p["density"], r, v)
    return min(t_c / d["dt_steps_per_contact"], 0.2 * rayleigh_time(r, p["density"], E, p["nu"]))


def fill_height(settings) -> float:
    """Height [m] of the random fill's region above the distributor (centres r inside it)."""
    p, pk = settings.raw["particles"], settings.raw["packing"]
    r = 0.5 * p["diameter"]
    Lx, Ly, _ = settings.column
    inner_area = (Lx - 2 * r) * (Ly - 2 * r)
    return settings.n_particles * settings.props.particle_volume / (inner_area * pk["fill_solid_fraction"]) + 2 * r


def settle_timestep(settings, E: float | None = None) -> float:
    """DEM step [s] of the fall of the random fill at Young's modulus E [Pa]: the top layer
    lands at up to sqrt(2 g h_fill), several times the design impact speed the fluidised run
    is stepped for (dem.impact_velocity), so the fall gets its own, shorter step. A quarter
    more for a particle bouncing up into one still falling (without it the quick variant's
    fall came to 20.1 steps per contact)."""
    v_fall = math.sqrt(2.0 * settings.props.g * fill_height(settings))
    return dem_timestep(settings, E, impact_velocity=1.25 * v_fall)


def build_simulation(settings, x=None, E: float | None = None, dt: float | None = None, stage: str = "run"):
    """A dem.Simulation of the column: materials at Young's modulus E [Pa] (default the run's,
    stiffness.E_run), walls, particles at x (ndarray(float, shape=(n,3)) [m]) or, with x None,
    a seeded random loose fill; time step dt [s] (default :func:`dem_timestep` at E).
    stage: 'pack' for the random fill's fall, 'run' otherwise; with a cohesion block the
    adhesive pairs are set by cohesion.set_contacts (in the run only, unless cohesion.pack)."""
    import dem

    p, w = settings.raw["particles"], settings.raw["walls"]
    E_run = settings.raw["stiffness"]["E_run"] if E is None else E
    # walls are softened in the same ratio as the particles, so the pair E* keeps its proportion
    E_wall = w["E"] * E_run / p["E"]
    g = settings.props.g
    sim = dem.Simulation(gravity=(0.0, 0.0, -g), skin=settings.raw["dem"]["skin_fraction"] * p["diameter"],
                         skin_max=skin_max(settings))
    sim.add_material(dem.Material("glass", E=E_run, nu=p["nu"], density=p["density"],
                                  friction=p["friction"], restitution=p["restitution"]))
    sim.add_material(dem.Material("wall", E=E_wall, nu=w["nu"], density=p["density"],
                                  friction=w["friction"], restitution=w["restitution"]))
    law = packing_contact_law(settings) if stage == "pack" else run_contact_law(settings)
    sim.set_contact("glass", "glass", law=law, damping="thornton")
    sim.set_contact("glass", "wall", law=law, damping="thornton")
    cohesion.set_contacts(sim, settings, law, stage)
    Lx, Ly, Lz = settings.column
    # the distributor plate is the box's floor, `settings.floor` above the inlet patch
    sim.add_box(lo=(0.0, 0.0, settings.floor), hi=(Lx, Ly, Lz), material="wall")
    r = 0.5 * p["diameter"]
    if x is None:
        x = random_fill_positions(settings)
    sim.add_particles(x=np.asarray(x, dtype=float), radius=np.full(len(x), r), material="glass")
    sim.dt = dem_timestep(settings, E_run) if dt is None else dt
    return sim


def skin_max(settings) -> float | None:
    """The adaptive skin's upper bound [m] (dem.skin_max_fraction times d), or None (fixed skin).
    The skin schedule changes when the lists are rebuilt, never a result (docs/dem-api.md)."""
    f = settings.raw["dem"].get("skin_max_fraction")
    if f is None:
        return None
    return max(float(f), settings.raw["dem"]["skin_fraction"]) * settings.raw["particles"]["diameter"]


def run_contact_law(settings) -> str:
    """The contact-law preset of the run: dem.contact_law."""
    return settings.raw["dem"].get("contact_law", "hertz-mindlin")


def packing_contact_law(settings) -> str:
    """The contact-law preset the bed is packed with: packing.contact_law, default the run's.
    A bed packed with another law is carried over to the run's (:func:`restiffen`: tangential
    history dropped, released for ``packing.resettle_time``), so runs of two laws can share
    one packing, as runs of two stiffnesses share one through stiffness.E_pack."""
    return settings.raw["packing"].get("contact_law") or run_contact_law(settings)


def packing_modulus(settings) -> float:
    """Young's modulus the bed is packed at [Pa]: stiffness.E_pack, default E_run."""
    st = settings.raw["stiffness"]
    return float(st.get("E_pack") or st["E_run"])


def restiffen(sim, settings):
    """The packed bed of `sim` carried over to the run's stiffness E_run and time step: a new
    simulation at E_run holding the same particles at the same places, at rest (particle ids
    0..n-1 follow `sim`'s persistent ids), released for ``packing.resettle_time`` [s] with velocity
    quenches every ``packing.quench_interval`` [s]. Also after a fall stepped at
    :func:`settle_timestep`: a new simulation, because the old one's contacts keep the
    contact time of their impact, which the run's step no longer resolves.

    It carries the geometry, not an equilibrium: the soft bed's overlaps, now stiffer, push
    outwards and friction (particles and walls) holds most of that back, so a bed carried
    from 0.1 to 0.3 MPa keeps 0.87 of its mean overlap (0.48 at equilibrium) and its floor carries about 2.9 bed
    weights (measured, docs/fluidised-bed.md). The fixed-bed pressure drop depends on the
    geometry only, and the gas releases the prestress when it lifts the bed. Releasing
    without friction relaxes the overlaps but rearranges the bed (0.1 d median moves, void
    fraction -0.007), which defeats the purpose.

    Why at all: a softer or stiffer fall packs to another void fraction, so runs that
    compare stiffnesses must share the packing to compare the coupling alone."""
    pk = settings.raw["packing"]
    # in persistent-id order, so the new ids follow the old ones and not the row order (which
    # follows the neighbour rebuilds, and with an adaptive skin the skin's schedule)
    new = build_simulation(settings, x=np.asarray(sim.state.x)[sim.state.sorted_by_pid()].copy())
    # the packed bed's overlaps are legitimate here; the check is for fresh placements
    tolerance, new.overlap_tolerance = new.overlap_tolerance, 1.0
    every = max(1, int(round(float(pk.get("quench_interval", 0.002)) / new.dt)))
    n = max(1, int(round(float(pk.get("resettle_time", 0.004)) / (every * new.dt))))
    for _ in range(n):
        new.state.v[:] = 0.0
        new.state.omega[:] = 0.0
        new.run(every)
    new.overlap_tolerance = tolerance
    return new


def random_fill_positions(settings):
    """Seeded, non-overlapping random centres in the lower part of the column [m]."""
    import dem

    p, pk = settings.raw["particles"], settings.raw["packing"]
    r = 0.5 * p["diameter"]
    Lx, Ly, Lz = settings.column
    phi = pk["fill_solid_fraction"]
    if not 0.0 < phi <= 0.4:
        raise ValueError(f"packing.fill_solid_fraction must lie in (0, 0.4] for a random fill, got {phi!r}")
    # random_fill keeps centres r inside its box: the fill fraction refers to that region
    h_fill = fill_height(settings)
    z0 = settings.floor
    if z0 + h_fill > Lz:
        raise ValueError(f"{settings.n_particles} particles at fill fraction {phi} need {h_fill:.4g} m "
                         f"of column; it is {Lz} m high")
    lo = (0.0, 0.0, z0)
    hi = (Lx, Ly, z0 + h_fill)
    return dem.insertion.random_fill(lo, hi, settings.n_particles, r, seed=int(pk["seed"]),
                                     max_tries=int(pk.get("max_tries", 1000)))


def fall_time(sim, settings, eps_packed: float = 0.4) -> tuple[float, float]:
    """(drop [m], free-fall time [s]) of the highest particle onto the top of the bed it will
    pack into (height N V_p / (A (1 - eps_packed)) above the distributor); (0, 0) for a bed
    already packed."""
    top = float(np.max(np.asarray(sim.state.x)[:, 2] + np.asarray(sim.state.radius))) - settings.floor
    packed = settings.n_particles * settings.props.particle_volume / (settings.area * (1.0 - eps_packed))
    drop = max(0.0, top - packed)
    return drop, math.sqrt(2.0 * drop / settings.props.g)


def settle(sim, settings) -> dict:
    """Run the bed under gravity until it is at rest; returns {"steps", "time", "dt",
    "quenches", "ke_per_particle"}.

    The fall ends with velocity quenches: over the last `quench_time` [s] of `settle_time`
    the particle velocities and spins are set to zero every `quench_interval` [s], so that
    rattlers and slow sliding along frictionless walls do not carry into the fixed-bed steps
    (the contact overlaps are kept: the bed is at equilibrium when released).
    """
    import dem

    pk = settings.raw["packing"]
    quench_time = float(pk.get("quench_time", 0.0))
    quench_every = float(pk.get("quench_interval", 0.002))
    if not 0.0 <= quench_time < pk["settle_time"]:
        raise ValueError(f"packing.quench_time must lie in [0, settle_time), got {quench_time!r}")
    pour = pk["settle_time"] - quench_time
    drop, t_fall = fall_time(sim, settings)
    if pour < t_fall:
        warnings.warn(f"packing.settle_time - packing.quench_time = {pour:.3g} s is shorter than the fill's fall "
                      f"({t_fall:.3g} s from {drop * 1e3:.2f} mm above the packed bed's top): the quenches would "
                      f"stop the bed mid-fall; raise packing.settle_time to at least {t_fall + quench_time:.3g} s",
                      stacklevel=2)
    max_steps = int(math.ceil(pour / sim.dt))
    # no stop on the kinetic-energy gate while the fill falls: released at rest, it reads as
    # settled at the first check when the step is small (a stiff bed: 1.4e-7 s x 500 steps)
    steps = dem.insertion.pour_and_settle(sim, max_steps=max_steps,
                                          ke_per_particle=pk["settle_ke_per_particle"],
                                          check_every=max(1, min(500, max_steps // 20)),
                                          min_steps=min(max_steps, int(math.ceil(t_fall / sim.dt))))
    n_quench = int(round(quench_time / quench_every)) if quench_time > 0 else 0
    k_quench = max(1, int(round(quench_every / sim.dt)))
    for _ in range(n_quench):
        sim.state.v[:] = 0.0
        sim.state.omega[:] = 0.0
        sim.run(k_quench)
        steps += k_quench
    n = len(sim.state.radius)
    return {"steps": int(steps), "time": float(steps * sim.dt), "dt": float(sim.dt), "quenches": n_quench,
            "ke_per_particle": float(sim.kinetic_energy() / n)}


@dataclass(frozen=True)
class PackingReport:
    """Measured packing. eps_core: void fraction sampled inside the core (away from walls,
    floor and surface by `margin`); eps_bulk = 1 - N V_p / (A H) over the whole bed;
    height: equivalent bed height 2 <z> [m]; coordination: mean particle-particle contacts
    per particle, over all particles and over the core particles; rattlers: fraction with no
    contact at all."""

    eps_core: float
    eps_bulk: float
    height: float
    coordination_all: float
    coordination_core: float
    rattlers: float
    margin: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def sampled_void_fraction(x, radius, lo, hi, n_per_axis: int = 60) -> float:
    """Void fraction of the box [lo, hi] from a regular grid of sample points: the fraction of
    points inside no sphere. x: ndarray(float, shape=(n,3)) [m], radius (n,) or scalar [m]."""
    from scipy.spatial import cKDTree

    x = np.asarray(x, dtype=float)
    r = np.broadcast_to(np.asarray(radius, dtype=float), (len(x),))
    if np.ptp(r) > 0:
        raise ValueError("sampled_void_fraction supports one radius (a monodisperse bed)")
    axes = [lo[k] + (np.arange(n_per_axis) + 0.5) * (hi[k] - lo[k]) / n_per_axis for k in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    dist, _ = cKDTree(x).query(pts, k=1)
    return float(np.mean(dist > r[0]))


def measure_packing(sim, settings, margin_diameters: float = 2.0) -> PackingReport:
    """Void fraction and coordination number of the settled bed in `sim`."""
    from .analysis import bed_height

    x = np.asarray(sim.state.x)
    r = float(sim.state.radius[0])
    d = 2.0 * r
    Lx, Ly, _ = settings.column
    z0 = settings.floor
    H = bed_height(x[:, 2], floor=z0)
    m = margin_diameters * d
    lo, hi = (m, m, z0 + m), (Lx - m, Ly - m, z0 + H - 1.5 * m)
    if not all(h > l for l, h in zip(lo, hi)):
        raise ValueError(f"the bed ({Lx} x {Ly} x {H:.3g} m) is too small for a core {m} m from its walls")
    eps_core = sampled_void_fraction(x, r, lo, hi)
    eps_bulk = 1.0 - len(x) * settings.props.particle_volume / (settings.area * H)
    c = sim.contacts(touching_only=True)
    pp = c["j"] >= 0
    n = len(x)
    z_pp = np.bincount(c["i"][pp], minlength=n) + np.bincount(c["j"][pp], minlength=n)
    z_all = z_pp + np.bincount(c["i"][~pp], minlength=n)
    core = np.all((x > np.array(lo)) & (x < np.array(hi)), axis=1)
    return PackingReport(eps_core=eps_core, eps_bulk=float(eps_bulk), height=float(H),
                         coordination_all=float(z_pp.mean()),
                         coordination_core=float(z_pp[core].mean()) if core.any() else float("nan"),
                         rattlers=float(np.mean(z_all == 0)), margin=float(m))


def load_packing(path, settings):
    """The bed saved by :func:`save_packing` (a dem restart file), checked against `settings`:
    the same particles and the same scene (materials at the run's stiffness, contact laws,
    walls, gravity, skin, time step) as :func:`build_simulation` would make. Raises ValueError
    naming what differs, before any step is run."""
    from pathlib import Path

    import dem

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"packing file {path} does not exist")
    sim = dem.load_restart(path)
    n = len(sim.state.radius)
    if n != settings.n_particles:
        raise ValueError(f"packing file {path}: {n} particles, the settings ask for n_particles = "
                         f"{settings.n_particles}")
    # stage "pack": a cohesive run packed dry (cohesion.pack) starts from a dry bed's file, a
    # run packed with packing.contact_law from a file of that law
    ref = build_simulation(settings, x=np.asarray(sim.state.x), stage="pack").to_config()
    got = sim.to_config()
    if _canon(ref.get("contacts")) != _canon(got.get("contacts")):
        # a run's own packing.npz, written after the carry-over, holds the run's laws
        run_ref = build_simulation(settings, x=np.asarray(sim.state.x), stage="run").to_config()
        if _canon(run_ref.get("contacts")) == _canon(got.get("contacts")):
            ref = run_ref
    for key in ref:
        if key == "skin_max":
            continue        # the rebuild schedule only: set from these settings below
        if _canon(ref[key]) != _canon(got.get(key)):
            raise ValueError(f"packing file {path}: its scene's '{key}' differs from these settings "
                             f"({got.get(key)!r} vs {ref[key]!r}); make the packing with the same bed.json")
    r = 0.5 * settings.raw["particles"]["diameter"]
    if not np.all(sim.state.radius == r):
        raise ValueError(f"packing file {path}: radii differ from particles.diameter / 2 = {r} m")
    sim.skin_max = skin_max(settings)
    return sim


def save_packing(sim, path) -> None:
    """Write the settled bed (positions, velocities, contact history, scene) atomically."""
    sim.save_restart(path)


def _canon(value):
    """A comparable form of a config entry: floats rounded to 12 significant digits (a JSON
    round trip must not count as a difference)."""
    if isinstance(value, dict):
        return {k: _canon(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_canon(v) for v in value]
    if isinstance(value, float):
        return float(f"{value:.12g}")
    return value
