"""Per-material-pair parameter rows: builtins, material extras, set_contact values, derive hooks."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dem.contact.registry import SLOTS
from dem.materials import Material, effective_modulus, effective_shear_modulus


@dataclass(frozen=True)
class PairContext:
    """What a law's derive/reach hooks know about a material pair (SI units).

    mean_radius [m], mean_mass [kg]: R* and m* of two mean particles of the pair (particle and
    wall: the particle's); radius_max [m]: the largest particle radius of the scene."""
    mat_a: Material
    mat_b: Material
    is_wall: bool
    mean_radius: float
    mean_mass: float
    radius_max: float


def pair_parameters(laws: dict, params: dict, ctx: PairContext) -> dict:
    """Named parameters of one material pair (see docs/contact-laws.md for the order)."""
    ma, mb = ctx.mat_a, ctx.mat_b
    es = [e for e in (ma.restitution, mb.restitution) if e is not None]
    p = {"Estar": effective_modulus(ma, mb), "Gstar": effective_shear_modulus(ma, mb),
         "friction": min(ma.friction, mb.friction),
         "restitution": min(es) if es else None, "reach": 0.0}
    for k in set(ma.extra) | set(mb.extra):
        va, vb = ma.extra.get(k), mb.extra.get(k)
        if va is None or vb is None or va == vb:
            p[k] = va if va is not None else vb
    p.update(params)
    if p["friction"] is None or p["friction"] < 0:
        raise ValueError(f"friction of {ma.name}-{mb.name} must be >= 0, got {p['friction']}")
    if p["restitution"] is not None and not 0.0 < p["restitution"] <= 1.0:
        raise ValueError(f"restitution of {ma.name}-{mb.name} must be in (0, 1], "
                         f"got {p['restitution']}")
    reach = 0.0
    for s in SLOTS:
        law = laws[s]
        for k, v in law.defaults.items():
            p.setdefault(k, v)
        if law.derive is not None:
            p.update(law.derive(p, ctx))
        if law.reach is not None:
            r = float(law.reach(p, ctx))
            if not r >= 0:
                raise ValueError(f"law {law.name!r} reach must be >= 0 m, got {r}")
            reach = max(reach, r)
    p["reach"] = reach
    for s in SLOTS:
        for k in laws[s].params:
            if p.get(k) is None and k != "restitution":
                raise ValueError(f"contact {ma.name}-{mb.name}: law {laws[s].name!r} needs "
                                 f"parameter {k!r}")
    return p


def param_row(names: tuple, p: dict) -> np.ndarray:
    return np.array([0.0 if p.get(k) is None else float(p[k]) for k in names])
