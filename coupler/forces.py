"""Fluid forces on particles, for the two momentum formulations of the solver.

``PGF`` (pressure-gradient force, Kafui, Thornton & Adams 2002, the seed's model A):
    f_fp,i = -V_i grad p + V_i div tau + eps f_d,i,
    where f_d is the Di Felice force of the seed and the fluid sees -eps grad p. The drag part
    eps f_d = beta_i (u - v_i) uses the PGF coefficient of coupler/drag.py directly.
``FDB`` (fluid-density-based buoyancy, model B):
    f_fp,i = beta_i / eps (u - v_i) - rho_f V_i g,
    the fluid sees -grad p. The drag is the PGF drag divided by eps (= f_d itself for Di
    Felice): that is the condition for the two formulations to give the same fixed-bed
    pressure drop (Zhou et al. 2010). With the same beta in both, FDB's pressure drop would fall
    by the factor eps.

p is the physical pressure [Pa] including its hydrostatic part, so in PGF buoyancy is the
hydrostatic share of -V grad p; set ``pressure_includes_hydrostatic=False`` for a solver whose p
excludes it, and -rho_f V g is added explicitly.

A particle-side formulation that differs from the solver's is refused (:func:`check_formulation`)
before any step runs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import drag as _drag

FORMULATIONS = ("PGF", "FDB")


def normalise_formulation(name: str) -> str:
    key = str(name).strip().upper()
    key = {"A": "PGF", "MODEL-A": "PGF", "B": "FDB", "MODEL-B": "FDB"}.get(key, key)
    if key not in FORMULATIONS:
        raise ValueError(f"formulation {name!r} unknown; allowed: {', '.join(FORMULATIONS)}")
    return key


def check_formulation(particle_side: str, solver_side: str) -> str:
    """Refuse a particle-force formulation that does not match the solver's momentum equation."""
    a, b = normalise_formulation(particle_side), normalise_formulation(solver_side)
    if a != b:
        raise ValueError(f"formulation mismatch: particle forces use {a} but the solver runs {b}; "
                         "the two must be the same (PGF with PGF, FDB with FDB)")
    return a


@dataclass
class ParticleForces:
    """beta (n,) [kg/s]: the drag coefficient the particle feels, F_drag = beta (u - v);
    drag (n,3) [N]; other (n,3) [N]: the non-drag fluid force (pressure gradient + viscous
    stress in PGF, buoyancy in FDB); reaction (n,3) [N]: the part of -other the solver does not
    hold in its own equations and must receive through f (zero for PGF and FDB as specified)."""

    beta: np.ndarray
    drag: np.ndarray
    other: np.ndarray
    reaction: np.ndarray


class FluidForces:
    """Forces of the fluid (rho_f [kg/m^3], mu [Pa s], gravity (3,) [m/s^2]) on particles."""

    def __init__(self, formulation: str, drag: str = "di-felice", rho_f: float = 1.2,
                 mu: float = 1.8e-5, gravity=(0.0, 0.0, -9.81), pressure_includes_hydrostatic: bool = True):
        self.formulation = normalise_formulation(formulation)
        _drag.get_drag(drag)
        self.drag = drag
        if not (rho_f > 0 and math.isfinite(rho_f)):
            raise ValueError(f"rho_f = {rho_f} must be finite and > 0 [kg/m^3]")
        if not (mu > 0 and math.isfinite(mu)):
            raise ValueError(f"mu = {mu} must be finite and > 0 [Pa s]")
        self.rho_f = float(rho_f)
        self.mu = float(mu)
        self.gravity = np.asarray(gravity, float).reshape(3)
        self.pressure_includes_hydrostatic = bool(pressure_includes_hydrostatic)

    def compute(self, d, v, u, eps, gradp=None, divtau=None) -> ParticleForces:
        """Per-particle forces. d (n,) [m]; v, u (n,3) [m/s] particle and fluid velocity at the
        particle; eps (n,) [-]; gradp (n,3) [Pa/m], divtau (n,3) [N/m^3] (PGF only)."""
        d = np.asarray(d, float)
        v = np.asarray(v, float).reshape(-1, 3)
        u = np.asarray(u, float).reshape(-1, 3)
        eps = np.broadcast_to(np.asarray(eps, float), d.shape)
        w = u - v
        beta = _drag.beta(self.drag, d, eps, np.linalg.norm(w, axis=1), self.rho_f, self.mu)
        vol = math.pi / 6.0 * d**3
        zero = np.zeros_like(w)
        if self.formulation == "PGF":
            if gradp is None:
                raise ValueError("PGF needs grad p at the particles (gradp, (n,3) [Pa/m])")
            other = -vol[:, None] * np.asarray(gradp, float).reshape(-1, 3)
            if divtau is not None:
                other = other + vol[:, None] * np.asarray(divtau, float).reshape(-1, 3)
            if not self.pressure_includes_hydrostatic:
                other = other - self.rho_f * vol[:, None] * self.gravity
        else:
            beta = beta / eps
            other = -self.rho_f * vol[:, None] * self.gravity + zero
        return ParticleForces(beta=beta, drag=beta[:, None] * w, other=other, reaction=zero)
