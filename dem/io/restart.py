"""Restart files: one npz with the whole scene (its config, as a scene file holds it), the
particle state, the neighbour lists with their force buffers and contact history, the walls'
travel and the run statistics, the Verlet skin now (it adapts with ``skin_max``), the step of
the last neighbour build and the pair search's slab width. ``load_restart`` returns a
Simulation that continues bit for bit; writes are atomic (a temporary file, then
``os.replace``). A caller's own state rides in the same file (``save_restart(..., extra=)``,
read back by :func:`read_extra`), so the two never come from different steps.
"""
from __future__ import annotations

import json
import os

import numpy as np

from dem.io.atomic import write_npz
from dem.neighbours import ARRAYS, NeighbourLists
from dem.scene import simulation_from_config
from dem.state import FIELDS

FORMAT = 1
#: restarts written before the implicit force had its generic name: field -> the old name
_OLD_FIELD = {"implicit_beta": "drag_beta", "implicit_u": "u_fluid", "implicit_impulse": "drag_impulse"}
#: fields that restarts written before they existed lack; they load as zeros
_ZERO_IF_ABSENT = ("implicit_impulse", "liquid")
_STATS = ("steps", "time", "rebuilds", "min_contact_time", "steps_per_contact",
          "max_overlap_fraction", "warnings")


def save_restart(sim, path, extra: dict | None = None) -> None:
    """Write sim's restart to path (npz, atomic). ``extra``: ``{"meta": JSON-able dict,
    "arrays": {name: array}}`` of the caller, stored alongside (:func:`read_extra`)."""
    sim._prepare()
    arrays = {f"state_{k}": v for k, v in sim.state.arrays().items()}
    arrays.update({f"nb_{k}": v for k, v in sim.neighbours.arrays().items()})
    arrays["wall_point"] = sim._wall_point
    arrays["wall_travel"] = sim._wall_travel
    meta = {"config": sim.to_config(), "next_pid": sim._next_pid,
            "has_implicit": sim._has_implicit,
            "stats": {k: getattr(sim.stats, k) for k in _STATS},
            "hist_names": list(sim._cc.km.history_names), "format": FORMAT,
            "time_base": [sim.integrator.t_base, sim.integrator.steps_base],
            "skin": sim.skin, "build_step": int(sim._build_step),
            "slab_width": int(sim.neighbours.slab_width)}
    if extra is not None:
        meta["extra"] = extra.get("meta", {})
        arrays.update({f"extra_{k}": np.asarray(v) for k, v in extra.get("arrays", {}).items()})
    arrays["meta"] = np.array(json.dumps(meta))
    write_npz(path, arrays)


def load_restart(path):
    """The Simulation saved by :func:`save_restart`."""
    with np.load(os.fspath(path), allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        sim = simulation_from_config(meta["config"])
        st = sim.state
        for k in FIELDS:
            key = f"state_{k}"
            if key not in z.files:
                key = f"state_{_OLD_FIELD.get(k, k)}"
            if key not in z.files and k in _ZERO_IF_ABSENT:
                # restarts written before the field existed: the impulse was not accumulated,
                # the particles carried no liquid
                setattr(st, k, np.zeros((st.x.shape[0], *FIELDS[k])))
                continue
            setattr(st, k, np.ascontiguousarray(z[key]))
        st.untouch_zero_fields()
        sim._next_pid = meta["next_pid"]
        sim._has_implicit = meta.get("has_implicit", meta.get("has_drag", False))
        for k, v in meta["stats"].items():
            setattr(sim.stats, k, v)
        sim.integrator.t_base, sim.integrator.steps_base = meta["time_base"]
        sim._validate()
        sim._setup_contacts()
        sim._wall_arrays()
        if list(sim._cc.km.history_names) != meta["hist_names"]:
            raise ValueError("restart history layout differs from this version's laws")
        sim.neighbours = NeighbourLists.from_arrays(
            {k: z[f"nb_{k}"] for k in ARRAYS if f"nb_{k}" in z.files}, sim._cc.km.history_names)
        sim._wall_point = np.ascontiguousarray(z["wall_point"])
        sim._wall_travel = np.ascontiguousarray(z["wall_travel"])
        sim._disp = np.zeros(st.n)
        # restarts written before these were kept: the skin asked for, a build at the start
        if meta.get("skin") is not None:
            sim.skin = meta["skin"]
        if "build_step" in meta:
            sim._build_step = int(meta["build_step"])
        if "slab_width" in meta:
            sim.neighbours.slab_width = int(meta["slab_width"])
    sim._pid_checked = sim._next_pid
    sim._prepared = True
    return sim


def read_extra(path) -> dict:
    """The caller's state stored by ``save_restart(..., extra=)``: ``{"meta": dict, "arrays":
    {name: array}}`` (empty where the restart has none)."""
    with np.load(os.fspath(path), allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        arrays = {k[6:]: np.array(z[k]) for k in z.files if k.startswith("extra_")}
    return {"meta": meta.get("extra", {}), "arrays": arrays}


#: stands for an entry one side of :func:`first_difference` does not have
ABSENT = "(absent)"


def first_difference(recorded, requested, where: str = ""):
    """(dotted path, recorded value, requested value) of the first entry where two settings
    trees (dicts and lists of JSON values) differ, ``ABSENT`` for a missing key; None when
    equal. A resumed run compares the options it was started with against the new ones."""
    if isinstance(recorded, dict) and isinstance(requested, dict):
        for key in sorted(set(recorded) | set(requested)):
            path = f"{where}.{key}" if where else key
            if key not in recorded or key not in requested:
                return path, recorded.get(key, ABSENT), requested.get(key, ABSENT)
            d = first_difference(recorded[key], requested[key], path)
            if d is not None:
                return d
        return None
    if isinstance(recorded, list) and isinstance(requested, list) and len(recorded) == len(requested):
        for i, (a, b) in enumerate(zip(recorded, requested)):
            d = first_difference(a, b, f"{where}[{i}]")
            if d is not None:
                return d
        return None
    return None if recorded == requested else (where, recorded, requested)
