"""Inputs of the eight Chung & Ooi (2011) benchmark tests (Granular Matter 13:643-656).

Written for demfoam from the paper's description of each test: the materials, sizes and
impact speeds below are the paper's; the sweeps (which angles, spins or tangential speeds are
run) are chosen here so that each sweep covers the three regimes of an elastic oblique
impact: the no-slip limit (Psi1 -> 0), microslip, and gross sliding (Psi1 >= 7).

Every test has two materials, run separately. "Rigid plane" is a wall of `RIGID`: its
E = 1e25 Pa removes its compliance from E* and G* to 1e-14 relative.

Units: E [Pa], nu [-], density [kg/m^3], radius [m], speeds [m/s], spins [rad/s],
angles [deg] measured from the wall normal (0 = normal impact).
"""
from __future__ import annotations

#: (E [Pa], nu [-], density [kg/m^3])
MATERIALS = {
    "glass": (4.8e10, 0.20, 2800.0),
    "limestone": (2.0e10, 0.25, 2500.0),
    "al-alloy-t2": (7.0e10, 0.30, 2699.0),      # test 2's aluminium alloy
    "mg-alloy": (4.0e10, 0.35, 1800.0),
    "al-oxide": (3.8e11, 0.23, 4000.0),
    "cast-iron": (1.0e11, 0.25, 7000.0),
    "al-alloy": (7.0e10, 0.33, 2700.0),         # tests 4, 6, 7, 8
    "steel": (2.08e11, 0.30, 7850.0),
    "polyethylene": (1.0e9, 0.40, 1400.0),
    "nylon": (2.5e9, 0.40, 1000.0),
    "copper": (1.2e11, 0.35, 8900.0),
}

#: the rigid plane of tests 2-6
RIGID = (1.0e25, 0.30, 1.0)

#: Thornton's normalised incident slip values swept in tests 5-8 (and reached in test 4 via
#: the angles): 0.002 probes the no-slip limit (which is approached as Psi1^(2/3): 0.5 % off at
#: 0.002, 5 % at 0.05), 0.5-6.5 the microslip regime, >= 7 sliding, >= 14 (twice the limit)
#: the "large angles" where the rigid-body gross-sliding solution is asserted.
PSI1_SWEEP = (0.002, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 5.5, 6.0, 6.5, 7.5, 9.0, 12.0, 14.0, 20.0,
              30.0, 50.0)
PSI1_QUICK = (0.002, 2.0, 4.0, 5.5, 6.5, 9.0, 14.0, 30.0)
#: Psi1 from which the rigid-body gross-sliding answer must hold to 2 %. With a damped normal
#: force the first instants of a contact stick (the damping force ~ a^(1/2) v_n dominates
#: the spring force at first touch), so sliding is never complete and the friction impulse
#: approaches mu J_n only as Psi1 grows: about 2 % short at Psi1 = 7.5 for e = 0.5.
PSI1_LARGE = 14.0

TESTS = {
    # 1: two identical spheres, head-on, elastic; each moves at 10 m/s towards the other
    1: {"materials": ("glass", "limestone"), "radius": 0.010, "speed": 10.0},
    # 2: a sphere on a rigid plane, normal, elastic
    2: {"materials": ("al-alloy-t2", "mg-alloy"), "radius": 0.10, "speed": 0.2},
    # 3: a sphere on a rigid plane, normal, with a prescribed restitution coefficient
    3: {"materials": ("al-oxide", "cast-iron"), "radius": 0.0025, "speed": 3.9,
        "restitution": (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0),
        "restitution_quick": (0.2, 0.5, 0.9, 1.0)},
    # 4: oblique impact on a rigid plane at a constant speed, varying incident angle
    4: {"materials": ("al-oxide", "al-alloy"), "radius": 0.0025, "speed": 3.9,
        "friction": 0.092, "restitution": 0.98,
        "angles": (0.01, 5.0, 10.0, 15.0, 20.0, 25.0, 28.0, 30.0, 35.0, 40.0, 45.0, 50.0,
                   55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0),
        "angles_quick": (0.01, 15.0, 25.0, 28.0, 30.0, 40.0, 55.0, 70.0, 85.0)},
    # 5: oblique impact on a rigid plane, constant normal speed, varying tangential speed
    5: {"materials": ("steel", "polyethylene"), "radius": 1.0e-5, "normal_speed": 5.0,
        "friction": 0.3, "restitution": 1.0},
    # 6: normal approach on a rigid plane with an initial spin only
    6: {"materials": ("al-alloy", "nylon"), "radius": 0.10, "normal_speed": 0.2,
        "friction": 0.4, "restitution": 0.5},
    # 7: two identical spheres, head-on at 0.2 m/s each, both spinning with the same angular
    #    velocity vector (so the touching surfaces move in opposite directions)
    7: {"materials": ("al-alloy", "copper"), "radius": 0.10, "normal_speed": 0.2,
        "friction": 0.4, "restitution": 0.5},
    # 8: a spinning sphere (R1) meets a large sphere at rest (R2) whose density is x1000
    #    (variant B) or whose density and shear modulus are x1000 (variant A: nearly a
    #    rigid curved wall, cf. test 6)
    8: {"materials": ("al-alloy", "nylon"), "radius": 0.10, "radius_large": 0.50,
        "normal_speed": 0.2, "friction": 0.4, "restitution": 0.5,
        "variants": {"A": {"density": 1000.0, "modulus": 1000.0},
                     "B": {"density": 1000.0, "modulus": 1.0}}},
}

#: steps per Hertz contact time (of the fastest contact of a run)
STEPS_PER_CONTACT = {"normal": 1000, "oblique": 400, "oblique_quick": 200}
