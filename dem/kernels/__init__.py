"""Numba kernels over arrays only (no objects): neighbours, integration."""
