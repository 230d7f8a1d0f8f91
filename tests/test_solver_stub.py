"""The bridge interface without a solver: StubBridge and the particle-field checks."""
import numpy as np
import pytest

from coupler.bridges import BridgeError, BridgeFieldError, StubBridge, check_particle_fields


def _fields(n, **over):
    f = {"eps": np.full(n, 0.5), "Ksl": np.full(n, 10.0), "Us": np.zeros((n, 3)), "f": np.zeros((n, 3))}
    f.update(over)
    return f


def test_stub_returns_the_prescribed_fluid_and_keeps_the_input():
    n = 7
    stub = StubBridge(n, 1e-3, fluid=lambda k, t, flds: {"U": [0, 0, k * 1.0], "p": flds["eps"] * 2, "dp": 3.0})
    with stub:
        for k in range(3):
            out = stub.exchange(k, _fields(n))
    assert out["U"].shape == (n, 3) and np.all(out["U"][:, 2] == 2.0)
    assert np.all(out["p"] == 1.0) and out["dp"] == 3.0 and out["time"] == pytest.approx(2e-3)
    assert np.all(out["gradp"] == 0) and len(stub.received) == 3


def test_steps_must_come_in_order_from_zero():
    stub = StubBridge(3, 1e-3)
    stub.start()
    with pytest.raises(BridgeError, match="out of order"):
        stub.exchange(1, _fields(3))


@pytest.mark.parametrize("name,value,match", [
    ("eps", 1.5, r"'eps'.*\(0, 1\]"), ("eps", 0.0, "'eps'"), ("Ksl", -1.0, "'Ksl'.*>= 0"),
    ("eps", np.nan, "'eps'"), ("Us", np.inf, "'Us'.*finite")])
def test_bad_values_name_the_field(name, value, match):
    f = _fields(4)
    f[name] = f[name].copy()
    f[name][2] = value
    with pytest.raises(BridgeFieldError, match=match):
        check_particle_fields(f, 4)


def test_missing_field_and_wrong_shape():
    f = _fields(4)
    del f["Ksl"]
    with pytest.raises(BridgeFieldError, match="'Ksl' is missing"):
        check_particle_fields(f, 4)
    with pytest.raises(BridgeFieldError, match=r"'Us' has shape \(4,\)"):
        check_particle_fields(_fields(4, Us=np.zeros(4)), 4)
    assert issubclass(BridgeFieldError, ValueError)


def test_dt_mismatch_is_refused_at_start():
    with pytest.raises(BridgeError, match="coupling interval mismatch"):
        StubBridge(3, 1e-3, expected_dt=2e-3).start()
