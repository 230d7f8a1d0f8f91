"""Processes end: a coupled run exits right after its summary, a solver start-up failure is
reported (never a hang), no solver outlives its Python side, one run per case, and every
message carries its run's id."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import uniform_bed_fields

from coupler.bridges import BridgeError, FileBridge, MPIBridge
from coupler.foamcase import set_entry
from coupler.bridges.lock import LOCK_NAME, pid_alive, process_start

ROOT = Path(__file__).resolve().parents[1]
# what a user's shell has: no PYTHONUNBUFFERED, no OpenFOAM or MPI variables
PLAIN_ENV = {"HOME": os.environ.get("HOME", "/root"),
             "PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"}

DRIVER = """
import sys, time
import numpy as np
from coupler.bridges import FileBridge, MPIBridge
br = (FileBridge if sys.argv[2] == "file" else MPIBridge)(sys.argv[1], timeout=60)
br.start()
n = br.n_cells
br.exchange(0, {"eps": np.full(n, 0.404), "Ksl": np.full(n, 1e5), "Us": np.zeros((n, 3)),
                "f": np.zeros((n, 3))})
print(" ".join(str(p) for p in br._pids), flush=True)
time.sleep(300)
"""




def _solvers_of(case: Path) -> list[int]:
    """Live demfoamSolver processes whose command line names ``case``."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if cmd and cmd[0].endswith(b"demfoamSolver") and str(case).encode() in cmd and pid_alive(int(d.name)):
                out.append(int(d.name))
    return out


def _tiny_coupled_case(path: Path) -> Path:
    sys.path.insert(0, str(ROOT / "tests"))
    from test_coupler_run_case import _case

    return _case(path)


# -- a coupled run ends with its summary ---------------------------------------------------------
@pytest.mark.parametrize("bridge", ["file", "mpi"])
def test_coupled_run_exits_within_10_s_of_its_summary(tmp_path, bridge):
    case = _tiny_coupled_case(tmp_path / "c")
    p = subprocess.Popen([str(ROOT / "scripts/run_case.sh"), str(case), "--bridge", bridge, "--no-post"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=PLAIN_ENV)
    t_summary, summary = None, None
    for line in p.stdout:
        if line.startswith("{"):
            t_summary, summary = time.monotonic(), json.loads(line)
    try:
        rc = p.wait(60)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    t_exit = time.monotonic()
    assert rc == 0, p.stderr.read()[-3000:]
    assert summary["bridge"] == bridge and summary["coupling_steps"] == 6
    assert t_exit - t_summary < 10.0
    assert _solvers_of(case) == []
    assert not (case / LOCK_NAME).exists()


def test_numba_threading_layer_is_never_tbb_by_default():
    code = ("import dem, numba, numpy as np\n"
            "from numba import njit, prange\n"
            "@njit(parallel=True)\n"
            "def s(a):\n"
            "    t = 0.0\n"
            "    for i in prange(a.size):\n"
            "        t += a[i]\n"
            "    return t\n"
            "assert s(np.ones(1000)) == 1000.0\n"
            "print(numba.threading_layer())\n")
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_THREADING")}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120,
                         cwd=ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.split()[-1] in ("omp", "workqueue")


# -- start-up failures with the MPI bridge: named, within seconds -------------------------------
START_FAULTS = {
    "missing-0-U": (lambda c: (c / "0" / "U").unlink(), r"0/U"),
    "wrong-inlet-patch": (lambda c: set_entry(c / "constant/couplingProperties", "inletPatch", "inflow"),
                          r"inletPatch.*inflow"),
    "broken-fvSolution": (lambda c: (c / "system/fvSolution").write_text(
        (c / "system/fvSolution").read_text().replace("PIMPLE\n{", "PIMPLE\n{{")), r"fvSolution"),
    "adjustTimeStep-yes": (lambda c: set_entry(c / "system/controlDict", "adjustTimeStep", "yes"),
                           r"adjustTimeStep"),
}


@pytest.mark.parametrize("checked", [True, False], ids=["python-check", "solver-only"])
@pytest.mark.parametrize("fault", list(START_FAULTS))
def test_mpi_start_up_failure_is_named_within_seconds(case, fault, checked, monkeypatch):
    """With the Python check the error comes before any launch; without it (solver-only) the
    solver initialises MPI first thing, so its FatalError is seen instead of a hung spawn."""
    import re

    import coupler.bridges.solver as solver_mod

    edit, match = START_FAULTS[fault]
    edit(case)
    if not checked:
        monkeypatch.setattr(solver_mod, "check_case", lambda *a, **k: None)
    br = MPIBridge(case, timeout=60)
    t0 = time.monotonic()
    with pytest.raises(BridgeError) as err:
        br.start()
    assert time.monotonic() - t0 < 10.0
    assert re.search(match, str(err.value)), str(err.value)[-2000:]
    if not checked:
        assert "FOAM FATAL" in str(err.value)  # the solver's own message, from its log
    assert _solvers_of(case) == [] and not (case / LOCK_NAME).exists()


# -- no orphan solver -------------------------------------------------------------------------
@pytest.mark.parametrize("bridge", ["file", "mpi"])
def test_solver_stops_when_its_python_side_is_killed(case, bridge):
    p = subprocess.Popen([sys.executable, "-c", DRIVER, str(case), bridge], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=ROOT)
    line = p.stdout.readline()
    assert line.strip(), p.stderr.read()[-2000:]
    pids = [int(x) for x in line.split()]
    assert all(pid_alive(x) for x in pids) and (case / LOCK_NAME).exists()
    p.kill()
    p.wait(10)
    t0 = time.monotonic()
    while any(pid_alive(x) for x in pids) and time.monotonic() - t0 < 10:
        time.sleep(0.01)
    assert not any(pid_alive(x) for x in pids)
    assert time.monotonic() - t0 < 3.0  # bridgeTimeout is 60 s in this case
    # the stale lock of the killed run does not stop the next one
    with FileBridge(case, timeout=30) as br:
        assert br.exchange(0, uniform_bed_fields(br.n_cells))["U"].shape == (br.n_cells, 3)
    assert not (case / LOCK_NAME).exists()


def test_sigterm_aborts_a_coupled_run_like_ctrl_c(tmp_path):
    case = _tiny_coupled_case(tmp_path / "c")
    p = subprocess.Popen([str(ROOT / "scripts/run_case.sh"), str(case), "--no-post", "--end-time", "0.05"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=PLAIN_ENV)
    t0 = time.monotonic()
    while not (case / "dem" / "restart_4e-05.npz").exists() and p.poll() is None and time.monotonic() - t0 < 120:
        time.sleep(0.01)
    solvers = _solvers_of(case)
    assert solvers and p.poll() is None
    p.send_signal(signal.SIGTERM)
    rc = p.wait(20)
    err = p.stderr.read()
    assert rc == 143, err[-2000:]
    assert "stopped by SIGTERM" in err
    assert not any(pid_alive(x) for x in solvers)
    assert not (case / LOCK_NAME).exists()


# -- one run per case -------------------------------------------------------------------------
def _lock(case, python, solvers, run_id=42):
    (case / LOCK_NAME).write_text(json.dumps({
        "run_id": run_id, "python": [python.pid, process_start(python.pid)] if python else [1, -1],
        "solvers": [[s.pid, process_start(s.pid)] for s in solvers], "host": os.uname().nodename,
        "started": "earlier"}))


def test_orphan_solver_of_a_dead_run_is_killed_with_a_message(case, capfd):
    orphan = subprocess.Popen(["sleep", "300"])
    try:
        _lock(case, None, [orphan])
        with FileBridge(case, timeout=30) as br:
            br.exchange(0, uniform_bed_fields(br.n_cells))
            assert orphan.wait(5) == -signal.SIGKILL
        err = capfd.readouterr().err
        assert f"killed the orphan solver process(es) {orphan.pid}" in err and "run 42" in err
    finally:
        orphan.kill()


def test_a_case_held_by_a_live_run_is_refused(case):
    owner = subprocess.Popen(["sleep", "300"])
    try:
        _lock(case, owner, [])
        br = FileBridge(case, timeout=30)
        with pytest.raises(BridgeError, match=rf"is in use by run 42 \(Python pid {owner.pid}"):
            br.start()
        assert br.proc is None and owner.poll() is None  # nothing launched, nothing killed
        assert json.loads((case / LOCK_NAME).read_text())["run_id"] == 42
    finally:
        owner.kill()


# -- run ids ----------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", [FileBridge, MPIBridge])
def test_message_of_another_run_is_refused_by_the_solver(case, kind):
    br = kind(case, timeout=30)
    br.start()
    br.exchange(0, uniform_bed_fields(br.n_cells))
    own = br.run_id
    br.run_id = own + 1  # as if another run wrote into this case
    with pytest.raises(BridgeError, match=rf"carries run id {own + 1}; this solver belongs to run {own}"):
        br.exchange(1, uniform_bed_fields(br.n_cells))
    br.close()


def test_solver_message_of_another_run_is_refused_by_python(case):
    br = FileBridge(case, timeout=30)
    br.start()
    own = br.run_id
    br.exchange(0, uniform_bed_fields(br.n_cells))
    wait = br._wait_for

    def wait_then_forge(path, what):  # the answer replaced by a stale file of another run
        wait(path, what)
        raw = bytearray(path.read_bytes())
        raw[8:16] = np.int64(own ^ 0x5A5A).tobytes()
        path.write_bytes(bytes(raw))

    br._wait_for = wait_then_forge
    with pytest.raises(BridgeError, match=rf"carries run id {own ^ 0x5A5A}, this run is {own}"):
        br.exchange(1, uniform_bed_fields(br.n_cells))
    assert br.proc.poll() is not None


# -- error messages ---------------------------------------------------------------------------
def test_log_tail_always_holds_the_fatal_error(tmp_path):
    from coupler.bridges.base import log_tail

    log = tmp_path / "log.demfoamSolver"
    fatal = ["--> FOAM FATAL IO ERROR: ", "entry 'inletPatch': patch 'inflow' is not a patch of the mesh",
             "", "    From function Foam::couplingControl::patchID", "", "FOAM exiting"]
    noise = [f"[vm:{i}] MPI abort noise line {i}" for i in range(60)]
    log.write_text("\n".join([f"startup {i}" for i in range(30)] + fatal + noise) + "\n")
    text = log_tail([log])
    assert "entry 'inletPatch': patch 'inflow'" in text and "FOAM exiting" in text
    assert "MPI abort noise line 59" in text and "MPI abort noise line 10\n" not in text
    assert "startup 29" not in text
    # a short log is shown whole, the block once
    log.write_text("\n".join(["a", "b"] + fatal) + "\n")
    assert log_tail([log]).count("FOAM FATAL") == 1 and "\na\n" in log_tail([log])


def _interrupt_inside_numba():
    """The exception a SIGTERM leaves when it lands as numba returns an array: SystemErrors
    caused by the handler's KeyboardInterrupt."""
    try:
        try:
            raise KeyboardInterrupt("SIGTERM")
        except KeyboardInterrupt as k:
            raise SystemError("_numba_unpickle returned a result with an exception set") from k
    except SystemError as inner:
        try:
            raise SystemError("CPUDispatcher(cell_sort) returned a result with an exception set") from inner
        except SystemError as outer:
            return outer


def test_an_interrupt_inside_numba_is_still_a_stop(tmp_path, monkeypatch):
    from coupler.bridges.solver import interrupt_in
    from coupler.cases.fluidised_bed import run as bed_run

    exc = _interrupt_inside_numba()
    assert str(interrupt_in(exc)) == "SIGTERM"
    assert interrupt_in(SystemError("a real fault")) is None

    def stopped(*a, **k):
        raise exc

    def broken(*a, **k):
        raise SystemError("a real fault")

    # an earlier test of this process may have killed an MPI partner: main() would then leave
    # through os._exit (coupler.run_case._leave) and take pytest with it
    import coupler.bridges.mpi as mpi_bridge
    monkeypatch.setattr(mpi_bridge, "_PARTNER_KILLED", [False])
    argv = ["--quick", "--no-render", "--out", str(tmp_path / "run")]
    monkeypatch.setattr(bed_run, "run_bed", stopped)
    assert bed_run.main(argv) == 143           # stopped, as by a SIGTERM elsewhere
    monkeypatch.setattr(bed_run, "run_bed", broken)
    with pytest.raises(SystemError, match="a real fault"):
        bed_run.main(argv)
