"""Analytic predictions for a bed of monodisperse spheres under an upward gas flow.

All quantities SI. ``U`` is the superficial gas velocity [m/s] (volume flow / column area),
``eps`` the fluid volume fraction of the bed [-], pressure gradients are the frictional part
(the physical gradient less the hydrostatic ``rho_f g``) [Pa/m], positive for upward flow.

Fixed bed, two predictions:

- Ergun (1952)::

      dP/L = 150 mu U (1-eps)^2 / (eps^3 d^2) + 1.75 rho_f U^2 (1-eps) / (eps^3 d)

- Di Felice (1994) as Kafui, Thornton & Adams (2002) use it (the seed): the drag on one
  particle at rest is ``F = 1/2 C_D rho_f (pi d^2/4) U^2 eps^(-chi)`` with
  ``C_D = (0.63 + 4.8/sqrt(Re))^2``, ``chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2)`` and
  ``Re = rho_f d U / mu`` (``eps |u - v|`` with the interstitial ``u = U/eps`` is ``U``).
  The fluid feels the sum of the drags, ``n F`` with ``n = (1-eps)/V_p`` particles per unit
  volume. With the pressure-gradient-force formulation (PGF, "model A") the fluid momentum
  equation carries ``-eps grad p``, so ``dP/L = n F / eps``. With fluid-density buoyancy
  (FDB, "model B") it carries ``-grad p``; coupler/drag.py divides the PGF drag by eps there,
  so ``dP/L`` is the same (``"FDB"``). Keeping the PGF drag unchanged in FDB
  (``"FDB-same-drag"``, not what demfoam runs) would give ``dP/L = n F``, eps times less.

Fluidised bed: the frictional pressure drop equals the buoyant weight of the particles per
column area, ``dP = M g (1 - rho_f/rho_p) / A = (1-eps)(rho_p - rho_f) g H``, in either
formulation. Minimum fluidisation is where the fixed-bed prediction reaches it; Wen & Yu's
correlation ``Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7`` is the empirical comparison.

A bed whose particles move: the fixed-bed formulas hold with the slip ``U - v_s`` in place of
``U`` (:func:`slip_velocity`), ``v_s`` the particles' mean vertical velocity.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

FORMULATIONS = ("PGF", "FDB", "FDB-same-drag")


@dataclass(frozen=True)
class BedProperties:
    """Particles and gas of a bed.

    d [m] particle diameter, rho_p [kg/m^3] particle density, rho_f [kg/m^3] gas density,
    mu [Pa s] gas dynamic viscosity, g [m/s^2] magnitude of gravity.
    """

    d: float = 50e-6
    rho_p: float = 2650.0
    rho_f: float = 1.205
    mu: float = 1.8e-5
    g: float = 9.81

    def __post_init__(self):
        for name in ("d", "rho_p", "rho_f", "mu", "g"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"BedProperties.{name} must be finite and > 0, got {value!r}")
        if self.rho_p <= self.rho_f:
            raise ValueError(f"BedProperties.rho_p ({self.rho_p}) must exceed rho_f ({self.rho_f}) "
                             "for a bed that rests on the distributor")

    @property
    def particle_volume(self) -> float:
        """Volume of one particle [m^3]."""
        return math.pi * self.d**3 / 6.0

    @property
    def archimedes(self) -> float:
        """Ar = rho_f (rho_p - rho_f) g d^3 / mu^2 [-]."""
        return self.rho_f * (self.rho_p - self.rho_f) * self.g * self.d**3 / self.mu**2


def _check_eps(eps):
    eps = np.asarray(eps, dtype=float)
    if not np.all(np.isfinite(eps)) or np.any(eps <= 0.0) or np.any(eps >= 1.0):
        raise ValueError(f"eps (bed void fraction) must lie in (0, 1), got {eps!r}")
    return eps


def _check_velocity(U):
    U = np.asarray(U, dtype=float)
    if not np.all(np.isfinite(U)) or np.any(U < 0.0):
        raise ValueError(f"U (superficial velocity) must be finite and >= 0 [m/s], got {U!r}")
    return U


def _check_formulation(formulation: str) -> str:
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
    return formulation


def reynolds(U, props: BedProperties):
    """Particle Reynolds number on the superficial velocity, rho_f d U / mu [-]."""
    return props.rho_f * props.d * _check_velocity(U) / props.mu


def di_felice_cd(Re):
    """Single-particle drag coefficient (0.63 + 4.8 / sqrt(Re))^2 [-], Re > 0."""
    Re = np.asarray(Re, dtype=float)
    if np.any(Re <= 0.0):
        raise ValueError(f"Re must be > 0 for the Di Felice drag coefficient, got {Re!r}")
    return (0.63 + 4.8 / np.sqrt(Re)) ** 2


def di_felice_chi(Re):
    """Di Felice's exponent chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2) [-], Re > 0."""
    Re = np.asarray(Re, dtype=float)
    if np.any(Re <= 0.0):
        raise ValueError(f"Re must be > 0 for the Di Felice exponent, got {Re!r}")
    return 3.7 - 0.65 * np.exp(-((1.5 - np.log10(Re)) ** 2) / 2.0)


def di_felice_particle_drag(U, eps, props: BedProperties):
    """Drag on one particle at rest in a bed at superficial velocity U: [N].

    ``1/2 C_D rho_f (pi d^2/4) U^2 eps^(-chi)``; this is the seed's ``eps f_d`` with
    ``eps |u - v| = U``. Zero at U = 0.
    """
    U = _check_velocity(U)
    eps = _check_eps(eps)
    Re = np.maximum(reynolds(U, props), 1e-300)
    area = math.pi * props.d**2 / 4.0
    drag = 0.5 * di_felice_cd(Re) * props.rho_f * area * U**2 * eps ** (-di_felice_chi(Re))
    return np.where(U > 0.0, drag, 0.0)


def ergun_gradient(U, eps, props: BedProperties):
    """Ergun's frictional pressure gradient dP/L [Pa/m] at superficial velocity U [m/s]."""
    U = _check_velocity(U)
    eps = _check_eps(eps)
    viscous = 150.0 * props.mu * U * (1.0 - eps) ** 2 / (eps**3 * props.d**2)
    inertial = 1.75 * props.rho_f * U**2 * (1.0 - eps) / (eps**3 * props.d)
    return viscous + inertial


def di_felice_gradient(U, eps, props: BedProperties, formulation: str = "PGF"):
    """Fixed-bed pressure gradient dP/L [Pa/m] that the Di Felice drag implies.

    ``n F / eps`` for PGF and FDB (FDB's drag is PGF's over eps), ``n F`` for
    "FDB-same-drag"; n = (1-eps)/V_p.
    """
    _check_formulation(formulation)
    eps = _check_eps(eps)
    n_per_volume = (1.0 - eps) / props.particle_volume
    grad = n_per_volume * di_felice_particle_drag(U, eps, props)
    return grad if formulation == "FDB-same-drag" else grad / eps


def plateau_gradient(eps, props: BedProperties):
    """Buoyant weight of the bed per unit volume, (1-eps)(rho_p - rho_f) g [Pa/m]."""
    eps = _check_eps(eps)
    return (1.0 - eps) * (props.rho_p - props.rho_f) * props.g


def plateau_pressure_drop(particle_mass: float, area: float, props: BedProperties) -> float:
    """Frictional pressure drop of the fluidised bed, M g (1 - rho_f/rho_p) / A [Pa].

    particle_mass: total mass of the particles M [kg]; area: column cross-section A [m^2].
    """
    if not (math.isfinite(particle_mass) and particle_mass > 0):
        raise ValueError(f"particle_mass must be finite and > 0 [kg], got {particle_mass!r}")
    if not (math.isfinite(area) and area > 0):
        raise ValueError(f"area must be finite and > 0 [m^2], got {area!r}")
    return particle_mass * props.g * (1.0 - props.rho_f / props.rho_p) / area


def terminal_velocity_stokes(props: BedProperties) -> float:
    """Stokes settling velocity of one particle, (rho_p - rho_f) g d^2 / (18 mu) [m/s]."""
    return (props.rho_p - props.rho_f) * props.g * props.d**2 / (18.0 * props.mu)


def _solve_u(gradient_of_u, target: float, props: BedProperties) -> float:
    hi = 10.0 * terminal_velocity_stokes(props)
    return brentq(lambda u: float(gradient_of_u(u)) - target, 1e-12, hi, xtol=1e-15, rtol=1e-13)


def u_mf_ergun(eps: float, props: BedProperties) -> float:
    """Minimum fluidisation velocity [m/s] where Ergun's gradient meets the bed's weight."""
    return _solve_u(lambda u: ergun_gradient(u, eps, props), float(plateau_gradient(eps, props)), props)


def u_mf_di_felice(eps: float, props: BedProperties, formulation: str = "PGF") -> float:
    """Minimum fluidisation velocity [m/s] where the Di Felice gradient meets the weight."""
    _check_formulation(formulation)
    return _solve_u(lambda u: di_felice_gradient(u, eps, props, formulation),
                    float(plateau_gradient(eps, props)), props)


def u_mf_wen_yu(props: BedProperties) -> float:
    """Wen & Yu (1966): Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7; returns U_mf [m/s]."""
    re_mf = math.sqrt(33.7**2 + 0.0408 * props.archimedes) - 33.7
    return re_mf * props.mu / (props.rho_f * props.d)


def slip_velocity(U, v_s):
    """Superficial slip velocity U - v_s [m/s] that the drag of a moving bed responds to.

    Gas and particles fill the column, and no particle crosses the distributor, so the volume
    fluxes add up to the inlet's: eps u + (1 - eps) v_s = U, and the slip flux is
    eps (u - v_s) = U - v_s. U: superficial gas velocity [m/s]; v_s: the particles' mean
    vertical velocity [m/s] (a bed rising as its contacts unload has v_s > 0).
    """
    return np.asarray(U, dtype=float) - np.asarray(v_s, dtype=float)


def slope_through_origin(U, dP) -> float:
    """Least-squares slope k of dP = k U [Pa s/m] (a fixed bed has no pressure drop at U = 0)."""
    U = np.asarray(U, dtype=float)
    dP = np.asarray(dP, dtype=float)
    if U.shape != dP.shape or U.size < 1:
        raise ValueError(f"U and dP must be equal-length, non-empty: {U.shape} vs {dP.shape}")
    denom = float(np.dot(U, U))
    if denom <= 0.0:
        raise ValueError("U must hold at least one non-zero velocity to fit a slope")
    return float(np.dot(U, dP) / denom)


def predicted_fixed_bed_slopes(U, eps: float, height: float, props: BedProperties,
                               formulation: str = "PGF") -> dict:
    """Slopes dP/dU [Pa s/m] that Ergun and Di Felice predict over the same velocities U.

    The predictions are evaluated at the measured U points and fitted through the origin as
    the measurement is, so the weak inertial curvature enters both sides alike.
    height: bed height H [m] (dP = H dP/L).
    """
    if not (math.isfinite(height) and height > 0):
        raise ValueError(f"height must be finite and > 0 [m], got {height!r}")
    U = _check_velocity(U)
    return {"ergun": slope_through_origin(U, height * ergun_gradient(U, eps, props)),
            "di_felice": slope_through_origin(U, height * di_felice_gradient(U, eps, props, formulation))}


def predictions(eps: float, height: float, particle_mass: float, area: float,
                props: BedProperties, formulation: str = "PGF") -> dict:
    """All the scalar predictions of one bed, in SI units, as a flat dict."""
    return {
        "plateau_weight_Pa": plateau_pressure_drop(particle_mass, area, props),
        "plateau_from_eps_Pa": float(plateau_gradient(eps, props)) * height,
        "u_mf_ergun": u_mf_ergun(eps, props),
        "u_mf_di_felice": u_mf_di_felice(eps, props, formulation),
        "u_mf_wen_yu": u_mf_wen_yu(props),
        "slope_ergun_low_re": float(ergun_gradient(1e-6, eps, props)) * height / 1e-6,
        "slope_di_felice_low_re": float(di_felice_gradient(1e-6, eps, props, formulation)) * height / 1e-6,
    }
