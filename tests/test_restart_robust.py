"""A restart cannot be fooled: it takes only a complete pair of DEM restart and fluid time
folder, says which later times it skipped and why, continues the solver's logs, and ends bit
for bit where an uninterrupted run ends, also after a killed run and from an end time off the
write grid."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from test_coupler_run_case import _case, _restart_state  # noqa: E402

T_END = 2.0e-4  # 10 fluid steps of 2e-5 s, written every 2 steps


def _run(case, *args, check=True):
    res = subprocess.run([str(ROOT / "scripts/run_case.sh"), str(case), "--no-post", *args], capture_output=True,
                         text=True, timeout=300)
    if check:
        assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    return res


def _logs(case):
    """The solver's per-step logs as arrays (time column and values)."""
    pp = case / "postProcessing"
    return {n: np.loadtxt(pp / n, ndmin=2) for n in ("pressureDrop.dat", "continuityErrors.dat")}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    case = _case(tmp_path_factory.mktemp("ref") / "ref")
    _run(case, "--end-time", repr(T_END))
    return case


def _assert_same_end(case, reference):
    xa, va = _restart_state(reference, T_END)
    xb, vb = _restart_state(case, T_END)
    assert np.array_equal(xa, xb) and np.array_equal(va, vb)
    ref, got = _logs(reference), _logs(case)
    for name in ref:
        assert got[name].shape == ref[name].shape, name  # every step once: the whole history
        np.testing.assert_allclose(got[name][:, 0], ref[name][:, 0], rtol=1e-12, err_msg=name)
        assert np.array_equal(got[name][:, 1:], ref[name][:, 1:]), name


DAMAGE = {
    "phi-missing": (lambda d: (d / "phi").unlink(), "phi is missing"),
    "gradp_rgh-missing": (lambda d: (d / "gradp_rgh").unlink(), "gradp_rgh is missing"),
    "U-truncated": (lambda d: (d / "U").write_bytes((d / "U").read_bytes()[:1500]), "U does not parse"),
    "write-interrupted": (lambda d: (d / "uniform" / "demfoamComplete").unlink(), "is incomplete"),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_damaged_latest_fluid_folder_falls_back_to_the_last_complete_pair(tmp_path, reference, damage):
    case = _case(tmp_path / "c")
    _run(case)  # to 1.2e-4
    edit, why = DAMAGE[damage]
    edit(case / "0.00012")
    res = _run(case, "--restart", "--end-time", repr(T_END))
    assert f"cannot restart from t = 0.00012 s: {case / '0.00012'}" in res.stdout
    assert why in res.stdout
    assert "restarting from t = 8e-05 s" in res.stdout
    assert (case / "discarded" / "0.00012").is_dir()  # kept aside, not deleted
    _assert_same_end(case, reference)


def test_end_time_off_the_write_grid_is_saved_and_restartable(tmp_path, reference):
    case = _case(tmp_path / "c")
    _run(case, "--end-time", "1e-4")  # 5 steps; writes every 2
    assert (case / "dem" / "restart_0.0001.npz").is_file()
    assert (case / "0.0001" / "uniform" / "demfoamComplete").is_file()
    res = _run(case, "--restart", "--end-time", repr(T_END))
    assert "restarting from t = 0.0001 s" in res.stdout
    # particles are written on the solver's grid (every 2 steps from t = 0), also after it
    pvd = (case / "dem" / "particles.pvd").read_text()
    for t in ("0.00012", "0.00016", "0.0002"):
        assert (case / t).is_dir() and f'file="particles_{t}.vtp"' in pvd
    _assert_same_end(case, reference)


def test_a_killed_run_restarts_bit_for_bit(tmp_path, reference):
    case = _case(tmp_path / "c")
    p = subprocess.Popen([str(ROOT / "scripts/run_case.sh"), str(case), "--no-post", "--end-time", repr(T_END)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not (case / "dem" / "restart_8e-05.npz").exists() and p.poll() is None and time.monotonic() - t0 < 120:
        time.sleep(0.002)
    os.kill(p.pid, signal.SIGKILL)
    p.wait(10)
    res = _run(case, "--restart", "--end-time", repr(T_END))
    assert "restarting from t = " in res.stdout
    _assert_same_end(case, reference)
