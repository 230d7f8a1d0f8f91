"""Benchmarks of the DEM engine (see scripts/registry.py)."""
