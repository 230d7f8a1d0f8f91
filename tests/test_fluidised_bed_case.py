"""The fluidised-bed case meshes with Debian's blockMesh as the Python side assumes, and its
outputs open in Debian's ParaView (pvpython under xvfb-run) at matching times."""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from coupler.fluidised_bed import case as fbcase
from coupler.fluidised_bed.schedule import Schedule, write_inlet_table

LENGTHS, CELLS = (6e-4, 6e-4, 2e-3), (3, 3, 10)
needs_foam = pytest.mark.skipif(shutil.which("blockMesh") is None,
                                reason="OpenFOAM not on PATH (source scripts/foam_env.sh)")


def _paraview_or_skip():
    have = shutil.which("pvpython") and shutil.which("xvfb-run")
    if not have:
        if os.environ.get("DEMFOAM_WITH_PARAVIEW") == "1":
            pytest.fail("DEMFOAM_WITH_PARAVIEW=1 but pvpython/xvfb-run are missing: "
                        "apt-get install paraview python3-paraview xvfb")
        pytest.skip("ParaView not installed (scripts/test.sh installs it)")


@pytest.fixture(scope="module")
def meshed(tmp_path_factory):
    if shutil.which("blockMesh") is None:
        pytest.skip("OpenFOAM not on PATH")
    run = fbcase.prepare_case(tmp_path_factory.mktemp("fb") / "run", LENGTHS, CELLS)
    fbcase.run_blockmesh(run)
    return run


@needs_foam
def test_cell_centres_are_openfoam_order(meshed):
    foamlib = pytest.importorskip("foamlib")
    proc = subprocess.run(["postProcess", "-case", str(meshed), "-func", "writeCellCentres",
                           "-time", "0"], capture_output=True, text=True, env=fbcase.foam_environment(),
                          timeout=120)
    assert proc.returncode == 0, proc.stdout[-2000:]
    centres = np.asarray(foamlib.FoamFieldFile(meshed / "0" / "C").internal_field)
    for name in ("C", "Cx", "Cy", "Cz"):
        (meshed / "0" / name).unlink()
    ours = fbcase.cell_geometry(LENGTHS, CELLS)["centres"]
    assert centres.shape == (90, 3)
    np.testing.assert_allclose(centres, ours, rtol=0, atol=1e-15)


@needs_foam
def test_inlet_table_reads_back_through_foam_dictionary(meshed, tmp_path):
    s = Schedule([0.5, 2.0], [1.0], u_ref=2.5e-3, hold_fixed=0.01, hold_fluid=0.02, ramp=0.001)
    shutil.copytree(meshed / "0", tmp_path / "0")
    write_inlet_table(tmp_path, s)
    proc = subprocess.run(["foamDictionary", str(tmp_path / "0" / "U"), "-entry",
                           "boundaryField.inlet.uniformValue"], capture_output=True, text=True,
                          env=fbcase.foam_environment(), timeout=60)
    assert proc.returncode == 0, proc.stderr
    numbers = [float(v) for v in proc.stdout.replace("(", " ").replace(")", " ").replace(";", " ").split()[2:]]
    rows = np.array(numbers).reshape(-1, 4)           # (t, Ux, Uy, Uz)
    times, values = s.table()
    np.testing.assert_allclose(rows[:-1, 0], times, rtol=1e-9)
    np.testing.assert_allclose(rows[:-1, 3], values, rtol=1e-9)


def _write_particle_series(directory, frames):
    pv = pytest.importorskip("pyvista")
    directory.mkdir(parents=True, exist_ok=True)
    entries = []
    for k, (t, x) in enumerate(frames):
        poly = pv.PolyData(x)
        poly["radius"] = np.full(len(x), 25e-6)
        name = f"particles_{k:06d}.vtp"
        poly.save(directory / name)
        entries.append(f'    <DataSet timestep="{t!r}" part="0" file="{name}"/>')
    pvd = directory / "particles.pvd"
    pvd.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                   + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd


@needs_foam
def test_paraview_opens_particles_and_fields_at_a_matching_time(meshed):
    _paraview_or_skip()
    z = fbcase.cell_geometry(LENGTHS, CELLS)["centres"][:, 2]
    eps_late = 0.4 + 0.5 * z / LENGTHS[2]               # 0.425 .. 0.875
    fbcase.write_scalar_field(meshed, "0.005", "eps", np.full(z.size, 0.97))
    fbcase.write_scalar_field(meshed, "0.01", "eps", eps_late)
    rng = np.random.default_rng(0)
    frames = [(0.005, rng.uniform(0, 1, (50, 3)) * [6e-4, 6e-4, 1e-3]),
              (0.01, rng.uniform(0, 1, (70, 3)) * [6e-4, 6e-4, 1e-3]),
              (0.02, rng.uniform(0, 1, (90, 3)) * [6e-4, 6e-4, 1e-3])]   # no fluid at 0.02
    pvd = _write_particle_series(meshed / "particles", frames)
    png = meshed / "paraview.png"
    from coupler.fluidised_bed.run import run_xvfb

    proc = run_xvfb(["xvfb-run", "-a", "pvpython", str(meshed / "render_paraview.py"),
                     "--case", str(meshed / "case.foam"), "--particles", str(pvd),
                     "--out", str(png), "--size", "400", "500"], timeout=240, cwd=meshed)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("PARAVIEW_SUMMARY ")][-1]
    summary = json.loads(line.split(" ", 1)[1])
    assert summary["time"] == pytest.approx(0.01, abs=1e-12)   # latest time both hold
    assert summary["n_cells"] == 90
    assert summary["n_particles"] == 70
    assert summary["field"] == "eps"
    np.testing.assert_allclose(summary["field_range"], [eps_late.min(), eps_late.max()], rtol=1e-6)
    import matplotlib.image as mpimg
    img = mpimg.imread(png)
    assert img.shape[:2] == (500, 400)
    # something was drawn: a good share of the pixels are not the white background
    assert np.mean(img[..., :3].min(axis=2) < 0.9) > 0.05
