"""The rules of JSON settings files: small checkers and the DEM scene's entries.

Every failure is a :class:`SettingsError` (a ValueError) worded
``<file>: <entry path> = <value>: <rule / allowed values>`` (or ``<file>: <entry path> is
missing: <rule>``), raised before any work. Entry paths use dots for blocks and ``[i]`` for
list items (``scene.materials[0].friction``). Keys starting with ``_`` are comments
(``"_doc"``) and are accepted in every block; any other key not in a block's schema is an
error listing the allowed ones. Numbers must be JSON numbers (not strings, lists or
booleans), booleans must be ``true``/``false``. coupler/settings_schema.py builds the
coupling.json and bed.json schemas from the same pieces.
"""
from __future__ import annotations

import json
import math
import numbers
from pathlib import Path


#: particle radii the engine accepts [m] (below: no meaningful contact or drag; above: not DEM)
RADIUS_RANGE = (1e-9, 1e3)


class SettingsError(ValueError):
    """A settings entry that breaks its rule (the message names file, entry and rule)."""


def show(value) -> str:
    """The value as it would read in the JSON file, shortened."""
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _join(path: str, key) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else str(key)


class Spec:
    """One entry's rule. ``check(value, file, path)`` returns the value (numbers as float or
    int) or raises SettingsError; ``rule`` is the wording used in messages and docs."""
    rule = "any value"

    def check(self, value, file: str, path: str):
        return value

    def fail(self, value, file: str, path: str, rule: str | None = None):
        raise SettingsError(f"{file}: {path} = {show(value)}: {rule or self.rule}")


class Any(Spec):
    pass


class Num(Spec):
    """A finite JSON number, optionally bounded (gt/ge/lt/le) and integral."""

    def __init__(self, gt=None, ge=None, lt=None, le=None, unit: str = "", integer: bool = False):
        self.gt, self.ge, self.lt, self.le, self.unit, self.integer = gt, ge, lt, le, unit, integer
        parts = []
        if ge is not None:
            parts.append(f">= {ge:g}")
        if gt is not None:
            parts.append(f"> {gt:g}")
        if le is not None:
            parts.append(f"<= {le:g}")
        if lt is not None:
            parts.append(f"< {lt:g}")
        kind = "an integer" if integer else "a number"
        self.rule = f"must be {kind}" + (" " + " and ".join(parts) if parts else "") + \
                    (f" [{unit}]" if unit else "")

    def check(self, value, file, path):
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            what = "a string" if isinstance(value, str) else "a list" if isinstance(value, list) \
                else "a block" if isinstance(value, dict) else "a boolean" if isinstance(value, bool) \
                else "null" if value is None else type(value).__name__
            self.fail(value, file, path, f"{self.rule}, not {what}")
        if not math.isfinite(value):
            self.fail(value, file, path, f"{self.rule} and finite")
        if self.integer:
            if value != int(value):
                self.fail(value, file, path)
            value = int(value)
        else:
            value = float(value)
        if ((self.gt is not None and not value > self.gt) or (self.ge is not None and not value >= self.ge)
                or (self.lt is not None and not value < self.lt) or (self.le is not None and not value <= self.le)):
            self.fail(value, file, path)
        return value


def Int(ge=None, le=None, **kw) -> Num:
    return Num(ge=ge, le=le, integer=True, **kw)


class Bool(Spec):
    rule = "must be true or false (a JSON boolean, not a string or number)"

    def check(self, value, file, path):
        if not isinstance(value, bool):
            self.fail(value, file, path)
        return value


class Str(Spec):
    """A string, optionally one of ``choices``."""

    def __init__(self, choices=None):
        self.choices = tuple(choices) if choices is not None else None
        self.rule = ("must be one of: " + ", ".join(self.choices)) if self.choices else "must be a string"

    def check(self, value, file, path):
        if not isinstance(value, str) or (self.choices is not None and value not in self.choices) \
                or (self.choices is None and not value):
            self.fail(value, file, path)
        return value


class Nullable(Spec):
    def __init__(self, spec: Spec):
        self.spec = spec
        self.rule = spec.rule + " (or null)"

    def check(self, value, file, path):
        return None if value is None else self.spec.check(value, file, path)


class Vec(Spec):
    """A list of exactly ``n`` items of ``item`` (default: numbers)."""

    def __init__(self, n: int = 3, item: Spec | None = None, unit: str = ""):
        self.n, self.item = n, item or Num(unit=unit)
        self.rule = f"must be a list of {n} numbers" + (f" [{unit}]" if unit else "") \
            if item is None else f"must be a list of {n} items, each {self.item.rule.removeprefix('must be ')}"

    def check(self, value, file, path):
        if not isinstance(value, list) or len(value) != self.n:
            self.fail(value, file, path)
        return [self.item.check(v, file, _join(path, i)) for i, v in enumerate(value)]


class ListOf(Spec):
    def __init__(self, item: Spec, min_len: int = 0):
        self.item, self.min_len = item, min_len
        self.rule = "must be a list" + (f" of at least {min_len} items" if min_len else "")

    def check(self, value, file, path):
        if not isinstance(value, list) or len(value) < self.min_len:
            self.fail(value, file, path)
        return [self.item.check(v, file, _join(path, i)) for i, v in enumerate(value)]


class Block(Spec):
    """A JSON object with named entries. ``required``: keys that must be there (with what
    they are, for the message); ``extra(key) -> Spec | None``: a rule for keys outside
    ``entries`` (None: unknown); ``extra_doc``: how the allowed extra keys read in messages."""

    def __init__(self, entries: dict, required: dict | tuple = (), extra=None, extra_doc: str = ""):
        self.entries = dict(entries)
        self.required = required if isinstance(required, dict) else {k: "required" for k in required}
        self.extra, self.extra_doc = extra, extra_doc
        self.rule = "must be a block {...} of entries"

    def allowed(self) -> str:
        names = ", ".join(sorted(self.entries))
        return names + (f", {self.extra_doc}" if self.extra_doc else "")

    def check(self, value, file, path):
        if not isinstance(value, dict):
            self.fail(value, file, path or "(top level)",
                      f"must be a block {{...}} of entries ({self.allowed()})")
        out = {}
        for key, v in value.items():
            here = _join(path, key)
            if not isinstance(key, str) or key.startswith("_"):
                out[key] = v
                continue
            spec = self.entries.get(key)
            if spec is None and self.extra is not None:
                spec = self.extra(key)
            if spec is None:
                raise SettingsError(f"{file}: {here} = {show(v)}: unknown entry; allowed in "
                                    f"{path or 'the top level'}: {self.allowed()}")
            out[key] = spec.check(v, file, here)
        for key, what in self.required.items():
            if key not in value:
                raise SettingsError(f"{file}: {_join(path, key)} is missing: {what}")
        return out


class Tagged(Spec):
    """A block whose ``tag`` entry (default ``default``) picks one of ``variants`` (Blocks)."""

    def __init__(self, tag: str, variants: dict, default: str | None = None):
        self.tag, self.variants, self.default = tag, variants, default
        self.rule = f"must be a block with {tag} one of: {', '.join(variants)}"

    def check(self, value, file, path):
        if not isinstance(value, dict):
            self.fail(value, file, path)
        kind = value.get(self.tag, self.default)
        if kind not in self.variants:
            self.fail(kind, file, _join(path, self.tag), f"must be one of: {', '.join(self.variants)}")
        return self.variants[kind].check(value, file, path)


def load_json(path, what: str = "settings file") -> dict:
    """The JSON object in ``path``; a missing file, invalid JSON (with line and column) or a
    non-object names the file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such {what}")
    text = path.read_text()
    if not text.strip():
        raise SettingsError(f"{path}: the file is empty; expected a JSON object {{...}}")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SettingsError(f"{path}: invalid JSON at line {exc.lineno}, column {exc.colno}: "
                            f"{exc.msg}") from None
    if not isinstance(data, dict):
        raise SettingsError(f"{path}: (top level) = {show(data)}: must be a JSON object {{...}}")
    return data


# ------------------------------------------------------------------ the DEM scene
def _law_param(key: str):
    from dem.materials import law_parameter_names

    return Nullable(Num()) if key in law_parameter_names() else None


def material_block() -> Block:
    from dem.materials import DENSITY_RANGE, E_RANGE, FRICTION_MAX

    return Block({"name": Str(), "E": Num(ge=E_RANGE[0], le=E_RANGE[1], unit="Pa"),
                  "nu": Num(gt=-1.0, lt=0.5), "density": Num(ge=DENSITY_RANGE[0], le=DENSITY_RANGE[1], unit="kg/m^3"),
                  "friction": Num(ge=0.0, le=FRICTION_MAX), "restitution": Nullable(Num(gt=0.0, le=1.0))},
                 required={"name": "required: the material's name (used by particles, walls, contacts)",
                           "E": "required: Young's modulus [Pa]", "nu": "required: Poisson's ratio",
                           "density": "required [kg/m^3]"},
                 extra=_law_param, extra_doc="and the contact laws' parameters (docs/contact-laws.md)")


def _contact_param(key: str):
    from dem.materials import law_parameter_names

    return Nullable(Num()) if key in law_parameter_names(builtins=True) else None


def contact_block() -> Block:
    return Block({"materials": Vec(2, Str()), "law": Str(), "normal": Str(), "damping": Str(),
                  "tangential": Str(), "bridge": Str()},
                 required={"materials": "required: the two material names of the pair"},
                 extra=_contact_param, extra_doc="and the contact laws' parameters (docs/contact-laws.md)")


def wall_block() -> Tagged:
    plane = Block({"type": Str(("plane", "box")), "point": Vec(unit="m"), "normal": Vec(),
                   "material": Str(), "velocity": Vec(unit="m/s")},
                  required={"point": "required [m]", "normal": "required", "material": "required"})
    box = Block({"type": Str(("plane", "box")), "lo": Vec(unit="m"), "hi": Vec(unit="m"), "material": Str()},
                required={"lo": "required [m]", "hi": "required [m]", "material": "required"})
    return Tagged("type", {"plane": plane, "box": box}, default="plane")


def particles_entry() -> Block:
    region = {"lo": Vec(unit="m"), "hi": Vec(unit="m")}
    return Block({"material": Str(), "radius": Num(gt=0.0, unit="m"), "file": Str(),
                  "v": Vec(unit="m/s"),
                  "lattice": Block({**region, "spacing": Num(gt=0.0, unit="m"), "offset": Num(unit="m")},
                                   required=("lo", "hi", "spacing")),
                  "random_fill": Block({**region, "n": Int(ge=1), "seed": Int(ge=0), "max_tries": Int(ge=1)},
                                       required=("lo", "hi", "n"))},
                 required={"material": "required: a material name"})


def scene_block(with_particles: bool = True) -> Block:
    entries = {"gravity": Vec(unit="m/s^2"), "skin": Nullable(Num(gt=0.0, unit="m")),
               "skin_max": Nullable(Num(gt=0.0, unit="m")),
               "overlap_tolerance": Num(ge=0.0), "materials": ListOf(material_block(), min_len=1),
               "contacts": ListOf(contact_block()), "walls": ListOf(wall_block()),
               "periodic": ListOf(Block({"axis": Int(ge=0, le=2), "lo": Num(unit="m"), "hi": Num(unit="m")},
                                        required=("axis", "lo", "hi"))),
               "timestep": Block({"fraction": Num(gt=0.0, le=1.0), "impact_velocity": Nullable(Num(gt=0.0, unit="m/s")),
                                  "dt": Num(gt=0.0, unit="s")}),
               "dt": Nullable(Num(gt=0.0, unit="s"))}
    if with_particles:
        entries["particles"] = ListOf(particles_entry())
    return Block(entries, required={"materials": "required: a list of materials (name, E, nu, density, ...)"})


def check_scene(cfg, file: str = "scene", path: str = "", with_particles: bool = True) -> dict:
    """The scene (dem/scene.py format) checked entry by entry; returns it with numbers as
    float/int. Cross-references (a wall's or contact's material) are checked too."""
    cfg = scene_block(with_particles).check(cfg, file, path)
    names = [m["name"] for m in cfg.get("materials", [])]
    allowed = "one of the materials: " + ", ".join(names)
    seen = set()
    for i, n in enumerate(names):
        if n in seen:
            raise SettingsError(f"{file}: {_join(_join(_join(path, 'materials'), i), 'name')} = "
                                f"{show(n)}: must be unique (given twice)")
        seen.add(n)
    for block in ("contacts", "walls", "particles"):
        for i, entry in enumerate(cfg.get(block, [])):
            where = _join(_join(path, block), i)
            mats = entry.get("materials", []) if block == "contacts" else [entry.get("material")]
            for j, m in enumerate(mats):
                if m not in names:
                    key = _join(_join(where, "materials"), j) if block == "contacts" else _join(where, "material")
                    raise SettingsError(f"{file}: {key} = {show(m)}: must be {allowed}")
    return cfg
