"""demfoam's DEM engine: Hertz-Mindlin-Deresiewicz contact mechanics on Numba kernels.

Public API (docs/dem-api.md): Material, Simulation, PlaneWall, VTKWriter, load_scene,
save_scene, insertion.
"""
from dem import insertion
from dem.contact.probe import ContactProbe
from dem.io.vtk import VTKWriter
from dem.materials import Material
from dem.scene import load_scene, save_scene
from dem.simulation import Simulation, Stats
from dem.walls import PlaneWall, box_walls

__all__ = ["Material", "Simulation", "Stats", "PlaneWall", "box_walls", "VTKWriter",
           "load_scene", "save_scene", "insertion", "ContactProbe"]
