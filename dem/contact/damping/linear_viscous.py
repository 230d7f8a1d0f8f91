"""Linear dashpot for the linear spring: F_d = 2 zeta sqrt(m* k_n) v_n, zeta = -ln e/sqrt(pi^2+ln^2 e).

No clipping (the classic spring-dashpot, whose restitution and contact time are then exact).
"""
import math

from dem.contact.registry import ContactLaw, register


def linear_viscous_damping(fn_el, kn, a, alpha, vn, Rs, ms, pp, h):
    return fn_el + 2.0 * pp[P_lsd_zeta] * math.sqrt(ms * kn) * vn


def _derive(p, ctx):
    e = p.get("restitution")
    if e is None or e == 0.0:
        e = 1.0
    if not 0.0 < e <= 1.0:
        raise ValueError(f"damping 'linear-viscous' needs restitution in (0, 1], got {e}")
    le = math.log(e)
    return {"lsd_zeta": -le / math.sqrt(math.pi ** 2 + le * le)}


register(ContactLaw(slot="damping", name="linear-viscous", kernel=linear_viscous_damping,
                    params=("lsd_zeta",), derive=_derive, doc="linear dashpot"))
