"""What a case must hold before the solver is launched, checked from Python.

The solver checks all of this itself, but a solver that dies at start-up costs a launch and,
before the solver initialised MPI first thing, could leave ``MPI_Comm_spawn`` waiting forever.
This check names the file and entry in under 0.1 s for a small case. It covers the files the
solver reads at start (controlDict, couplingProperties, transportProperties, fvSolution,
fvSchemes, the mesh and the start fields U and p_rgh, per processor when decomposed) and the
entries that tie the two sides together; the field values themselves are the solver's to check.
"""
from __future__ import annotations

import math
from pathlib import Path

from .base import BridgeError


class CaseError(BridgeError, ValueError):
    """The case cannot run: a file is missing or an entry has a value the solver refuses."""


def _parse(path: Path) -> dict:
    import foamlib

    if not path.is_file():
        raise CaseError(f"{path} is missing")
    try:
        d = foamlib.FoamFile(path).as_dict()
    except Exception as exc:  # foamlib raises its own decode errors, with line and column
        raise CaseError(f"{path} does not parse as an OpenFOAM dictionary: {exc}") from None
    d.pop("FoamFile", None)
    return d


def _number(path: Path, d: dict, key: str, *, default=None):
    if key not in d:
        if default is not None:
            return default
        raise CaseError(f"{path}: entry '{key}' is missing")
    v = getattr(d[key], "value", d[key])  # a dimensioned value: its number
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise CaseError(f"{path}: entry '{key}' = {d[key]!r} must be a finite number")
    return v


def _time_dir(base: Path, t: float) -> Path | None:
    for p in base.iterdir() if base.is_dir() else ():
        try:
            if p.is_dir() and abs(float(p.name) - t) <= 1e-9 * max(abs(t), 1e-30):
                return p
        except ValueError:
            continue
    return None


def _patch_names(boundary: Path) -> list[str]:
    import foamlib

    try:
        entries = foamlib.FoamFile(boundary).as_dict()[None]
        return [name for name, _ in entries]
    except Exception as exc:
        raise CaseError(f"{boundary} does not parse: {exc}") from None


def check_case(case, nprocs: int = 1) -> None:
    """Raise ``CaseError`` naming the file and entry when ``case`` cannot start the solver with
    ``nprocs`` ranks (decomposed when > 1)."""
    case = Path(case)
    if not case.is_dir():
        raise CaseError(f"the case folder {case} does not exist")
    sysd, const = case / "system", case / "constant"

    cd_path = sysd / "controlDict"
    cd = _parse(cd_path)
    adj = cd.get("adjustTimeStep", False)
    if adj not in (False, "no", "off", "false", "n"):
        raise CaseError(f"{cd_path}: entry 'adjustTimeStep' = {adj!r} must be 'no': the fluid step is "
                        "the coupling interval (couplingInterval*demTimeStep)")
    dt = _number(cd_path, cd, "deltaT")
    if not dt > 0:
        raise CaseError(f"{cd_path}: entry 'deltaT' = {dt} s must be > 0")

    cp_path = const / "couplingProperties"
    cp = _parse(cp_path)
    form = cp.get("formulation")
    if form not in ("PGF", "FDB"):
        raise CaseError(f"{cp_path}: entry 'formulation' = {form!r}; allowed: PGF, FDB")
    ci = cp.get("couplingInterval")
    if isinstance(ci, bool) or not isinstance(ci, int) or ci < 1:
        raise CaseError(f"{cp_path}: entry 'couplingInterval' = {ci!r} must be an integer >= 1 "
                        "(DEM steps per fluid step)")
    dem_dt = _number(cp_path, cp, "demTimeStep")
    if not dem_dt > 0:
        raise CaseError(f"{cp_path}: entry 'demTimeStep' = {dem_dt} s must be > 0")
    if abs(dt - ci * dem_dt) > 1e-9 * ci * dem_dt:
        raise CaseError(f"{cd_path}: entry 'deltaT' = {dt} s disagrees with couplingInterval*demTimeStep "
                        f"= {ci}*{dem_dt} = {ci * dem_dt} s ({cp_path}); they must be equal")
    timeout = _number(cp_path, cp, "bridgeTimeout", default=60)
    if not timeout > 0:
        raise CaseError(f"{cp_path}: entry 'bridgeTimeout' = {timeout} s must be > 0")

    tp_path = const / "transportProperties"
    tp = _parse(tp_path)
    for key in ("nu", "rho"):
        if not _number(tp_path, tp, key) > 0:
            raise CaseError(f"{tp_path}: entry '{key}' = {tp[key]!r} must be > 0")

    fvs = _parse(sysd / "fvSolution")
    for key in ("solvers", "PIMPLE"):
        if not isinstance(fvs.get(key), dict):
            raise CaseError(f"{sysd / 'fvSolution'}: the dictionary '{key}' is missing")
    _parse(sysd / "fvSchemes")

    roots = [case] if nprocs <= 1 else [case / f"processor{r}" for r in range(nprocs)]
    for root in roots:
        if not root.is_dir():
            raise CaseError(f"{root} is missing: decompose the case for {nprocs} ranks (decomposePar)")
        if not (root / "constant" / "polyMesh" / "owner").is_file():
            raise CaseError(f"{root / 'constant' / 'polyMesh'} has no mesh: run blockMesh"
                            + (" and decomposePar" if nprocs > 1 else ""))
    boundary = const / "polyMesh" / "boundary"
    if not boundary.is_file():
        boundary = roots[0] / "constant" / "polyMesh" / "boundary"
    patches = _patch_names(boundary)
    for key in ("inletPatch", "outletPatch"):
        name = cp.get(key)
        if name not in patches:
            raise CaseError(f"{cp_path}: entry '{key}' = {name!r} is not a patch of the mesh; patches are "
                            f"{[p for p in patches if not str(p).startswith('procBoundary')]} ({boundary})")

    start_from = cd.get("startFrom", "startTime")
    for root in roots:
        if start_from == "startTime":
            t = _number(cd_path, cd, "startTime")
            tdir = _time_dir(root, float(t))
            if tdir is None:
                raise CaseError(f"{cd_path}: entry 'startTime' = {t}: there is no time folder {t} in {root}")
        elif start_from in ("latestTime", "firstTime"):
            times = sorted((float(p.name), p) for p in root.iterdir() if p.is_dir() and _is_number(p.name))
            if not times:
                raise CaseError(f"{root} has no time folder to start from (startFrom {start_from})")
            tdir = times[-1][1] if start_from == "latestTime" else times[0][1]
        else:
            raise CaseError(f"{cd_path}: entry 'startFrom' = {start_from!r}; allowed: startTime, "
                            "latestTime, firstTime")
        for name in ("U", "p_rgh"):
            if not (tdir / name).is_file():
                raise CaseError(f"{tdir / name} is missing: the solver reads U and p_rgh from the start "
                                "time folder")


def _is_number(name: str) -> bool:
    try:
        float(name)
        return True
    except ValueError:
        return False
