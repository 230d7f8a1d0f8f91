"""Tsuji, Tanaka & Ishida (1992) damping: F_d = alpha_T sqrt(m* K) alpha^(1/4) v_n.

K = 4/3 E* sqrt(R*), written through the Hertz tangent stiffness k_n = 2 E* a as
alpha_T sqrt(2/3 m* k_n) v_n. No clipping: the force may be slightly tensile at the end of the
contact, as in the original model. alpha_T(e) comes from a numerical inversion of the damped
Hertz impact (exact to 1e-9 in e for the continuous model), not from Tsuji's chart.
"""
import math

from dem.contact.damping._restitution import dashpot_constant
from dem.contact.registry import ContactLaw, register


def tsuji_damping(fn_el, kn, a, alpha, vn, Rs, ms, pp, h):
    return fn_el + pp[P_tsuji_alpha] * math.sqrt(2.0 / 3.0 * ms * kn) * vn


def _derive(p, ctx):
    e = p.get("restitution")
    if e is None or not 0.0 < e <= 1.0:
        raise ValueError(f"damping 'tsuji' needs restitution in (0, 1], got {e}")
    return {"tsuji_alpha": dashpot_constant(float(e), False)}


register(ContactLaw(slot="damping", name="tsuji", kernel=tsuji_damping,
                    params=("tsuji_alpha",), derive=_derive, doc="Tsuji et al. 1992 damping"))
