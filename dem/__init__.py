"""demfoam's DEM engine: Hertz-Mindlin-Deresiewicz contact mechanics on Numba kernels.

Public API (docs/dem-api.md): Material, Simulation, PlaneWall, VTKWriter, load_scene,
save_scene, load_restart, insertion.
"""
import os as _os

# numba's TBB threading layer can spin for minutes in its shutdown after a run has finished
# (tbb finalize -> sched_yield, seen with Debian's libtbb12 2021.8); OpenMP and numba's own
# workqueue exit at once and give the same numbers. Set before any parallel kernel runs; an
# explicit NUMBA_THREADING_LAYER(_PRIORITY) of the user wins.
if not ({"NUMBA_THREADING_LAYER", "NUMBA_THREADING_LAYER_PRIORITY"} & set(_os.environ)):
    import numba as _numba

    _os.environ["NUMBA_THREADING_LAYER_PRIORITY"] = "omp workqueue tbb"  # for child processes
    _numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]

from dem.memory import fix_mmap_threshold as _fix_mmap_threshold

_fix_mmap_threshold()           # freed neighbour tables go back to the system (dem/memory.py)

from dem import insertion
from dem.contact.probe import ContactProbe
from dem.io.restart import load_restart
from dem.io.vtk import VTKWriter
from dem.materials import Material
from dem.scene import load_scene, save_scene
from dem.simulation import Simulation, Stats
from dem.walls import PlaneWall, box_walls

__all__ = ["Material", "Simulation", "Stats", "PlaneWall", "box_walls", "VTKWriter",
           "load_scene", "save_scene", "load_restart", "insertion", "ContactProbe"]
