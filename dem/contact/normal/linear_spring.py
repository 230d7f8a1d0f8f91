"""Linear normal spring N = k_n alpha, with k_n [N/m] given or chosen from a target.

Targets (set_contact parameters): ``stiffness`` [N/m]; or ``contact_time`` [s], giving
k_n = m* (pi^2 + ln^2 e) / t_c^2 so that a linear-spring-dashpot collision of two mean
particles of the pair lasts t_c (e = the pair restitution, 1 when undamped); or
``overlap`` [m] with ``impact_velocity`` [m/s], giving k_n = m* v^2 / overlap^2 (peak overlap
of an undamped impact).
"""
import math

from dem.contact.registry import ContactLaw, register


def linear_spring_normal(alpha, vn, Rs, ms, pp, h):
    if alpha <= 0.0:
        return 0.0, 0.0, 0.0, False
    k = pp[P_stiffness]
    return k * alpha, k, math.sqrt(Rs * alpha), True


def linear_spring_energy(alpha, Rs, pp, h):
    if alpha <= 0.0:
        return 0.0
    return 0.5 * pp[P_stiffness] * alpha * alpha


def linear_spring_contact_time(vn, Rs, ms, pp):
    if vn <= 0.0:
        return math.inf
    return math.pi / math.sqrt(pp[P_stiffness] / ms)


def _derive(p, ctx):
    given = [k for k in ("stiffness", "contact_time", "overlap") if p.get(k) is not None]
    if len(given) != 1:
        raise ValueError("linear-spring needs exactly one of stiffness [N/m], contact_time [s] "
                         f"or overlap [m] (with impact_velocity [m/s]); got {given}")
    ms = ctx.mean_mass
    if given[0] == "stiffness":
        k = p["stiffness"]
    elif given[0] == "contact_time":
        tc = p["contact_time"]
        if not tc > 0:
            raise ValueError(f"contact_time must be > 0 s, got {tc}")
        e = p.get("restitution") or 1.0
        k = ms * (math.pi ** 2 + math.log(e) ** 2) / tc ** 2
    else:
        d, v = p["overlap"], p.get("impact_velocity")
        if not (d > 0 and v is not None and v > 0):
            raise ValueError("overlap [m] > 0 needs impact_velocity [m/s] > 0")
        k = ms * v * v / (d * d)
    if not k > 0:
        raise ValueError(f"stiffness must be > 0 N/m, got {k}")
    return {"stiffness": float(k)}


register(ContactLaw(slot="normal", name="linear-spring", kernel=linear_spring_normal,
                    params=("stiffness",), defaults={"contact_time": None, "overlap": None,
                                                     "impact_velocity": None},
                    derive=_derive, energy=linear_spring_energy,
                    contact_time=linear_spring_contact_time, doc="linear normal spring"))
