"""Verification cases of the coupler and solver (see scripts/registry.py)."""
