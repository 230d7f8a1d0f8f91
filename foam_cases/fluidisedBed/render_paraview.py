"""Render particles and gas of a fluidised-bed run at one matching time with ParaView.

Run with ParaView's Python (Debian: packages paraview, python3-paraview, xvfb, fonts-dejavu-core)::

    xvfb-run -a pvpython render_paraview.py --case RUN/case.foam \
        --particles RUN/particles/particles.pvd --out RUN/post/paraview.png \
        [--time T | --before T] [--u-mf U_MF]

It opens the case's own fields with ParaView's OpenFOAM reader (``case.foam`` is an empty
file beside system/) and the particle series with the PVD reader, picks a time both hold
(the latest, the latest not after --before, or --time) and draws panels side by side, framed
on the bed (the empty freeboard above it is cut off), lengths in mm:

1. the particles seen from the front, spheres of their own radius coloured by their speed
   |v| (by their height when the files carry no velocity); the time, the inlet's superficial
   velocity (also in U_mf with --u-mf) and the particle count in its corner;
2. the gas volume fraction eps (or --field) on the y mid-plane;
3. the vertical (interstitial) gas velocity U_z on the same plane, when the case holds U.

Each panel has its own titled colour bar with numbers. What was read and drawn (time, cell
and particle counts, field ranges, inlet velocity) goes to a JSON file beside the PNG
(``--summary``, default the PNG's name with ``.json``), written atomically: pvpython's stdout
is block-buffered when it is not a terminal, and the exit below drops that buffer.
"""
import argparse
import json
import os
import sys

import numpy as np
from paraview import servermanager, simple
from paraview.simple import (AssignViewToLayout, Calculator, Clip, ColorBy, CreateLayout, CreateView,
                             GetColorTransferFunction, GetScalarBar, LoadPalette, OpenFOAMReader, Outline,
                             PVDReader, Render, SaveScreenshot, Show, Slice, Text, Transform)
from vtk.numpy_interface import dataset_adapter as dsa

MM = 1e3          # the picture's lengths are in mm
BLACK = [0.0, 0.0, 0.0]
# Debian's VTK draws its built-in "Arial" without square brackets or Greek letters:
# fonts-dejavu-core (scripts/setup.sh installs it with ParaView) has both
FONT_DIRS = ("/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/dejavu", "/usr/share/fonts/TTF")


def _font_files():
    for d in FONT_DIRS:
        regular, bold = os.path.join(d, "DejaVuSans.ttf"), os.path.join(d, "DejaVuSans-Bold.ttf")
        if os.path.exists(regular):
            return regular, bold if os.path.exists(bold) else regular
    return None, None


FONT, FONT_BOLD = _font_files()
EPS = "\u03b5" if FONT else "eps"


def _font(obj, prefix="", bold=False):
    """Use the DejaVu font (if installed) for the text property `prefix` of obj."""
    if FONT:
        setattr(obj, prefix + "FontFamily", "File")
        setattr(obj, prefix + "FontFile", FONT_BOLD if bold else FONT)


def _times(source):
    """The time values of a reader as a list of floats ([0.0] for a source without time)."""
    values = source.TimestepValues
    try:
        times = [float(v) for v in values]
    except TypeError:
        times = [float(values)] if values is not None else []
    return times or [0.0]


def _matching_time(fluid_times, particle_times, wanted, before, tol):
    common = [t for t in particle_times if any(abs(t - f) <= tol for f in fluid_times)]
    if wanted is not None:
        if not any(abs(wanted - t) <= tol for t in common):
            raise SystemExit(f"--time {wanted}: not held by both the case {fluid_times} "
                             f"and the particles {particle_times}")
        return wanted
    if before is not None:
        common = [t for t in common if t <= before + tol] or common[:1]
    if not common:
        raise SystemExit(f"the case times {fluid_times} and the particle times {particle_times} "
                         "have none in common")
    return max(common)


def _write_json_atomic(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _blocks(arr):
    if isinstance(arr, dsa.VTKCompositeDataArray):
        parts = [np.asarray(a) for a in arr.Arrays if not isinstance(a, dsa.VTKNoneArray)]
        return np.concatenate(parts) if parts else None
    return np.asarray(arr)


def _array(source, assoc, name, t):
    """One array of a (possibly multiblock) source at time t as a numpy array, None if absent."""
    source.UpdatePipeline(t)      # Fetch updates at the pipeline's last time, not the view's
    data = dsa.WrapDataObject(servermanager.Fetch(source))
    group = data.CellData if assoc == "CELLS" else data.PointData
    return _blocks(group[name]) if name in group.keys() else None


def _points(source, t):
    """The points of a (possibly multiblock) source at time t [its units], shape (n, 3)."""
    source.UpdatePipeline(t)
    return _blocks(dsa.WrapDataObject(servermanager.Fetch(source)).Points)


def _inlet_velocity(case, t):
    """Mean vertical gas velocity on the inlet patch at time t [m/s] (the superficial
    velocity: eps = 1 there), None when the case holds no U there."""
    inlet = OpenFOAMReader(FileName=case)
    inlet.MeshRegions = ["patch/inlet"]
    inlet.SkipZeroTime = 0
    inlet.UpdatePipelineInformation()
    if "U" not in inlet.CellArrays.Available:
        return None
    inlet.CellArrays = ["U"]
    inlet.UpdatePipeline(t)
    u = _array(inlet, "CELLS", "U", t)
    return None if u is None or len(u) == 0 else float(np.mean(u[:, 2]))


def _ticks(lo, hi, most):
    """Round tick values covering [lo, hi], at most `most` + 1 of them, ends included."""
    span = hi - lo
    step = 10.0 ** np.floor(np.log10(span / most))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        if span / (m * step) <= most:
            step *= m
            break
    # the bounds come as float32: 0.39999998 is 0.4
    ticks = np.arange(np.ceil(lo / step - 1e-5), np.floor(hi / step + 1e-5) + 1) * step
    return [round(float(v), 6) + 0.0 for v in ticks]


def _range(values):
    """[min, max] of values, widened when they are all equal (a colour map needs a span)."""
    lo, hi = float(np.min(values)), float(np.max(values))
    return [lo, hi] if hi > lo else [lo - 0.5 * (abs(lo) or 1.0), hi + 0.5 * (abs(hi) or 1.0)]


def _in_mm(src):
    tr = Transform(Input=src)
    tr.Transform = "Transform"
    tr.Transform.Scale = [MM, MM, MM]
    return tr


class Panels:
    """n render views in one layout, each framing the same box [x0, x1, z0, z1] [mm] of the
    x-z plane with margins [px] for the axes, a title and a colour bar.

    upright: side by side, z up, seen from the front (-y), colour bars below. Lying (for a
    slender column, which upright would leave a thin line in a wide frame): stacked, z to the
    right (the gas flows left to right), seen from the back (+y) so that x still points up,
    colour bars on the right."""

    def __init__(self, n, upright, panel_size, box, y_range, t):
        self.n, self.upright, self.box, self.y_range = n, upright, box, y_range
        self.panel_w, self.panel_h = panel_size
        self.width = self.panel_w * (n if upright else 1)
        self.height = self.panel_h * (1 if upright else n)
        self.font = 22 if min(self.panel_w, 2 * self.panel_h) >= 400 else 16
        self.layout = CreateLayout("bed")
        # the layout at the image's own size: a screenshot at another size is drawn in tiles,
        # and the axes' labels went missing from some of them
        self.layout.SetSize(self.width, self.height)
        self.views = []
        cells = [0]
        for k in range(n - 1):    # split the last cell: 1/(n - k) of it first, the rest after
            c = cells.pop()
            (self.layout.SplitHorizontal if upright else self.layout.SplitVertical)(c, 1.0 / (n - k))
            cells += [2 * c + 1, 2 * c + 2]
        for c in cells:
            v = CreateView("RenderView")
            v.OrientationAxesVisibility = 0
            v.ViewTime = t          # before anything is shown: other times may lack arrays
            AssignViewToLayout(view=v, layout=self.layout, hint=c)
            v.ViewSize = [self.panel_w, self.panel_h]
            self.views.append(v)

    @staticmethod
    def margins(upright, font=22):
        """(left, right, top, bottom) [px] around the box: axis labels, titles, colour bars."""
        if upright:
            return 110, 40, 5 * font, 190
        return 95, 190, 2 * font + 8, 80

    def frame(self, view):
        """Parallel view of the box inside the panel's margins."""
        x0, x1, z0, z1 = self.box
        left, right, top, bottom = self.margins(self.upright, self.font)
        w, h = self.panel_w, self.panel_h
        along, across = (h - top - bottom, w - left - right) if self.upright else (w - left - right, h - top - bottom)
        per_px = max((z1 - z0) / along, (x1 - x0) / across)
        # the box's centre sits off the view's centre by half the margins' difference
        dz = 0.5 * ((bottom - top) if self.upright else (left - right)) * per_px
        dx = 0.5 * ((left - right) if self.upright else (bottom - top)) * per_px
        zc, xc = 0.5 * (z0 + z1) - dz, 0.5 * (x0 + x1) - dx
        view.CameraParallelProjection = 1
        view.CameraFocalPoint = [xc, 0.5 * sum(self.y_range), zc]
        back = 10.0 * (z1 - z0)
        if self.upright:
            view.CameraPosition = [xc, self.y_range[0] - back, zc]
            view.CameraViewUp = [0.0, 0.0, 1.0]
        else:
            view.CameraPosition = [xc, self.y_range[1] + back, zc]
            view.CameraViewUp = [1.0, 0.0, 0.0]
        view.CameraParallelScale = 0.5 * h * per_px

    def axes(self, view, outline_of=None):
        """x and z axes in mm on the box's far face, labelled on its min-x and min-z edges;
        with the outline of `outline_of` drawn too: a view holding only the mid-plane slice
        otherwise clips its depth range to that plane, and the far face (labels included)
        falls outside it."""
        if outline_of is not None:
            Show(Outline(Input=outline_of), view).AmbientColor = [0.3, 0.3, 0.3]
        grid = view.AxesGrid
        grid.Visibility = 1
        grid.UseCustomBounds = 1
        x0, x1, z0, z1 = self.box
        grid.CustomBounds = [x0, x1, self.y_range[0], self.y_range[1], z0, z1]
        grid.FacesToRender = 0x10 if self.upright else 0x02   # max-y or min-y: behind the data
        grid.AxesToLabel = 0x01 | 0x04
        grid.XTitle, grid.YTitle = "x [mm]", ""
        # upright, the title sits level with a tick label: the spaces keep it clear of it
        grid.ZTitle = "z [mm]    " if self.upright else "height z [mm]   (gas flows left to right)"
        grid.ShowGrid = 0
        grid.ShowEdges = 1
        grid.ShowTicks = 1
        grid.GridColor = [0.3, 0.3, 0.3]
        for a in "XZ":
            setattr(grid, f"{a}TitleColor", BLACK)
            setattr(grid, f"{a}LabelColor", BLACK)
            setattr(grid, f"{a}TitleFontSize", self.font - 4)
            setattr(grid, f"{a}LabelFontSize", self.font - 6)
            _font(grid, f"{a}Title")
            _font(grid, f"{a}Label")
        # few round ticks: VTK's own are every 0.2 mm over several mm, and across a narrow
        # column the middle label runs into the axis title
        grid.XAxisUseCustomLabels = grid.ZAxisUseCustomLabels = 1
        narrow = not self.upright or (x1 - x0) < 0.5 * (z1 - z0)
        grid.XAxisLabels = [round(x0, 3) + 0.0, round(x1, 3) + 0.0] if narrow else _ticks(x0, x1, 5)
        grid.ZAxisLabels = _ticks(z0, z1, 12 if not self.upright else 8)
        grid.XAxisNotation = grid.ZAxisNotation = "Fixed"
        grid.XAxisPrecision = grid.ZAxisPrecision = 1

    def colour(self, display, view, assoc, name, preset, value_range, title):
        """Colour display by array `name` over value_range, with a titled colour bar."""
        ColorBy(display, (assoc, name))
        if assoc == "CELLS":      # flat: the colour on a slice is the value, not shading
            display.Ambient, display.Diffuse = 1.0, 0.0
        lut = GetColorTransferFunction(name)
        lut.ApplyPreset(preset, True)
        lut.AutomaticRescaleRangeMode = "Never"
        lut.RescaleTransferFunction(float(value_range[0]), float(value_range[1]))
        bar = GetScalarBar(lut, view)
        bar.Title, bar.ComponentTitle = title, ""
        bar.WindowLocation = "Any Location"
        left, right, top, bottom = self.margins(self.upright, self.font)
        if self.upright:
            bar.Orientation = "Horizontal"
            bar.Position = [0.1, 12.0 / self.panel_h]
            bar.ScalarBarLength = 0.8
        else:
            bar.Orientation = "Vertical"
            bar.HorizontalTitle = 0
            bar.Position = [1.0 - (right - 20.0) / self.panel_w, bottom / self.panel_h]
            bar.ScalarBarLength = 1.0 - (top + bottom) / self.panel_h
        bar.ScalarBarThickness = 18
        bar.TitleColor = bar.LabelColor = BLACK
        bar.TitleFontSize, bar.LabelFontSize = self.font - 3, self.font - 6
        bar.TitleBold = 1
        _font(bar, "Title", bold=True)
        _font(bar, "Label")
        bar.DrawTickLabels = 1
        bar.AddRangeLabels = 1
        bar.AutomaticLabelFormat = 0
        bar.LabelFormat = bar.RangeLabelFormat = "%.3g"
        bar.Visibility = 1

    def label(self, view, text, bold=False, size=None):
        """Text in the panel's top margin, at its upper left corner."""
        disp = Show(Text(Text=text), view)
        disp.WindowLocation = "Upper Left Corner"
        disp.Justification = "Left"
        disp.FontSize = size or self.font
        disp.Color = BLACK
        disp.Bold = int(bold)
        _font(disp, bold=bold)

    def save(self, path, t):
        for v in self.views:
            v.ViewTime = t
            self.frame(v)
            Render(v)
        SaveScreenshot(path, self.layout, SaveAllViews=1, ImageResolution=[self.width, self.height],
                       SeparatorWidth=2, SeparatorColor=[0.75, 0.75, 0.75])


def layout_for(box, n, size=None):
    """(upright, (panel width, panel height) [px]) for n panels of the box [mm]: upright
    unless the box is more than 3.5 times as tall as wide; --size (total) wins when given."""
    x0, x1, z0, z1 = box
    aspect = (x1 - x0) / (z1 - z0)
    upright = aspect >= 1.0 / 3.5
    left, right, top, bottom = Panels.margins(upright)
    if size is not None:
        w, h = size
        return upright, ((w // n, h) if upright else (w, h // n))
    if upright:
        h = 1000
        return upright, (int(min(900, max(400, (h - top - bottom) * aspect + left + right))), h)
    w = 1800
    return upright, (w, int(min(600, max(220, (w - left - right) * aspect + top + bottom))))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", required=True, help="the case.foam file of the run")
    ap.add_argument("--particles", required=True, help="the particles' .pvd series")
    ap.add_argument("--out", required=True, help="PNG to write")
    ap.add_argument("--summary", default=None, help="JSON of what was read (default: the PNG's name, .json)")
    when = ap.add_mutually_exclusive_group()
    when.add_argument("--time", type=float, default=None, help="time to show [s] (default: latest common)")
    when.add_argument("--before", type=float, default=None, help="show the latest common time <= this [s]")
    ap.add_argument("--field", default=None, help="cell field of the middle panel (default eps, else p)")
    ap.add_argument("--u-mf", type=float, default=None, dest="u_mf",
                    help="minimum fluidisation velocity [m/s]: the label gives U in U_mf")
    ap.add_argument("--size", type=int, nargs=2, default=None,
                    help="image width height [px] (default: height 1000, width from the bed's shape)")
    args = ap.parse_args(argv)
    summary_path = args.summary or os.path.splitext(args.out)[0] + ".json"
    if os.path.exists(summary_path):
        os.remove(summary_path)   # a failed render must not leave the last one's summary

    LoadPalette("WhiteBackground")
    simple._DisableFirstRenderCameraReset()   # the cameras are placed by Panels.frame
    fluid = OpenFOAMReader(FileName=args.case)
    fluid.MeshRegions = ["internalMesh"]
    fluid.SkipZeroTime = 0
    fluid.UpdatePipelineInformation()
    fluid_times = _times(fluid)
    particles = PVDReader(FileName=args.particles)
    particles.UpdatePipelineInformation()
    particle_times = _times(particles)
    t = _matching_time(fluid_times, particle_times, args.time, args.before,
                       tol=1e-9 + 1e-6 * max(fluid_times))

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
    u_inlet = _inlet_velocity(args.case, t)

    # derived arrays before the transform to mm, which would scale vectors such as velocity
    by_speed = "velocity" in point_arrays
    pcalc = Calculator(Input=particles)
    pcalc.ResultArrayName = "colour"
    pcalc.Function = f"mag(velocity)*{MM}" if by_speed else f"coordsZ*{MM}"
    rcalc = Calculator(Input=pcalc)
    rcalc.ResultArrayName = "r_mm"
    rcalc.Function = f"radius*{MM}" if "radius" in point_arrays else "0.025"
    parts_mm = _in_mm(rcalc)
    has_u = "U" in cell_arrays
    fluid_src = fluid
    if has_u:
        fluid_src = Calculator(Input=fluid)
        fluid_src.AttributeType = "Cell Data"
        fluid_src.ResultArrayName = "Uz_mm_s"
        fluid_src.Function = f"U_Z*{MM}"
    fluid_mm = _in_mm(fluid_src)
    colour = _array(parts_mm, "POINTS", "colour", t) if n_particles else None
    r_mm = _array(parts_mm, "POINTS", "r_mm", t) if n_particles else None
    x0, x1, y0, y1, z0, z1 = (b * MM for b in bounds)
    # frame the bed: from the inlet to a little above its highest particle
    z_top = z1
    if n_particles:
        top = float(np.max(_points(parts_mm, t)[:, 2] + r_mm))
        z_top = min(z1, top + max(0.15 * (top - z0), 4.0 * float(np.max(r_mm))))
    box = [x0, x1, z0, z_top]

    n_panels = 3 if has_u else 2
    upright, panel_size = layout_for(box, n_panels, args.size)
    panels = Panels(n_panels, upright, panel_size, box, (y0, y1), t)
    views = panels.views

    # --- panel 1: the particles
    vp = views[0]
    pdisp = Show(parts_mm, vp)
    pdisp.SetRepresentationType("Point Gaussian")
    pdisp.ShaderPreset = "Sphere"
    pdisp.ScaleByArray = 1
    pdisp.SetScaleArray = ["POINTS", "r_mm"]
    pdisp.UseScaleFunction = 0
    pdisp.GaussianRadius = 1.0
    colour_range = None
    if colour is not None and len(colour):
        # speeds: the top 1 % would otherwise squeeze the rest into the dark end
        colour_range = [0.0, float(np.percentile(colour, 99.0))] if by_speed else [z0, float(np.max(colour))]
        if colour_range[1] <= colour_range[0]:
            colour_range[1] = colour_range[0] + 1.0
        panels.colour(pdisp, vp, "POINTS", "colour", "Plasma (matplotlib)" if by_speed else "Viridis (matplotlib)",
                      colour_range, "speed [mm/s]" if by_speed else "height z [mm]")
    head = [f"t = {t:.4g} s"]
    if u_inlet is not None:
        head.append(f"U = {u_inlet / args.u_mf:.3g} U_mf ({u_inlet * MM:.3g} mm/s)" if args.u_mf
                    else f"U = {u_inlet * MM:.3g} mm/s")
    side = "front" if panels.upright else "back"
    head.append(f"{int(n_particles)} particles, {side} view,")
    head[-1] += ("\n" if panels.upright else " ") + f"coloured by {'speed' if by_speed else 'height'}"
    panels.label(vp, ("\n" if panels.upright else "     ").join(head), bold=True)
    panels.axes(vp)

    # --- panels 2 and 3: the gas on the y mid-plane, up to the frame's top,
    # just off the plane so an even number of cells across does not put it on cell faces
    fluid_box = Clip(Input=fluid_mm)
    fluid_box.ClipType = "Plane"
    fluid_box.ClipType.Origin = [0.5 * (x0 + x1), 0.5 * (y0 + y1), z_top]
    fluid_box.ClipType.Normal = [0.0, 0.0, 1.0]
    fluid_box.Invert = 1
    fluid_box.Crinkleclip = 0
    cut = Slice(Input=fluid_box)
    cut.SliceType = "Plane"
    cut.SliceType.Origin = [0.5 * (x0 + x1), 0.5 * (y0 + y1) + 1e-3 * (y1 - y0), 0.5 * (z0 + z1)]
    cut.SliceType.Normal = [0.0, 1.0, 0.0]
    where = f"mid-plane y = {0.5 * (y0 + y1):.3g} mm"
    names = {"eps": (f"gas volume fraction {EPS}", f"{EPS} [-]"), "p": ("pressure p", "p [Pa]")}
    name, bar_title = names.get(field, (field, field))
    # colour ranges from what the slice shows (the frame's part of the mid-plane)
    slice_range = _range(_array(cut, "CELLS", field, t))
    vf = views[1]
    panels.colour(Show(cut, vf), vf, "CELLS", field, "Viridis (matplotlib)", slice_range, bar_title)
    sep = "\n" if panels.upright else ", "
    panels.label(vf, f"{name}{sep}{where}")
    panels.axes(vf, outline_of=fluid_box)
    u_range = None
    if has_u:
        u_range = _range(_array(cut, "CELLS", "Uz_mm_s", t))
        vu = views[2]
        panels.colour(Show(cut, vu), vu, "CELLS", "Uz_mm_s", "Turbo", u_range, "U_z [mm/s]")
        panels.label(vu, f"vertical gas velocity U_z (interstitial){sep}{where}")
        panels.axes(vu, outline_of=fluid_box)

    panels.save(args.out, t)
    summary = {"time": t, "fluid_times": fluid_times, "particle_times": particle_times,
               "n_cells": int(n_cells), "n_particles": int(n_particles), "field": field,
               "field_range": [float(field_range[0]), float(field_range[1])],
               "cell_arrays": cell_arrays, "point_arrays": point_arrays, "bounds": list(bounds),
               "inlet_velocity": u_inlet, "u_mf": args.u_mf,
               "u_over_u_mf": (u_inlet / args.u_mf) if (u_inlet is not None and args.u_mf) else None,
               "particle_colour": "speed_mm_s" if by_speed else "height_mm",
               "particle_colour_range": ([float(np.min(colour)), float(np.max(colour))]
                                         if colour is not None and len(colour) else None),
               "particle_colour_bar": colour_range, "slice_range": slice_range, "Uz_range_mm_s": u_range, "frame_mm": box,
               "panels": n_panels, "upright": panels.upright, "image_size": [panels.width, panels.height], "font": FONT, "png": args.out}
    _write_json_atomic(summary_path, summary)
    print(f"render_paraview: wrote {args.out} and {summary_path}")
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # leave without tearing the GL context down: under xvfb-run that teardown can abort with
    # GLXBadContext after the picture is already written
    os._exit(code)
