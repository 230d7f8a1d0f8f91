"""Shared kernel helper of the incremental tangential springs with a Coulomb cap
(``linear-coulomb``, ``mindlin-no-slip``); listed in their ``helpers`` so the contact kernel
module gets one copy of it."""
import math


def spring_coulomb_step(Sx, Sy, Sz, kt, dsx, dsy, dsz, lim):
    """Spring load S [N] plus kt [N/m] times the increment ds [m], scaled back onto the Coulomb
    limit lim [N] when it exceeds it. Returns the new S (x, y, z) [N]."""
    Sx += kt * dsx
    Sy += kt * dsy
    Sz += kt * dsz
    S = math.sqrt(Sx * Sx + Sy * Sy + Sz * Sz)
    if S > lim:
        f = lim / S
        Sx *= f
        Sy *= f
        Sz *= f
    return Sx, Sy, Sz
