"""The physics advisor on adhesive scenes (no gravity; yield under the contact's own adhesion)
against the theory module, the jkr-plastic capture speed and energy against the engine."""
import json
import math
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import dem
from dem import advisor
from dem.contact import registry
from dem.contact.theory import adhesion as ad
from dem.contact.theory import plastic as pl

ROOT = Path(__file__).resolve().parents[1]
# 25 um glass beads, Gamma = 1 J/m^2, p_y = 5.539e8 Pa: the zero-load JKR radius exceeds the
# yield radius, so the contact yields under its own adhesion
E, NU, RHO, R, GAM, PY = 7e10, 0.3, 2650.0, 25e-6, 1.0, 5.539e8
E_STAR = E / (2 * (1 - NU ** 2))
MASS = 4 / 3 * math.pi * RHO * R ** 3
PAIRS = {"particle-particle": (R / 2, MASS / 2), "particle-wall": (R, MASS)}


def _scene(tmp_path, gravity=(0.0, 0.0, -9.81), V=0.05, **mat):
    scene = {"gravity": list(gravity),
             "materials": [{"name": "glass", "E": E, "nu": NU, "density": RHO, "friction": 0.3,
                            "interface_energy": GAM, **mat}],
             "walls": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                        "material": "glass"}],
             "particles": [{"material": "glass", "radius": R,
                            "lattice": {"lo": [0, 0, 0], "hi": [1e-3, 1e-3, 1e-3], "spacing": 1e-4}}],
             "timestep": {"impact_velocity": V}}
    path = tmp_path / "demDict.json"
    path.write_text(json.dumps(scene))
    return path


def _printed_capture(out: str, law: str) -> dict:
    m = re.search(rf"capture speed of {law}: particle-particle (\S+) m/s, particle-wall (\S+) m/s",
                  out)
    assert m, out
    return {"particle-particle": float(m.group(1)), "particle-wall": float(m.group(2))}


def test_adhesive_scene_without_gravity_through_the_script(tmp_path):
    _scene(tmp_path, gravity=(0.0, 0.0, 0.0))
    env = {"HOME": os.environ.get("HOME", "/root"),
           "PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"}
    # a relative CASE from the caller's directory, in a bare environment
    p = subprocess.run([str(ROOT / "scripts" / "advise.sh"), "demDict.json"], cwd=tmp_path,
                       env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "no gravity: Bond number undefined" in p.stdout
    assert re.search(r"choose: normal=jkr ", p.stdout), p.stdout
    got = _printed_capture(p.stdout, "jkr")
    for k, (Rs, ms) in PAIRS.items():
        assert got[k] == pytest.approx(ad.capture_velocity(E_STAR, Rs, ms, GAM), rel=5e-4), k


def test_no_gravity_with_yield_and_liquid_does_not_crash(tmp_path, capsys):
    path = _scene(tmp_path, gravity=(0.0, 0.0, 0.0), yield_pressure=PY, bridge_volume=1e-18,
                  surface_tension=0.07, viscosity=1e-3)
    assert advisor.main([str(path)]) == 0
    out = capsys.readouterr().out
    assert "pendular liquid: capillary K = undefined" in out
    assert re.search(r"choose: normal=jkr-plastic .* bridge=liquid-bridge", out), out


def test_yield_under_own_adhesion_chooses_jkr_plastic(tmp_path, capsys):
    path = _scene(tmp_path, yield_pressure=PY)
    res = advisor.advise(path)["materials"]["glass"]
    for k, (Rs, _) in PAIRS.items():
        a0 = (9 * math.pi * GAM * Rs ** 2 / (2 * E_STAR)) ** (1 / 3)
        assert res["a0/a_y"][k] == pytest.approx(a0 / (math.pi * PY * Rs / (2 * E_STAR)), rel=1e-12)
        assert res["a0/a_y"][k] > 1.0
        assert res["V_y_jkr"][k] == 0.0
    # without adhesion these impacts would stay elastic
    assert max(res["V/V_y"].values()) < 1.0
    ch = res["choice"]
    assert (ch["normal"], ch["tangential"]) == ("jkr-plastic", "savkoor-briggs")
    assert advisor.main([str(path)]) == 0
    got = _printed_capture(capsys.readouterr().out, "jkr-plastic")
    for k, (Rs, ms) in PAIRS.items():
        vc = ad.jkr_plastic_capture_velocity(E_STAR, Rs, ms, GAM, PY)
        assert got[k] == pytest.approx(vc, rel=5e-4), k
        assert vc > 1.5 * ad.capture_velocity(E_STAR, Rs, ms, GAM)       # yield raises it


def test_adhesive_yield_velocity_lies_below_the_dry_one():
    # a stiffer material: the JKR contact reaches a_y at V_y(JKR) > 0, below V_y (Hertz)
    Rs, ms = PAIRS["particle-wall"]
    py = 5e9
    vj = ad.jkr_yield_velocity(E_STAR, Rs, ms, GAM, py)
    vy = pl.yield_velocity(E_STAR, Rs, ms, py)
    assert 0.5 * vy < vj < vy
    # at V(JKR) the elastic JKR loading work up to a_y is the kinetic energy
    a_y = math.pi * py * Rs / (2 * E_STAR)
    assert 0.5 * ms * vj ** 2 == pytest.approx(float(ad.jkr_work(a_y, E_STAR, Rs, GAM)), rel=1e-12)
    # and without yield (p_y -> inf) the jkr-plastic capture speed is the elastic one
    assert ad.jkr_plastic_capture_velocity(E_STAR, Rs, ms, GAM, 1e14) == pytest.approx(
        ad.capture_velocity(E_STAR, Rs, ms, GAM), rel=1e-9)


def test_loading_work_by_quadrature():
    from scipy import integrate
    Rs = R
    a_y = math.pi * PY * Rs / (2 * E_STAR)
    c = math.sqrt(2 * math.pi * GAM / E_STAR)

    def n_da(a):          # N d(alpha)/da on the virgin jkr-plastic curve
        nh = (4 * E_STAR * a ** 3 / (3 * Rs) if a <= a_y else
              4 * E_STAR * a_y ** 3 / (3 * Rs) + math.pi * PY * (a * a - a_y * a_y))
        return (nh - math.sqrt(8 * math.pi * GAM * E_STAR * a ** 3)) * (2 * a / Rs - 0.5 * c / math.sqrt(a))
    aj = ad.jkr_constants(E_STAR, Rs, GAM)["a_jump"]
    for a_star in (1.5 * a_y, 3.0 * a_y):
        ref = integrate.quad(n_da, aj, a_star, points=[a_y] if a_y > aj else None,
                             epsrel=1e-12)[0]
        assert float(ad.jkr_plastic_loading_work(a_star, E_STAR, Rs, GAM, PY)) == pytest.approx(ref, rel=1e-9)


def _wall_impact(v0: float, dt: float, law: str = "jkr-plastic") -> float:
    """Sphere on a wall of the same glass: rebound speed / v0, 0.0 when it sticks."""
    sim = dem.Simulation()
    sim.add_material(dem.Material("g", E=E, nu=NU, density=RHO, friction=0.3))
    sim.set_contact("g", "g", law=law, interface_energy=GAM, yield_pressure=PY)
    sim.add_wall(dem.PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material="g"))
    sim.add_particles(x=np.array([[0.0, 0.0, R + 5 * v0 * dt]]), radius=R, material="g",
                      v=np.array([[0.0, 0.0, -v0]]))
    sim.dt = dt
    out = False
    for _ in range(2000):
        sim.run(50)
        vz = sim.state.v[0, 2]
        out = out or vz > 0
        if out and vz < 0:                      # falls back while still attached
            return 0.0
        if out and vz > 0 and len(sim.contacts()["i"]) == 0:
            return vz / v0
    raise RuntimeError("neither stuck nor rebounded")


def test_jkr_plastic_capture_speed_by_engine_bisection():
    """Capture speed of 25 um glass on a glass wall: bisection of engine impacts (dt 1e-10 s,
    ~3000 steps per contact) against the energy balance of the theory (0.1182 m/s), within
    0.5 % (7 halvings of +-10 % resolve 0.16 %)."""
    Rs, ms = PAIRS["particle-wall"]
    vc = ad.jkr_plastic_capture_velocity(E_STAR, Rs, ms, GAM, PY)
    dt = 1e-10
    # the elastic JKR capture speed (what a jkr choice would promise) is far too low
    assert _wall_impact(1.4 * ad.capture_velocity(E_STAR, Rs, ms, GAM), dt) == 0.0
    lo, hi = 0.9 * vc, 1.1 * vc
    for _ in range(7):
        mid = 0.5 * (lo + hi)
        if _wall_impact(mid, dt) == 0.0:
            lo = mid
        else:
            hi = mid
    assert 0.5 * (lo + hi) == pytest.approx(vc, rel=5e-3)
    # above it the rebound follows the same energy balance
    e = _wall_impact(1.5 * vc, dt)
    assert e == pytest.approx(ad.jkr_plastic_impact(1.5 * vc, E_STAR, Rs, ms, GAM, PY)["e"], rel=2e-3)


# --- energy account -----------------------------------------------------------------------

def test_every_normal_law_has_an_energy_function():
    missing = [law.name for law in registry.laws("normal") if law.energy is None]
    assert missing == []


def test_jkr_plastic_energy_returns_the_unloading_work():
    """Load a jkr-plastic contact to 4 a_y, unload it quasi-statically to near the break: the
    drop of the law's energy equals the trapezoid integral of N d(alpha) to 1e-6."""
    mat = dem.Material("g", E=E, nu=NU, density=RHO, friction=0.3)
    p = dem.ContactProbe(materials=(mat, mat), wall=True, radius=(R, R), normal="jkr-plastic",
                         tangential="savkoor-briggs", interface_energy=GAM, yield_pressure=PY)
    a_y = math.pi * PY * R / (2 * E_STAR)
    al_star = float(ad.jkr_overlap(4 * a_y, E_STAR, R, GAM))
    for al in np.linspace(1e-15, al_star, 400):
        p.step(al, 1.0)
    th = ad.jkr_plastic_unloading(4 * a_y, E_STAR, R, GAM, PY)
    assert p.history["jp_rp"] == pytest.approx(th["R_p"], rel=1e-6)

    assert p.Rs == R  # a sphere on a wall: R* = R
    energy = p.energy
    al_end = th["alpha_break"] + 0.05 * (al_star - th["alpha_break"])
    als = np.linspace(al_star, al_end, 20001)
    e0 = energy(al_star)
    F = np.array([p.step(a, -1.0)[0] for a in als])
    e1 = energy(al_end)
    assert e0 - e1 == pytest.approx(-np.trapezoid(F, als), rel=1e-6)
    # the stored energy at a* is what the unloading branch returns down to the break
    a_f = ad.X_BREAK * (4.5 * math.pi * GAM * th["R_p"] ** 2 / E_STAR) ** (1 / 3)
    assert e0 - float(ad.jkr_work(a_f, E_STAR, th["R_p"], GAM)) == pytest.approx(
        ad.jkr_plastic_rebound_energy(4 * a_y, E_STAR, R, GAM, PY), rel=1e-9)


def test_stuck_jkr_plastic_sphere_conserves_kinetic_plus_elastic_energy():
    """A sphere captured by the wall (0.8 V_c) oscillates on the unloading branch: after the
    first rebound KE + sim.elastic_energy() stays constant to 1e-5 of the impact energy."""
    Rs, ms = PAIRS["particle-wall"]
    v0 = 0.8 * ad.jkr_plastic_capture_velocity(E_STAR, Rs, ms, GAM, PY)
    sim = dem.Simulation()
    sim.add_material(dem.Material("g", E=E, nu=NU, density=RHO, friction=0.3))
    sim.set_contact("g", "g", law="jkr-plastic", interface_energy=GAM, yield_pressure=PY)
    sim.add_wall(dem.PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material="g"))
    dt = 1e-10
    sim.add_particles(x=np.array([[0.0, 0.0, R + 5 * v0 * dt]]), radius=R, material="g",
                      v=np.array([[0.0, 0.0, -v0]]))
    sim.dt = dt
    while sim.state.v[0, 2] <= 0.0:            # through the plastic loading
        sim.run(10)
    total, vz = [], []
    for _ in range(200):
        sim.run(200)
        total.append(sim.kinetic_energy() + sim.elastic_energy())
        vz.append(sim.state.v[0, 2])
    assert len(sim.contacts()["i"]) == 1
    assert np.count_nonzero(np.diff(np.sign(vz))) >= 6           # several oscillations
    ke0 = 0.5 * MASS * v0 ** 2
    assert np.ptp(total) < 1e-5 * ke0            # measured 4.6e-7 (dt = 1e-10 s)
    assert abs(np.mean(total)) > 1e-2 * ke0          # not the 0 of a law without energy


def test_yield_radius_ratio_conversion_through_the_kernel():
    """A yield-radius ratio r (a_y = r R_i, LIGGGHTS' yield_ratio) converted with
    yield_pressure_from_radius makes the jkr-plastic kernel yield at that radius; the net-pressure
    form (LIGGGHTS' yield stress) converts back to the same p_y."""
    r = 0.02
    mat = dem.Material("g", E=E, nu=NU, density=RHO, friction=0.3)
    for wall, Rs in ((True, R), (False, R / 2)):
        a_y = r * R
        py = ad.yield_pressure_from_radius(a_y, E_STAR, Rs)
        assert ad.yield_radius(E_STAR, Rs, py) == pytest.approx(a_y, rel=1e-14)
        p_net = float(ad.net_centre_pressure(a_y, E_STAR, Rs, GAM))
        assert p_net < py
        assert ad.yield_pressure_from_net_pressure(p_net, E_STAR, Rs, GAM) == pytest.approx(py, rel=1e-10)
        for f, yielded in ((0.999, False), (1.001, True)):
            p = dem.ContactProbe(materials=(mat, mat), wall=wall, radius=(R, R),
                                 normal="jkr-plastic", tangential="savkoor-briggs",
                                 interface_energy=GAM, yield_pressure=py)
            al = float(ad.jkr_overlap(f * a_y, E_STAR, Rs, GAM))
            for x in np.linspace(1e-15, al, 50):
                p.step(x, 1.0)
            assert (p.history["jp_rp"] > Rs * (1 + 1e-9)) is yielded, (wall, f)
