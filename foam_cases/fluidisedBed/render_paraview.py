"""Render particles and gas of a fluidised-bed run at one matching time with ParaView.

Run with ParaView's Python (Debian: packages paraview, python3-paraview, xvfb)::

    xvfb-run -a pvpython render_paraview.py --case RUN/case.foam \
        --particles RUN/particles/particles.pvd --out RUN/post/paraview.png [--time T]

It opens the case's own fields with ParaView's OpenFOAM reader (``case.foam`` is an empty
file beside system/), the particle series with the PVD reader, picks the latest time both
hold (or --time), draws the void fraction (or p) on the y mid-plane and the particles as
point sprites of their own radius, and writes a PNG. Its last line is
``PARAVIEW_SUMMARY {json}`` with what it read: time, cell and particle counts, field range.
"""
import argparse
import json
import os
import sys

from paraview.simple import (GetActiveViewOrCreate, OpenFOAMReader, PVDReader, Render,
                             SaveScreenshot, Show, Slice, ColorBy)


def _times(source):
    """The time values of a reader as a list of floats ([0.0] for a source without time)."""
    values = source.TimestepValues
    try:
        times = [float(v) for v in values]
    except TypeError:
        times = [float(values)] if values is not None else []
    return times or [0.0]


def _matching_time(fluid_times, particle_times, wanted, tol):
    common = [t for t in particle_times if any(abs(t - f) <= tol for f in fluid_times)]
    if wanted is not None:
        if not any(abs(wanted - t) <= tol for t in common):
            raise SystemExit(f"--time {wanted}: not held by both the case {fluid_times} "
                             f"and the particles {particle_times}")
        return wanted
    if not common:
        raise SystemExit(f"the case times {fluid_times} and the particle times {particle_times} "
                         "have none in common")
    return max(common)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", required=True, help="the case.foam file of the run")
    ap.add_argument("--particles", required=True, help="the particles' .pvd series")
    ap.add_argument("--out", required=True, help="PNG to write")
    ap.add_argument("--time", type=float, default=None, help="time to show [s] (default: latest common)")
    ap.add_argument("--field", default=None, help="cell field to colour the slice (default eps, else p)")
    ap.add_argument("--size", type=int, nargs=2, default=(800, 1000), help="image width height [px]")
    args = ap.parse_args(argv)

    fluid = OpenFOAMReader(FileName=args.case)
    fluid.MeshRegions = ["internalMesh"]
    fluid.SkipZeroTime = 0
    fluid.UpdatePipelineInformation()
    fluid_times = _times(fluid)
    particles = PVDReader(FileName=args.particles)
    particles.UpdatePipelineInformation()
    particle_times = _times(particles)
    t = _matching_time(fluid_times, particle_times, args.time, tol=1e-9 + 1e-6 * max(fluid_times))

    fluid.UpdatePipeline(t)
    cell_arrays = list(fluid.CellData.keys())
    field = args.field or ("eps" if "eps" in cell_arrays else "p")
    if field not in cell_arrays:
        raise SystemExit(f"field {field!r} not in the case at t = {t}: it holds {cell_arrays}")
    bounds = fluid.GetDataInformation().GetBounds()
    n_cells = fluid.GetDataInformation().GetNumberOfCells()
    field_range = fluid.CellData[field].GetRange()
    particles.UpdatePipeline(t)
    n_particles = particles.GetDataInformation().GetNumberOfPoints()
    point_arrays = list(particles.PointData.keys())

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = list(args.size)
    view.ViewTime = t
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    centre = [0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]), 0.5 * (bounds[4] + bounds[5])]
    cut = Slice(Input=fluid)
    cut.SliceType = "Plane"
    cut.SliceType.Origin = centre
    cut.SliceType.Normal = [0.0, 1.0, 0.0]
    cut_display = Show(cut, view)
    ColorBy(cut_display, ("CELLS", field))
    cut_display.RescaleTransferFunctionToDataRange(True, False)
    cut_display.SetScalarBarVisibility(view, True)

    pdisp = Show(particles, view)
    pdisp.SetRepresentationType("Point Gaussian")
    if "radius" in point_arrays:
        pdisp.ScaleByArray = 1
        pdisp.SetScaleArray = ["POINTS", "radius"]
        pdisp.UseScaleFunction = 0
        pdisp.GaussianRadius = 1.0
    else:
        pdisp.GaussianRadius = 25e-6
    ColorBy(pdisp, None)
    pdisp.AmbientColor = pdisp.DiffuseColor = [0.8, 0.3, 0.2]
    # only the particles in front of the mid-plane, so the slice shows behind them
    view.CameraPosition = [centre[0], bounds[2] - 4.0 * (bounds[5] - bounds[4]), centre[2]]
    view.CameraFocalPoint = centre
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()
    Render(view)
    SaveScreenshot(args.out, view, ImageResolution=list(args.size))
    summary = {"time": t, "fluid_times": fluid_times, "particle_times": particle_times,
               "n_cells": int(n_cells), "n_particles": int(n_particles), "field": field,
               "field_range": [float(field_range[0]), float(field_range[1])],
               "cell_arrays": cell_arrays, "point_arrays": point_arrays, "bounds": list(bounds),
               "png": args.out}
    print("PARAVIEW_SUMMARY " + json.dumps(summary))
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # leave without tearing the GL context down: under xvfb-run that teardown can abort with
    # GLXBadContext after the picture is already written
    os._exit(code)
