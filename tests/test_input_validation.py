"""Input that used to be taken silently: every bad entry is an error naming the entry (and its
rule), or a warning where the input is legal but the physics is not (docs/robustness.md)."""
import copy
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import dem
from coupler.coupling import CouplingSettings, check_cell_size, read_case_settings, write_every_from_control
from coupler.mesh import CartesianMesh
from dem.schema import SettingsError
from dem.state import StateError
from dem.timestep import hertz_contact_time

ROOT = Path(__file__).resolve().parents[1]
CASE_JSON = json.loads((ROOT / "foam_cases/coupledBed/coupling.json").read_text())


def _case(tmp_path, cfg=None, raw=None):
    case = tmp_path / "case"
    case.mkdir(exist_ok=True)
    text = raw if raw is not None else json.dumps(cfg if cfg is not None else CASE_JSON)
    (case / "coupling.json").write_text(text)
    return case


def _mutate(cfg, path, value=None, delete=False):
    cfg = copy.deepcopy(cfg)
    keys = [int(k) if k.isdigit() else k for k in path.split(".")]
    node = cfg
    for k in keys[:-1]:
        node = node[k]
    if delete:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return cfg


# ----------------------------------------------------------------------------- coupling.json
@pytest.mark.parametrize("path, value, names", [
    ("scene2", {}, ["scene2 = {}", "unknown entry", "allowed in the top level: coupling, inlet, particles, scene, settle"]),
    ("coupling.coupling_intervall", 20, ["coupling.coupling_intervall = 20", "unknown entry", "coupling_interval"]),
    ("particles.diamter", 5e-5, ["particles.diamter", "unknown entry", "diameter"]),
    ("particles.region.low", [0, 0, 0], ["particles.region.low", "allowed in particles.region: hi, lo"]),
    ("scene.materials.0.frcition", 0.3, ["scene.materials[0].frcition = 0.3", "unknown entry"]),
    ("scene.contacts.0.lawx", "hertz", ["scene.contacts[0].lawx", "unknown entry"]),
    ("scene.walls.0.materail", "glass", ["scene.walls[0].materail", "unknown entry"]),
    ("scene.gravty", [0, 0, -9.81], ["scene.gravty", "unknown entry", "gravity"]),
    ("scene.particles", [], ["scene.particles", "unknown entry"]),
])
def test_unknown_keys_are_named_with_the_allowed_ones(tmp_path, path, value, names):
    with pytest.raises(SettingsError) as exc:
        read_case_settings(_case(tmp_path, _mutate(CASE_JSON, path, value)))
    msg = str(exc.value)
    assert msg.startswith(str(tmp_path / "case" / "coupling.json") + ": ")
    for n in names:
        assert n in msg


@pytest.mark.parametrize("path, value, names", [
    ("coupling.frozen", "false", ['coupling.frozen = "false"', "true or false"]),
    ("coupling.frozen", 0, ["coupling.frozen = 0", "true or false"]),
    ("coupling.dem_dt", "1e-6", ['coupling.dem_dt = "1e-6"', "must be a number > 0 [s], not a string"]),
    ("coupling.dem_dt", [1e-6], ["coupling.dem_dt = [1e-06]", "not a list"]),
    ("coupling.dem_dt", float("nan"), ["coupling.dem_dt = NaN", "finite"]),
    ("coupling.coupling_interval", "20", ['coupling.coupling_interval = "20"', "an integer >= 1"]),
    ("coupling.coupling_interval", 2.5, ["coupling.coupling_interval = 2.5", "an integer >= 1"]),
    ("coupling.drag", ["di-felice"], ['coupling.drag = ["di-felice"]', "one of: di-felice, gidaspow, beetstra"]),
    ("coupling.void_fraction", "voronoi", ["coupling.void_fraction", "centre, divided, analytic"]),
    ("particles.diameter", "5e-5", ['particles.diameter = "5e-5"', "not a string"]),
    ("particles.region.lo", [0, 0], ["particles.region.lo = [0, 0]", "list of 3 numbers"]),
    ("scene.materials.0.E", "1e6", ['scene.materials[0].E = "1e6"', "[Pa], not a string"]),
    ("scene.materials.0.E", 1e300, ["scene.materials[0].E = 1e+300", "<= 1e+30 [Pa]"]),
    ("scene.materials.0.density", 1e300, ["scene.materials[0].density = 1e+300", "<= 1e+18 [kg/m^3]"]),
    ("scene.materials.0.restitution", 1.5, ["scene.materials[0].restitution = 1.5", "<= 1"]),
    ("scene.walls.0.type", "cylinder", ['scene.walls[0].type = "cylinder"', "plane, box"]),
    ("particles.material", "steel", ['particles.material = "steel"', "one of the scene's materials: glass"]),
    ("scene.walls.0.material", "steel", ['scene.walls[0].material = "steel"', "one of the materials: glass"]),
])
def test_wrong_types_and_ranges_name_the_entry(tmp_path, path, value, names):
    with pytest.raises(SettingsError) as exc:
        read_case_settings(_case(tmp_path, _mutate(CASE_JSON, path, value)))
    for n in names:
        assert n in str(exc.value)


@pytest.mark.parametrize("path, names", [
    ("coupling", ["coupling is missing", "coupling_interval, dem_dt"]),
    ("particles", ["particles is missing"]),
    ("scene", ["scene is missing"]),
    ("particles.diameter", ["particles.diameter is missing", "[m]"]),
    ("particles.region", ["particles.region is missing"]),
    ("coupling.coupling_interval", ["coupling.coupling_interval is missing", "DEM steps per fluid step"]),
    ("coupling.dem_dt", ["coupling.dem_dt is missing", "DEM time step [s]"]),
    ("scene.materials.0.E", ["scene.materials[0].E is missing", "Young's modulus"]),
    ("scene.contacts.0.materials", ["scene.contacts[0].materials is missing"]),
])
def test_missing_entries_are_named(tmp_path, path, names):
    with pytest.raises(SettingsError) as exc:
        read_case_settings(_case(tmp_path, _mutate(CASE_JSON, path, delete=True)))
    for n in names:
        assert n in str(exc.value)


@pytest.mark.parametrize("raw, names", [
    ('{"coupling": {"dem_dt": 1e-6,, }}', ["coupling.json: invalid JSON at line 1, column 30"]),
    ('{\n "coupling": {\n  "frozen": False\n }\n}', ["coupling.json: invalid JSON at line 3, column 13"]),
    ("", ["coupling.json: the file is empty"]),
    ("[1, 2, 3]", ["coupling.json: (top level) = [1, 2, 3]: must be a JSON object"]),
])
def test_invalid_json_names_file_line_and_column(tmp_path, raw, names):
    with pytest.raises(SettingsError) as exc:
        read_case_settings(_case(tmp_path, raw=raw))
    for n in names:
        assert n in str(exc.value)


def test_missing_coupling_json_names_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"case/coupling.json: no such coupling.json"):
        read_case_settings(tmp_path / "case")


def test_shipped_case_loads_with_numbers_as_numbers():
    cfg = read_case_settings(ROOT / "foam_cases/coupledBed")
    s = CouplingSettings.from_dict(cfg["coupling"])
    assert (s.coupling_interval, s.dem_dt, s.frozen) == (100, 1e-6, False)
    assert cfg["scene"]["materials"][0]["E"] == 1e6


def test_coupling_settings_from_python_check_every_entry():
    with pytest.raises(SettingsError, match="coupling settings: coupling_interval is missing: required"):
        CouplingSettings(dem_dt=1e-6)
    with pytest.raises(SettingsError, match="coupling settings: dem_dt is missing"):
        CouplingSettings(coupling_interval=10)
    with pytest.raises(SettingsError, match='coupling settings: frozen = "false": must be true or false'):
        CouplingSettings(coupling_interval=10, dem_dt=1e-6, frozen="false")
    with pytest.raises(SettingsError, match="coupling settings: coupling.nprocs = 0: must be an integer >= 1"):
        CouplingSettings.from_dict({"coupling_interval": 10, "dem_dt": 1e-6, "nprocs": 0})
    s = CouplingSettings(coupling_interval=np.int64(10), dem_dt=np.float64(1e-6))
    assert type(s.coupling_interval) is int and s.fluid_dt == pytest.approx(1e-5, rel=1e-15)


# ----------------------------------------------------------------------------- controlDict
def _control(tmp_path, control, interval):
    (tmp_path / "system").mkdir(exist_ok=True)
    (tmp_path / "system" / "controlDict").write_text(
        f"FoamFile {{ version 2.0; format ascii; class dictionary; object controlDict; }}\n"
        f"deltaT 1e-4;\nwriteControl {control};\nwriteInterval {interval};\n")
    return tmp_path


def test_run_time_write_control_is_converted_to_coupling_steps(tmp_path):
    s = CouplingSettings(coupling_interval=100, dem_dt=1e-6)
    assert write_every_from_control(_control(tmp_path, "runTime", "0.002"), s) == 20
    assert write_every_from_control(_control(tmp_path, "adjustableRunTime", "1e-4"), s) == 1
    assert write_every_from_control(_control(tmp_path, "timeStep", "7"), s) == 7


@pytest.mark.parametrize("control, interval, names", [
    ("runTime", "0.00015", ["writeInterval = 0.00015 (s, 1.5 fluid steps of 0.0001 s)", "whole number >= 1 of fluid steps"]),
    ("runTime", "5e-5", ["writeInterval = 5e-5", "whole number >= 1"]),
    ("cpuTime", "10", ["writeControl = cpuTime", "timeStep, runTime, adjustableRunTime"]),
    ("timeStep", "2.5", ["writeInterval = 2.5", "whole number"]),
])
def test_write_control_off_the_coupling_grid_is_refused(tmp_path, control, interval, names):
    s = CouplingSettings(coupling_interval=100, dem_dt=1e-6)
    with pytest.raises(ValueError) as exc:
        write_every_from_control(_control(tmp_path, control, interval), s)
    for n in names:
        assert n in str(exc.value)


# ----------------------------------------------------------------------------- Python API
def _mat(**kw):
    base = dict(name="glass", E=1e7, nu=0.3, density=2500.0, friction=0.3, restitution=0.8)
    base.update(kw)
    return dem.Material(**base)


@pytest.mark.parametrize("kw, names", [
    ({"frcition": 0.3}, ["glass: unknown material parameter 'frcition'", "yield_pressure"]),
    ({"E": 1e300}, ["glass: E must be > 0, within [1e-12, 1e+30] Pa, got 1e+300"]),
    ({"E": "1e6"}, ["glass: E [Pa] must be a number, got '1e6'"]),
    ({"density": 1e300}, ["glass: density must be > 0, within [0.01, 1e+18] kg/m^3"]),
    ({"density": math.inf}, ["glass: density [kg/m^3] must be finite"]),
    ({"yield_pressure": "1e8"}, ["glass: yield_pressure must be a number"]),
])
def test_material_refuses_unknown_and_absurd_entries(kw, names):
    with pytest.raises(ValueError) as exc:
        _mat(**kw)
    for n in names:
        assert n in str(exc.value)


def _sim():
    sim = dem.Simulation(gravity=(0, 0, -9.81))
    sim.add_material(_mat())
    return sim


@pytest.mark.parametrize("kw, names", [
    ({"frcition": 0.3}, ["set_contact('glass', 'glass'): parameter 'frcition' is unknown", "allowed: Estar"]),
    ({"stiffness": 1e3}, ["parameter 'stiffness' is not read by this pair's laws", "normal hertz"]),
    ({"friction": "0.3"}, ["parameter friction must be a finite number, got '0.3'"]),
])
def test_set_contact_refuses_parameters_its_laws_do_not_read(kw, names):
    with pytest.raises(ValueError) as exc:
        _sim().set_contact("glass", "glass", law="hertz-mindlin", **kw)
    for n in names:
        assert n in str(exc.value)


@pytest.mark.parametrize("kw, names", [
    ({"radius": 1e-200}, ["radius = 1e-200 m: must be in [1e-09, 1000] m"]),
    ({"v": (0.0, 0.0, 1e200)}, ["particle velocity v = 1e+200 m/s", "<= 10000 m/s"]),
    ({"omega": (1e12, 0.0, 0.0)}, ["angular velocity omega", "<= 10000 m/s"]),
])
def test_extreme_particle_values_name_the_parameter(kw, names):
    args = {"x": [[0.0, 0.0, 0.01]], "radius": 1e-3, "material": "glass", **kw}
    with pytest.raises(ValueError) as exc:
        _sim().add_particles(**args)
    for n in names:
        assert n in str(exc.value)


def test_strings_where_numbers_belong_are_named():
    with pytest.raises(ValueError, match=r"gravity must be 3 finite numbers \[m/s\^2\], got 'down'"):
        dem.Simulation(gravity="down")
    with pytest.raises(ValueError, match=r"add_particles: x \(n, 3\) \[m\] and radius \[m\] must be numbers, "
                                         r"got x = \[\[0, 0, 0\]\], radius = 1e-3"):
        _sim().add_particles([[0, 0, 0]], "1e-3", "glass")
    with pytest.raises(ValueError, match=r"skin must be a number > 0 m, got '1e-4'"):
        dem.Simulation(skin="1e-4")


def test_impact_velocity_out_of_range_is_named():
    sim = _sim()
    sim.add_particles([[0, 0, 0.01]], 1e-3, "glass")
    with pytest.raises(ValueError, match=r"impact_velocity = 1e\+200: must be a number in \(0, 10000\] m/s"):
        sim.set_timestep(0.2, impact_velocity=1e200)
    with pytest.raises(ValueError, match=r"time-step fraction = '0.2': must be a number in \(0, 1\]"):
        sim.set_timestep("0.2")


def _pair_on_floor():
    sim = _sim()
    sim.add_wall(dem.PlaneWall((0, 0, 0), (0, 0, 1), "glass"))
    sim.add_particles([[0, 0, 1.0e-3], [3e-3, 0, 1.0e-3]], 1e-3, "glass")
    sim.set_timestep(0.2)
    sim.run(20)
    return sim


def test_new_dt_after_a_run_is_checked_like_the_first():
    sim = _pair_on_floor()
    t_h = sim.critical_times()[1]
    sim.dt = 20 * t_h
    with pytest.raises(ValueError, match=r"dt = .* s resolves no contact: the shortest Hertz contact time"):
        sim.run(1)
    assert sim.stats.steps == 20
    with pytest.raises(ValueError, match="dt must be a number > 0"):
        sim.dt = "1e-6"
    sim.dt = 0.05 * t_h
    sim.run(1)
    assert sim.stats.steps == 21


def test_particles_added_after_a_run_with_deep_overlap_are_refused():
    sim = _pair_on_floor()
    sim.add_particles([[3e-3, 0, 2.5e-3]], 1e-3, "glass")      # half a radius into pid 1
    with pytest.raises(ValueError, match=r"initial overlap of particles 1 and 2 is 0\.5\d* of the smaller radius"):
        sim.run(1)
    sim.state.x[sim.state.index_of([2])[0], 2] = 3.05e-3       # placed clear of it: accepted
    sim.run(1)
    assert sim.state.n == 3


@pytest.mark.parametrize("field, value, names", [
    ("v", np.nan, ["particle 1: v = [0.0, nan, ", "] is not finite at the start of the run"]),
    ("x", np.inf, ["particle 1: x = ", "inf", "is not finite"]),
    ("external_force", np.nan, ["particle 1: external_force"]),
    ("mass", np.inf, ["particle 1: mass = inf is not finite"]),
    ("mass", -1.0, ["particle 1: mass = -1.0 must be > 0"]),
])
def test_nan_written_into_the_state_is_named_at_the_next_run(field, value, names):
    sim = _pair_on_floor()
    row = sim.state.index_of([1])[0]
    a = getattr(sim.state, field)
    if a.ndim == 2:
        a[row, 1] = value
    else:
        a[row] = value
    with pytest.raises(StateError) as exc:
        sim.run(5)
    for n in names:
        assert n in str(exc.value)


def test_nan_appearing_during_a_run_is_caught_at_the_next_neighbour_rebuild():
    sim = dem.Simulation(gravity=(0, 0, 0))
    sim.add_material(_mat())
    sim.add_particles([[0, 0, 0], [0.1, 0, 0]], 1e-3, "glass", v=[[5.0, 0, 0], [0, 0, 0]])
    sim.dt = 1e-6
    sim.run(1)

    class Poison:
        every = 1

        def __call__(self, s):
            if s.stats.steps == 3:
                s.state.omega[s.state.index_of([1])[0]] = np.nan

    # pid 0 moves 5 um per step: a rebuild within 0.2 mm / 2 / 5 um = 20 steps
    with pytest.raises(StateError, match=r"particle 1: omega = \[nan, nan, nan\] is not finite at a neighbour rebuild"):
        sim.run(200, callbacks=[Poison()])


def test_memory_estimate_refuses_a_set_up_that_does_not_fit(monkeypatch):
    import dem.state

    monkeypatch.setattr(dem.state, "available_memory", lambda: 1.0e6)
    sim = _sim()
    with pytest.raises(MemoryError, match=r"add_particles: 1000 particles need about 0.0011 GB .*only 0.001 GB "
                                          r"are available \(MemAvailable of /proc/meminfo\)"):
        sim.add_particles(np.random.default_rng(0).random((1000, 3)), 1e-3, "glass")
    assert dem.state.check_memory(10, available=1e9) == 10 * dem.state.PEAK_BYTES_PER_PARTICLE


def test_available_memory_reads_proc_meminfo():
    from dem.state import available_memory

    avail = available_memory()
    assert avail is None or 1e6 < avail < 1e15


# ----------------------------------------------------------------------------- soft contacts
def _soft_drop(height=0.05):
    sim = dem.Simulation(gravity=(0, 0, -9.81))
    sim.add_material(dem.Material("soft", E=1e4, nu=0.3, density=1000.0, friction=0.3, restitution=0.8))
    sim.add_wall(dem.PlaneWall((0, 0, 0), (0, 0, 1), "soft"))
    sim.add_particles([[0, 0, height]], 1e-3, "soft")
    return sim


def test_time_step_resolves_the_contact_at_the_drop_speed():
    sim = _soft_drop(height=0.5)
    assert sim.drop_height() == pytest.approx(0.5, rel=1e-12)
    v = math.sqrt(2 * 9.81 * 0.5)
    m = 1000.0 * 4 / 3 * math.pi * 1e-9
    e_star = 1.0 / (2 * (1 - 0.3 ** 2) / 1e4)
    t_h = hertz_contact_time(0.5e-3, 0.5 * m, e_star, v)    # a pair of them (shorter than on the wall)
    assert sim.critical_times()[1] == pytest.approx(t_h, rel=1e-12)
    dt = sim.set_timestep(0.2)
    assert dt == pytest.approx(t_h / 20, rel=1e-12)          # Rayleigh's 0.2 t_R would be 3x longer
    assert 0.2 * sim.critical_times()[0] > 3 * dt


def test_deep_overlaps_of_a_soft_material_are_warned_once():
    sim = _soft_drop()
    sim.set_timestep(0.2)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim.run(1500)
        sim.run(1500)
    over = [w for w in caught if "contact overlaps reach" in str(w.message)]
    assert len(over) == 1
    assert "of the smaller radius (> 0.2)" in str(over[0].message)
    assert sim.stats.max_overlap_fraction > 0.5
    assert sim.stats.steps_per_contact >= 20


def test_a_stiff_bed_does_not_warn_about_overlaps():
    sim = _pair_on_floor()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim.run(200)
    assert 0.0 < sim.stats.max_overlap_fraction < 0.01


def test_cells_smaller_than_the_particles_are_warned_about():
    radius = np.full(10, 25e-6)
    small = CartesianMesh((0, 0, 0), (4e-4, 4e-4, 4e-4), (10, 10, 10))     # 40 um cells, d = 50 um
    with pytest.warns(RuntimeWarning, match=r"fluid cells down to 4e-05 m .* smaller than the particle "
                                            r"diameter 5e-05 m: the void fraction and the drag"):
        assert check_cell_size(small, radius) is not None
    assert check_cell_size(small, radius, smoothing_length=1.5e-4) is None
    assert check_cell_size(CartesianMesh((0, 0, 0), (4e-4, 4e-4, 4e-4), (2, 2, 2)), radius) is None


# ----------------------------------------------------------------------------- scene files, bed.json
def test_scene_file_errors_name_the_file_and_entry(tmp_path):
    scene = {"gravity": [0, 0, -9.81], "materials": [{"name": "g", "E": 1e7, "nu": 0.3, "density": 2500}],
             "particles": [{"material": "g", "radius": 1e-3, "lattice": {"lo": [0, 0, 0], "hi": [0.01] * 3,
                                                                          "spacing": "3e-3"}}]}
    f = tmp_path / "demDict.json"
    f.write_text(json.dumps(scene))
    with pytest.raises(SettingsError, match=r"demDict.json: particles\[0\].lattice.spacing = \"3e-3\": must be a number > 0"):
        dem.load_scene(f)
    f.write_text('{"materials": [}')
    with pytest.raises(SettingsError, match=r"demDict.json: invalid JSON at line 1, column 16"):
        dem.load_scene(f)


def test_bed_settings_check_the_file_its_variants_and_overrides(tmp_path):
    from coupler.cases.fluidised_bed.settings import load_settings

    for variant in ("full", "small", "quick"):
        assert load_settings(variant).n_particles > 0
    short = json.loads((ROOT / "foam_cases/fluidisedBed/full-short.json").read_text())
    assert load_settings("full", overrides=short).raw["protocol"]["hold_fluid"] == 0.02
    longer = json.loads((ROOT / "foam_cases/fluidisedBed/full-fixed-bed.json").read_text())
    assert load_settings("full", overrides=longer).raw["protocol"]["hold_fixed"] == 0.03
    with pytest.raises(SettingsError, match=r'--override \(entries of bed.json\): protocol.hold_fluid = "0.02": '
                                            r"must be a number > 0 \[s\], not a string"):
        load_settings("small", overrides={"protocol": {"hold_fluid": "0.02"}})
    with pytest.raises(SettingsError, match=r"dem.contact_law = \"hertz-mindln\": unknown contact law preset"):
        load_settings("small", overrides={"dem": {"contact_law": "hertz-mindln"}})
    bed = json.loads((ROOT / "foam_cases/fluidisedBed/bed.json").read_text())
    bed["variants"]["full"]["packing"]["fil_solid_fraction"] = 0.2
    (tmp_path / "bed.json").write_text(json.dumps(bed))
    with pytest.raises(SettingsError, match=r"bed.json: variants.full.packing.fil_solid_fraction = 0.2: unknown entry"):
        load_settings("small", path=tmp_path / "bed.json")
    del bed["variants"]["full"]["packing"]["fil_solid_fraction"]
    del bed["gas"]["viscosity"]
    (tmp_path / "bed.json").write_text(json.dumps(bed))
    with pytest.raises(SettingsError, match=r"bed.json \(variant small\): gas.viscosity is missing"):
        load_settings("small", path=tmp_path / "bed.json")
    (tmp_path / "bed.json").write_text(json.dumps(bed)[:-3])
    with pytest.raises(SettingsError, match=r"bed.json: invalid JSON at line 1"):
        load_settings("small", path=tmp_path / "bed.json")
