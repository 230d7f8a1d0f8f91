"""No normal damping: the total normal force is the elastic one."""
from dem.contact.registry import ContactLaw, register


def no_damping(fn_el, kn, a, alpha, vn, Rs, ms, pp, h):
    return fn_el


register(ContactLaw(slot="damping", name="none", kernel=no_damping))
