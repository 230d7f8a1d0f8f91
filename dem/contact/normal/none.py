"""No solid normal force: the spheres pass through each other; "touching" while they overlap.

For scenes in which only a bridge law acts (e.g. ``bridge="liquid-bridge"`` alone, to test or
to model a liquid whose bridges dominate the solid contact); the bridge then forms at overlap.
The contact radius is the geometric sqrt(R* alpha) so that a tangential law could still run.
"""
import math

from dem.contact.registry import ContactLaw, register


def no_normal(alpha, vn, Rs, ms, pp, h):
    if alpha <= 0.0:
        return 0.0, 0.0, 0.0, False
    return 0.0, 0.0, math.sqrt(Rs * alpha), True


def no_normal_energy(alpha, Rs, pp, h):
    """No solid force, so no stored energy [J]."""
    return 0.0


register(ContactLaw(slot="normal", name="none", kernel=no_normal, energy=no_normal_energy,
                    doc="no solid normal force (bridge-only scenes)"))
