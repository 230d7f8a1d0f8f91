"""Frictionless contact: no tangential force."""
from dem.contact.registry import ContactLaw, register


def no_tangential(dsx, dsy, dsz, nx, ny, nz, fn, fn_el, a, Rs, ms, dt, pp, h):
    return 0.0, 0.0, 0.0


register(ContactLaw(slot="tangential", name="none", kernel=no_tangential, cohesive_ok=True))
