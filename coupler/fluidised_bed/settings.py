"""The settings of a fluidised-bed run: foam_cases/fluidisedBed/bed.json, one variant of it
(``full``, ``small``, ``quick``) merged over the shared entries, checked before any work."""
from __future__ import annotations

import copy
import json
import math
from dataclasses import dataclass
from pathlib import Path

from .case import TEMPLATE
from .theory import BedProperties

VARIANTS = ("full", "small", "quick")


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _positive(d: dict, key: str, where: str) -> float:
    if key not in d:
        raise ValueError(f"bed.json: '{where}.{key}' is missing")
    value = d[key]
    if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"bed.json: '{where}.{key}' must be a finite number > 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class BedSettings:
    """A checked variant of bed.json; `raw` keeps the merged dictionary for the record."""

    variant: str
    column: tuple            # (Lx, Ly, Lz) [m]
    cells: tuple             # (nx, ny, nz)
    n_particles: int
    props: BedProperties     # d, rho_p, rho_f, mu, g
    raw: dict

    @property
    def area(self) -> float:
        """Column cross-section [m^2]."""
        return self.column[0] * self.column[1]

    @property
    def cell_size(self) -> tuple:
        """(dx, dy, dz) [m]."""
        return tuple(L / n for L, n in zip(self.column, self.cells))

    @property
    def floor(self) -> float:
        """Height of the distributor plate the bed rests on [m]: `distributor_cells` cells
        above the inlet patch, so the cells below it are a gas-only windbox."""
        return self.raw.get("distributor_cells", 1) * self.column[2] / self.cells[2]

    @property
    def particle_mass(self) -> float:
        """Total particle mass [kg]."""
        return self.n_particles * self.props.rho_p * self.props.particle_volume

    def section(self, name: str) -> dict:
        """One top-level group of the merged settings (a copy)."""
        return copy.deepcopy(self.raw[name])


def load_settings(variant: str = "small", path=None, overrides: dict | None = None) -> BedSettings:
    """Read bed.json (default: the template's), merge `variant` and then `overrides`."""
    if variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
    path = Path(path) if path is not None else TEMPLATE / "bed.json"
    base = json.loads(path.read_text())
    variants = base.pop("variants", {})
    if variant not in variants:
        raise ValueError(f"{path}: no variant {variant!r} (has {sorted(variants)})")
    raw = _merge(_merge(base, variants[variant]), overrides or {})
    column = tuple(float(v) for v in raw.get("column", ()))
    cells = tuple(raw.get("cells", ()))
    if len(column) != 3 or any(not (math.isfinite(v) and v > 0) for v in column):
        raise ValueError(f"bed.json: 'column' must be three lengths > 0 [m], got {raw.get('column')!r}")
    if len(cells) != 3 or any(not isinstance(n, int) or n < 1 for n in cells):
        raise ValueError(f"bed.json: 'cells' must be three integers >= 1, got {raw.get('cells')!r}")
    n = raw.get("n_particles")
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"bed.json: 'n_particles' must be an integer >= 1, got {n!r}")
    part, gas = raw["particles"], raw["gas"]
    props = BedProperties(d=_positive(part, "diameter", "particles"),
                          rho_p=_positive(part, "density", "particles"),
                          rho_f=_positive(gas, "density", "gas"),
                          mu=_positive(gas, "viscosity", "gas"))
    for key in ("E", "friction", "restitution"):
        _positive(part, key, "particles")
    if not 0 < part["restitution"] <= 1:
        raise ValueError(f"bed.json: 'particles.restitution' must lie in (0, 1], got {part['restitution']!r}")
    _positive(raw["stiffness"], "E_run", "stiffness")
    if raw["stiffness"].get("E_pack") is not None:
        _positive(raw["stiffness"], "E_pack", "stiffness")
    coupling = raw["coupling"]
    if coupling.get("formulation") not in ("PGF", "FDB"):
        raise ValueError(f"bed.json: 'coupling.formulation' must be PGF or FDB, got {coupling.get('formulation')!r}")
    if not isinstance(coupling.get("coupling_interval"), int) or coupling["coupling_interval"] < 1:
        raise ValueError("bed.json: 'coupling.coupling_interval' must be an integer >= 1")
    proto = raw["protocol"]
    for key in ("hold_fixed", "hold_fluid", "sample_interval"):
        _positive(proto, key, "protocol")
    if not 0 < proto.get("bubble_threshold", 0) < 1:
        raise ValueError("bed.json: 'protocol.bubble_threshold' must lie in (0, 1)")
    nd = raw.get("distributor_cells", 1)
    if not isinstance(nd, int) or not 0 <= nd < cells[2] - 1:
        raise ValueError(f"bed.json: 'distributor_cells' must be an integer in [0, {cells[2] - 1}), got {nd!r}")
    dx = column[0] / cells[0]
    if dx < 2.0 * props.d:
        raise ValueError(f"bed.json: cells of {dx:.3g} m are under two particle diameters "
                         f"({2 * props.d:.3g} m): the void fraction would not be meaningful")
    return BedSettings(variant=variant, column=column, cells=tuple(int(c) for c in cells),
                       n_particles=int(n), props=props, raw=raw)
