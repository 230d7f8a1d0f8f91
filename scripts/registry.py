"""Discovery of verification cases and benchmarks.

Every module in ``dem/verification``, ``coupler/verification`` (and the ``benchmarks``
packages) may define a module-level dict ``CASES`` (or ``BENCHMARKS``) mapping a case
name to a callable ``fn(quick: bool = False) -> dict``.  A case returns
``{"passed": bool, "metrics": {...}, "reference": {...}, "tolerance": {...}}``; a
benchmark returns ``{"metrics": {...}}`` and may add any other key.  Names are global:
a duplicate name is an error, so two issues cannot silently shadow each other.
"""
from __future__ import annotations

import importlib
import pkgutil

PACKAGES = {"CASES": ("dem.verification", "coupler.verification"),
            "BENCHMARKS": ("dem.benchmarks", "coupler.benchmarks")}


def discover(kind: str) -> dict:
    found: dict = {}
    for pkg_name in PACKAGES[kind]:
        pkg = importlib.import_module(pkg_name)
        for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
            if info.name.startswith("_"):
                continue
            mod = importlib.import_module(f"{pkg_name}.{info.name}")
            for name, fn in getattr(mod, kind, {}).items():
                if name in found:
                    raise RuntimeError(f"duplicate {kind[:-1].lower()} name {name!r} in {mod.__name__}")
                found[name] = fn
    return found
