"""solver-bridges: file and MPI bridges give the same fluid, serial and decomposed."""
import pytest
from coupler.verification.solver_cases import solver_bridges


def test_solver_bridges_quick():
    res = solver_bridges(quick=True)
    m = res["metrics"]
    assert res["passed"], m
    assert m["file_vs_file_again_identical"] is True
    assert m["file_vs_mpi_identical"] is True
    assert m["mpi_2ranks_vs_serial_max_rel"] < 1e-7
    assert abs(m["dp_last_Pa"]) > 1.0  # a flow with a real pressure drop was compared


@pytest.mark.slow
def test_solver_bridges_full():
    res = solver_bridges(quick=False)
    assert res["passed"], res["metrics"]
