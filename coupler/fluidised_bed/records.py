"""What a fluidised-bed run records while it runs, as DEM callbacks (``every`` DEM steps).

- :class:`BedRecorder`: bed height and the cell void fraction (the run's own model) at a
  fixed sampling interval, for bed expansion and bubble statistics.
- :class:`ParticleSeries`: the particles as ``.vtp`` files plus one ``.pvd`` index, stamped
  with the fluid's time (the DEM clock less the settling time), so ParaView shows particles
  and gas at matching times.
Rows are written in persistent-id order so that two runs' files compare directly.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .analysis import bed_height


class BedRecorder:
    """Samples t [s] (fluid time), bed height [m] and eps (ncell,) every `every` DEM steps.

    mesh: coupler.mesh.CartesianMesh of the column; model: void-fraction model name;
    t0: DEM time at which the fluid clock starts [s].
    """

    def __init__(self, mesh, every: int, t0: float, model: str = "divided", eps_min: float = 0.1):
        if every < 1:
            raise ValueError(f"every must be >= 1 DEM step, got {every}")
        self.mesh, self.every, self.t0, self.model, self.eps_min = mesh, int(every), float(t0), model, eps_min
        self.times, self.heights, self.eps = [], [], []

    def sample(self, sim):
        from coupler import voidfraction

        x = np.asarray(sim.state.x)
        vf = voidfraction.compute(self.mesh, x, np.asarray(sim.state.radius), model=self.model,
                                  eps_min=self.eps_min)
        self.times.append(float(sim.stats.time) - self.t0)
        self.heights.append(bed_height(x[:, 2], floor=float(self.mesh.lo[2])))
        self.eps.append(np.array(vf.eps, dtype=float))

    def __call__(self, sim):
        self.sample(sim)

    def arrays(self):
        """(t (m,) [s], height (m,) [m], eps (m, ncell) [-])."""
        return (np.asarray(self.times), np.asarray(self.heights),
                np.asarray(self.eps).reshape(len(self.times), -1))


def write_vtp(path, x, arrays: dict) -> Path:
    """A binary VTK XML PolyData file of points (one vertex each) with point arrays."""
    import pyvista as pv

    poly = pv.PolyData(np.ascontiguousarray(x, dtype=float))
    for name, a in arrays.items():
        poly.point_data[name] = np.ascontiguousarray(a)
    path = Path(path)
    poly.save(path, binary=True)
    return path


def write_pvd(path, entries) -> Path:
    """A ParaView collection of (time [s], file name relative to the .pvd) entries."""
    rows = "\n".join(f'    <DataSet timestep="{t!r}" part="0" file="{f}"/>' for t, f in entries)
    path = Path(path)
    path.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                    f"{rows}\n  </Collection>\n</VTKFile>\n")
    return path


class ParticleSeries:
    """Writes the particles every `every` DEM steps into `directory` (``particles.pvd``)."""

    def __init__(self, directory, every: int, t0: float, prefix: str = "particles"):
        if every < 1:
            raise ValueError(f"every must be >= 1 DEM step, got {every}")
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.every, self.t0, self.prefix = int(every), float(t0), prefix
        self.entries = []

    def write(self, sim):
        s = sim.state
        order = np.argsort(np.asarray(s.pid), kind="stable")
        t = float(sim.stats.time) - self.t0
        name = f"{self.prefix}_{len(self.entries):05d}.vtp"
        write_vtp(self.directory / name, np.asarray(s.x)[order],
                  {"id": np.asarray(s.pid)[order], "radius": np.asarray(s.radius)[order],
                   "velocity": np.asarray(s.v)[order]})
        self.entries.append((round(t, 12), name))
        write_pvd(self.directory / f"{self.prefix}.pvd", self.entries)

    def __call__(self, sim):
        self.write(sim)
