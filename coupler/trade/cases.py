"""The registry of trade cases: for each case, the settings it can vary (axes, each with the
range users use), the setting its shipped case runs, and the function running one setting.

A case's ``run(setting, out_dir)`` returns ``{"figures": {name: value}, "cost": {...},
"analytic": {name: value}}`` (``analytic``: the case's closed-form value of a figure where one
exists, per run when it depends on the run, e.g. the bed's own void fraction). An axis is
``kind="error"`` (each value's error against ``reference``: "analytic", or the run of the value
named ``most_accurate``) or ``kind="spread"`` (a model-form spread: the figures' range over the
values, no value being right).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from . import bed, contact


@dataclass(frozen=True)
class Value:
    label: str
    setting: dict              # entries over the case's DEFAULTS (empty: the shipped setting)
    expensive: bool = False    # listed (pending until run) but run only with --all


@dataclass(frozen=True)
class Axis:
    name: str
    doc: str
    values: tuple              # Value, ordered from cheap to expensive where that applies
    quick: tuple               # labels run by --quick
    kind: str = "error"        # "error" or "spread"
    reference: str = "analytic"  # "analytic" or "most-accurate"
    most_accurate: str | None = None
    figures: tuple | None = None   # the figures this axis's error is taken over (None: all with a reference)
    # False: a study of settings another axis already spans (its reference is that axis's run):
    # measured and reported, never chosen by the advisor, whose axes must vary independently
    advised: bool = True


@dataclass(frozen=True)
class TradeCase:
    name: str
    doc: str
    figures: tuple
    defaults: dict
    axes: dict
    run: Callable              # run(setting, out_dir) -> dict
    cost_model: str            # "steps": (1/dt) / (the sweep's median particle-steps/s); "cpu": a run's CPU s; "wall": wall_per_sim_s
    analytic: Callable | None = None   # figures' analytic values shared by every run (or None)
    shipped_note: str = ""
    aliases: tuple = field(default_factory=tuple)
    late_keys: tuple = ()      # settings added after runs were kept: left out of a run's key at their default
    default_figures: tuple | None = None   # the figures a run's error is taken over unless an axis names its own
    warmup: Callable | None = None     # warmup(out_dir): run by the sweep before its first run (compiles the kernels)


def _v(label, expensive=False, **setting):
    return Value(label, setting, expensive)


def _e_label(f):
    k = round(-math.log10(f), 2)
    return "E/1" if k == 0 else f"E/1e{k:g}"


CONTACT = TradeCase(
    name="contact-impact",
    doc=contact.__doc__.splitlines()[0],
    figures=contact.FIGURES,
    defaults=contact.DEFAULTS,
    axes={
        "E": Axis("E", "Young's modulus E = 70 GPa / 10^k, dt = t_Hertz(E)/20 (follows the contact time)",
                  tuple(_v(_e_label(10.0 ** -k), E_factor=10.0 ** -k) for k in range(7)),
                  quick=tuple(_e_label(10.0 ** -k) for k in (0, 2, 4, 6))),
        "dt": Axis("dt", "DEM step dt = t_Hertz / N, N = 5..100 steps per contact",
                   tuple(_v(f"N={n}", steps_per_contact=float(n)) for n in (5, 10, 20, 50, 100)),
                   quick=("N=5", "N=10", "N=20", "N=50", "N=100")),
        "law": Axis("law", "contact law (presets of dem/contact/registry.py with a tangential slot, no adhesion)",
                    tuple(_v(name, law=name) for name in contact.LAWS),
                    quick=("hertz-mindlin", "hertz-no-slip")),
    },
    run=lambda setting, out_dir: contact.run(setting),
    cost_model="steps",
    analytic=contact.analytic,
    shipped_note="the bed's glass at the bed's approach speed, E = 70 GPa, dt = t_Hertz/20, hertz-mindlin",
    aliases=("contact", "impact"),
)

_SHIP_E = bed.DEFAULTS["E_factor"]

# --quick (CI-sized: 6 runs, a few minutes on 2 cores): on each error axis the shipped value and
# its cheaper neighbour (the shipped run, shared, is then the axis's quick reference), so every
# quick value costs at most the shipped run; the studies and the seeds are left out
BED = TradeCase(
    name="fluidised-bed",
    doc=bed.__doc__.splitlines()[0],
    figures=bed.FIGURES,
    defaults=bed.DEFAULTS,
    axes={
        "E": Axis("E", "E_run = 70 GPa / 10^k (packed and run at it), dt = t_Hertz(E_run, 0.1 m/s)/20",
                  (_v("E=7e4", E_factor=1e-6), _v("E=1e5", E_factor=_SHIP_E), _v("E=7e5", E_factor=1e-5),
                   _v("E=7e6", expensive=True, E_factor=1e-4), _v("E=7e7", expensive=True, E_factor=1e-3)),
                  quick=("E=7e4", "E=1e5"), reference="most-accurate", most_accurate="E=7e7"),
        # is the stiffness error a packing error? the bed packed stiff and run soft, against
        # packed and run stiff (the E axis's most accurate run, the same cached record)
        "E_pack": Axis("E_pack", "packed at E_pack = 70 GPa / 10^k (its own settling step), run at the shipped "
                       "E_run = 0.1 MPa; reference: packed and run at 70 MPa",
                       (_v("pack 1e5", E_factor=_SHIP_E), _v("pack 7e6", expensive=True, E_pack_factor=1e-4),
                        _v("pack 7e7", expensive=True, E_pack_factor=1e-3),
                        _v("pack+run 7e7", expensive=True, E_factor=1e-3)),
                       quick=(), reference="most-accurate", most_accurate="pack+run 7e7", advised=False),
        "dt": Axis("dt", "DEM step = t_Hertz(E_run, 0.1 m/s) / N",
                   (_v("N=10", steps_per_contact=10.0), _v("N=20", steps_per_contact=20.0),
                    _v("N=40", steps_per_contact=40.0), _v("N=80", expensive=True, steps_per_contact=80.0),
                    _v("N=100", expensive=True, steps_per_contact=100.0)),
                   # N = 100 differs from N = 80 by the seeds' spread (docs/trade-offs.md): the
                   # reference stays N = 80, N = 100 is reported against it
                   quick=("N=10", "N=20"), reference="most-accurate", most_accurate="N=80"),
        "coupling": Axis("coupling", "DEM steps per fluid step (the fluid step = that x the DEM step); "
                         "tau_p / fluid step reported (the drag is implicit: tau_p bounds accuracy, not stability)",
                         (_v("n=500", coupling_interval=500), _v("n=200", coupling_interval=200),
                          _v("n=50", coupling_interval=50), _v("n=10", coupling_interval=10),
                          _v("n=1", expensive=True, coupling_interval=1)),
                         quick=("n=200", "n=50"), reference="most-accurate", most_accurate="n=1"),
        "cells": Axis("cells", "cell size in particle diameters and void-fraction model; error against the "
                      "analytic bed (Di Felice at the run's void fraction, weight/area)",
                      (_v("8d divided", cell_dp=8), _v("4d divided", cell_dp=4), _v("2d divided", cell_dp=2),
                       _v("4d centre", void_fraction="centre"), _v("4d analytic", void_fraction="analytic"),
                       _v("2d centre", cell_dp=2, void_fraction="centre"),
                       _v("2d analytic", cell_dp=2, void_fraction="analytic"),
                       _v("8d centre", cell_dp=8, void_fraction="centre"),
                       _v("8d analytic", cell_dp=8, void_fraction="analytic")),
                      quick=("4d divided", "4d centre"), figures=("u_mf", "slope", "plateau")),
        "seed": Axis("seed", "the random fill's seed: the spread of realisations, the floor under which the "
                     "other axes' differences are not errors", (_v("seed=20021", seed=20021), _v("seed=1", seed=1), _v("seed=3", seed=3),
                                                                _v("seed=2", seed=2)),
                     quick=(), kind="spread", reference="none"),
        "drag": Axis("drag", "drag law (coupler/drag.py): a model-form spread, not an error",
                     (_v("di-felice", drag="di-felice"), _v("gidaspow", drag="gidaspow"),
                      _v("beetstra", drag="beetstra")),
                     quick=("di-felice", "gidaspow"), kind="spread", reference="none"),
    },
    run=bed.run,
    warmup=bed.warmup,
    cost_model="cpu",
    shipped_note="E_run = 0.1 MPa, dt = t_Hertz/20, 50 DEM steps per fluid step, 4 d cells, divided, Di Felice",
    aliases=("bed", "fluidisedBed", "fluidised_bed"),
    late_keys=("seed", "E_pack_factor"),
    # the overlap follows E by construction (Hertz under the bed's weight): reported, and
    # selectable in the advisor (--figures mean_overlap), but not part of the default error
    default_figures=("u_mf", "slope", "plateau", "expansion", "coordination"),
)

CASES = {c.name: c for c in (CONTACT, BED)}


def get_case(name: str) -> TradeCase:
    """A trade case by name or alias (a case directory's basename works too)."""
    from pathlib import Path

    key = Path(str(name).rstrip("/")).name
    for c in CASES.values():
        if key == c.name or key in c.aliases:
            return c
    raise ValueError(f"trade case {name!r}: unknown; known: {sorted(CASES)} "
                     f"(or a case directory named {sorted(a for c in CASES.values() for a in c.aliases)})")
