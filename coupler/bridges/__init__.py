"""Bridges between the particle side and the fluid solver (one interface, see base.py)."""
from .base import FLUID_FIELDS, PARTICLE_FIELDS, Bridge, BridgeError, BridgeFieldError, check_particle_fields
from .casecheck import CaseError
from .file import FileBridge
from .mpi import MPIBridge
from .stub import StubBridge

__all__ = ["Bridge", "BridgeError", "BridgeFieldError", "CaseError", "FileBridge", "MPIBridge", "StubBridge",
           "PARTICLE_FIELDS", "FLUID_FIELDS", "check_particle_fields"]
