"""ContactProbe: one contact driven through the generated kernels, for law unit tests."""
from __future__ import annotations

import math

import numpy as np

from dem.contact import compose
from dem.contact.params import PairContext, pair_parameters, param_row
from dem.materials import Material


class ContactProbe:
    """Drive one contact without particles.

    materials: (Material, Material) (the second is the wall's when wall=True);
    radius (R1, R2) [m] (R2 ignored for a wall); mass (m1, m2) [kg] or None (from density);
    params: pair parameters as in set_contact. ``step`` returns (fn [N], ft (3,) [N] on 1,
    touching)."""

    def __init__(self, normal: str, damping: str = "none", tangential: str = "none",
                 bridge: str = "none", materials=None, wall: bool = False, radius=(1e-3, 1e-3),
                 mass=None, **params):
        if materials is None:
            raise ValueError("ContactProbe needs materials=(Material, Material)")
        self.model = compose.Model(normal, damping, tangential, bridge)
        laws = compose.check_model(self.model)
        self.km = compose.build([self.model])
        ma, mb = materials
        if not isinstance(ma, Material) or not isinstance(mb, Material):
            raise ValueError("materials must be dem.Material objects")
        r1 = float(radius[0])
        r2 = math.inf if wall else float(radius[1])
        if mass is None:
            m1 = ma.density * 4.0 / 3.0 * math.pi * r1 ** 3
            m2 = math.inf if wall else mb.density * 4.0 / 3.0 * math.pi * r2 ** 3
        else:
            m1, m2 = float(mass[0]), (math.inf if wall else float(mass[1]))
        self.R1, self.R2 = r1, r2
        self.Rs = r1 if wall else r1 * r2 / (r1 + r2)
        self.ms = m1 if wall else m1 * m2 / (m1 + m2)
        ctx = PairContext(ma, mb, wall, self.Rs, self.ms, max(r1, 0.0 if wall else r2))
        self.params = pair_parameters(laws, params, ctx)
        # the kernels take whole tables and a row index: one-row tables, h a view of the row
        self._pp = param_row(self.km.param_names, self.params)[None, :]
        self.pp = self._pp[0]
        self._h = np.zeros((1, self.km.width))
        self.h = self._h[0]

    @property
    def history(self) -> dict:
        return dict(zip(self.km.history_names, self.h.tolist()))

    def step(self, alpha: float, vn: float, ds=(0.0, 0.0, 0.0), n=(0.0, 0.0, 1.0),
             dt: float = 0.0):
        """One evaluation at overlap alpha [m], approach speed vn [m/s], tangential
        displacement increment ds (3,) [m] of 1 relative to 2, unit normal n from 2 to 1."""
        fn, ftx, fty, ftz, tc = self.km.module.contact_model(
            0, float(alpha), float(vn), float(ds[0]), float(ds[1]), float(ds[2]),
            float(n[0]), float(n[1]), float(n[2]), self.R1, self.R2, self.Rs, self.ms,
            float(dt), self._pp, 0, self._h, 0)
        return fn, np.array([ftx, fty, ftz]), bool(self.h[self.km.hindex("touched")] != 0.0)

    def energy(self, alpha: float) -> float:
        """Normal elastic energy [J] the law stores at overlap alpha [m] with the current
        history (0 for a law that defines none)."""
        return self.km.module.contact_energy(0, float(alpha), self.Rs, self._pp, 0, self._h, 0)
