"""The entries of a coupled case's coupling.json and of the fluidised bed's bed.json.

Built from the checkers of dem/schema.py, so every bad entry reads
``<file>: <entry path> = <value>: <rule / allowed values>`` (docs/robustness.md lists the
checks). To add an entry to either file, add its rule here: a key not listed is an error.
"""
from __future__ import annotations

from dem.schema import (RADIUS_RANGE, Any, Block, Bool, Int, ListOf, Nullable, Num, SettingsError, Spec, Str,
                        Vec, check_scene, load_json, show)

from . import voidfraction as vf
from .drag import DRAG_LAWS
from .forces import FORMULATIONS
from .interpolation import METHODS

BRIDGES = ("file", "mpi", "stub")

# the coupling block (CouplingSettings); required entries have no silent default
COUPLING_RULES = {
    "formulation": Str(FORMULATIONS), "drag": Str(DRAG_LAWS), "void_fraction": Str(vf.MODELS),
    "eps_min": Num(gt=0.0, lt=1.0), "smoothing_length": Num(ge=0.0, unit="m"),
    "interpolation": Str(METHODS), "coupling_interval": Int(ge=1), "dem_dt": Num(gt=0.0, unit="s"),
    "bridge": Str(BRIDGES), "nprocs": Int(ge=1), "end_time": Num(gt=0.0, unit="s"),
    "write_every": Int(ge=0), "frozen": Bool(), "progress_every": Num(ge=0.0, unit="s"),
    "extra": Block({}, extra=lambda key: Any(), extra_doc="any entries (kept for the user)"),
}
COUPLING_REQUIRED = {
    "coupling_interval": "required: DEM steps per fluid step, an integer >= 1 (the fluid's deltaT "
                         "= coupling_interval x dem_dt; run_case writes it into system/controlDict)",
    "dem_dt": "required: the DEM time step [s], below about 1/20 of the Hertz contact time "
              "(scripts/advise.sh CASE prints it); x coupling_interval = the fluid's deltaT",
}


def coupling_block(fields=None) -> Block:
    """The coupling block; ``fields``: CouplingSettings' field names (a field without a rule
    here is accepted as it is)."""
    rules = dict(COUPLING_RULES)
    for name in fields or ():
        rules.setdefault(name, Any())
    return Block(rules, required=COUPLING_REQUIRED)


def particles_block() -> Block:
    region = Block({"lo": Vec(unit="m"), "hi": Vec(unit="m")},
                   required={"lo": "required: the lower corner [m]", "hi": "required: the upper corner [m]"})
    return Block({"material": Str(), "region": region,
                  "diameter": Num(ge=2 * RADIUS_RANGE[0], le=2 * RADIUS_RANGE[1], unit="m"),
                  "packing": Str(("cubic", "random")), "spacing_over_d": Num(ge=1.0),
                  "solid_fraction": Num(gt=0.0, lt=1.0), "n_particles": Int(ge=1), "seed": Int(ge=0)},
                 required={"diameter": "required: the particle diameter [m]",
                           "region": "required: {\"lo\": [x, y, z], \"hi\": [x, y, z]} [m], where the bed is built"})


def inlet_block() -> Block:
    """The inlet velocity schedule (coupler/inlet.py checks the order of the times)."""
    pair = Vec(2, Num(), unit="")
    pair.rule = "must be a pair [time [s], velocity [m/s]] of numbers"
    return Block({"patch": Str(), "schedule": ListOf(pair, min_len=1),
                  "interpolation": Str(("step", "linear")), "direction": Vec()},
                 required={"schedule": "required: [[time [s], superficial velocity [m/s]], ...]"})


def settle_block() -> Block:
    return Block({"time": Num(ge=0.0, unit="s")},
                 required={"time": "required: how long the particles settle under gravity, gas off [s]"})


# top-level blocks of coupling.json: name -> (rule, what it is when missing or None if optional)
CASE_BLOCKS = {
    "coupling": (None, "required: the coupling block (coupling_interval, dem_dt, formulation, ...)"),
    "particles": (particles_block, "required: the particles block (material, diameter, region, packing)"),
    "scene": (None, "required: the DEM scene block (gravity, materials, contacts, walls)"),
    "inlet": (inlet_block, None),
    "settle": (settle_block, None),
}


def check_case_settings(cfg, file: str = "coupling.json", coupling_fields=None) -> dict:
    """coupling.json checked entry by entry (blocks, keys, types, ranges, material names)."""
    entries = {name: (make() if make is not None else Any()) for name, (make, _) in CASE_BLOCKS.items()}
    entries["coupling"] = coupling_block(coupling_fields)
    top = Block(entries, required={k: what for k, (_, what) in CASE_BLOCKS.items() if what})
    cfg = top.check(cfg, file, "")
    cfg["scene"] = check_scene(cfg["scene"], file, "scene", with_particles=False)
    names = [m["name"] for m in cfg["scene"].get("materials", [])]
    mat = cfg["particles"].get("material", names[0] if names else None)
    if mat not in names:
        raise SettingsError(f"{file}: particles.material = {show(mat)}: must be one of the scene's "
                            f"materials: {', '.join(names)}")
    return cfg


def read_case_file(path) -> dict:
    return check_case_settings(load_json(path, "coupling.json (every coupled case needs one)"), str(path))


# ------------------------------------------------------------------ bed.json
class ContactPreset(Spec):
    """The name of a contact-law preset of dem/contact/registry.py."""
    rule = "must be a contact-law preset (hertz-mindlin, hertz-no-slip, ...)"

    def check(self, value, file, path):
        from dem.contact.registry import get_preset

        if not isinstance(value, str):
            self.fail(value, file, path)
        try:
            get_preset(value)
        except ValueError as exc:
            self.fail(value, file, path, str(exc))
        return value


def _bed_blocks() -> dict:
    pos = lambda unit="": Num(gt=0.0, unit=unit)  # noqa: E731
    material = {"E": pos("Pa"), "nu": Num(gt=-1.0, lt=0.5), "friction": Num(ge=0.0),
                "restitution": Num(gt=0.0, le=1.0)}
    factors = ListOf(Num(gt=0.0))
    return {
        "gas": {"density": pos("kg/m^3"), "viscosity": pos("Pa s")},
        "particles": {"diameter": pos("m"), "density": pos("kg/m^3"), **material},
        "walls": material,
        "stiffness": {"E_run": pos("Pa"), "E_pack": Nullable(pos("Pa"))},
        "dem": {"contact_law": ContactPreset(), "dt_steps_per_contact": pos(), "impact_velocity": pos("m/s"),
                "skin_fraction": pos(), "skin_max_fraction": Nullable(pos()), "threads": Int(ge=0)},
        "coupling": {"formulation": Str(FORMULATIONS), "drag": Str(DRAG_LAWS), "void_fraction": Str(vf.MODELS),
                     "interpolation": Str(METHODS), "bridge": Str(("file", "mpi")), "coupling_interval": Int(ge=1)},
        "packing": {"method": Str(("random-fill-and-settle",)), "fill_solid_fraction": Num(gt=0.0, lt=1.0),
                    "seed": Int(ge=0), "settle_time": pos("s"), "settle_ke_per_particle": pos("J"),
                    "quench_time": Num(ge=0.0, unit="s"), "quench_interval": pos("s"),
                    "resettle_time": Num(ge=0.0, unit="s"), "max_tries": Int(ge=1),
                    "contact_law": Nullable(ContactPreset())},
        "protocol": {"u_ref": Str(("di-felice",)), "factors_up": factors, "factors_down": factors,
                     "hold_fixed": pos("s"), "hold_fluid": pos("s"), "ramp": Num(ge=0.0, unit="s"),
                     "average_fraction": Num(gt=0.0, le=1.0), "sample_interval": pos("s"),
                     "bubble_threshold": Num(gt=0.0, lt=1.0), "bubble_detect_fraction": Num(gt=0.0, lt=1.0)},
        "output": {"vtk_interval": pos("s")},
    }


# entries every merged bed.json variant needs (the others have defaults in the code)
BED_REQUIRED = {
    "gas": ("density", "viscosity"),
    "particles": ("diameter", "density", "E", "nu", "friction", "restitution"),
    "walls": ("E", "nu", "friction", "restitution"),
    "stiffness": ("E_run",),
    "dem": ("dt_steps_per_contact", "impact_velocity", "skin_fraction"),
    "coupling": ("formulation", "drag", "void_fraction", "interpolation", "bridge", "coupling_interval"),
    "packing": ("fill_solid_fraction", "seed", "settle_time", "settle_ke_per_particle"),
    "protocol": ("factors_up", "factors_down", "hold_fixed", "hold_fluid", "ramp", "average_fraction",
                 "sample_interval", "bubble_threshold", "bubble_detect_fraction"),
    "output": ("vtk_interval",),
}
BED_TOP = {"column": Vec(unit="m"), "cells": Vec(3, Int(ge=1)), "n_particles": Int(ge=1),
           "distributor_cells": Int(ge=0)}


def bed_block(complete: bool, with_variants: bool = False) -> Block:
    """bed.json's schema; ``complete``: a merged variant (every required entry present),
    else a part of one (the shared entries, a variant, an --override)."""
    blocks = {}
    for name, rules in _bed_blocks().items():
        req = {k: "required" for k in BED_REQUIRED.get(name, ())} if complete else {}
        blocks[name] = Block(rules, required=req)
    entries = {**BED_TOP, **blocks}
    if with_variants:
        part = bed_block(False)
        entries["variants"] = Block({}, extra=lambda key: part, extra_doc="variants by name")
    required = {k: "required" for k in (*BED_TOP, *BED_REQUIRED) if k != "distributor_cells"} if complete else {}
    return Block(entries, required=required)


def check_bed_part(d, file: str, with_variants: bool = False) -> dict:
    return bed_block(False, with_variants).check(d, file, "")


def check_bed(d, file: str) -> dict:
    return bed_block(True).check(d, file, "")
