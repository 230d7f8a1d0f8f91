"""Benchmarks of the coupled run (see scripts/registry.py)."""
