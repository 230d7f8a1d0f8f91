"""Closed-form contact mechanics of Thornton's contact family.

Pure numpy/scipy, no engine: these functions are the independent references that the
contact laws in ``dem/contact`` are verified against, and the numbers the physics advisor
prints. Every quantity is SI (m, N, Pa, kg, s, J); ``R`` is the reduced radius R*,
``E`` the reduced modulus E* and ``m`` the reduced mass m* unless a docstring says otherwise.

- :mod:`.plastic`  elastic-perfectly plastic spheres (Thornton 1997)
- :mod:`.adhesion` JKR, DMT, Tabor parameter, Savkoor-Briggs peeling, adhesive
  elastoplastic unloading (Thornton & Ning 1998), its impacts and capture speed, and the
  conversion of yield radii and net-pressure limits to ``yield_pressure``
- :mod:`.bridge`   pendular liquid bridges: toroidal geometry (Fisher 1926), capillary force
  (Lian, Thornton & Adams 1993), rupture distance, Willett et al. (2000), viscous force
  (Adams & Perchard 1985)
"""
