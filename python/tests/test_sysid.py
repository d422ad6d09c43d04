import numpy as np
import pytest

import wncs
from conftest import SOURCE, cli_json

LOG = SOURCE / "examples" / "motor-delay.csv"


def test_fit_equals_the_cli_and_finds_the_generating_plant():
    t, u, y = np.loadtxt(LOG, delimiter=",", comments="#", skiprows=4, unpack=True)
    f = wncs.sysid.fit(t, u, y, model="first-order-delay")
    j = cli_json("sysid", "fit", str(LOG), "--model", "first-order-delay")
    for k in ("K", "a", "theta", "offset"):
        assert getattr(f, k) == pytest.approx(j[k], rel=1e-9, abs=1e-12), k
    assert f.estimation["fit_percent"] == pytest.approx(j["fit_percent"], rel=1e-12)
    # the log was generated from 4.159 e^{-0.0537 s}/(s + 3.888) plus noise
    for k, true in (("K", 4.159), ("a", 3.888), ("theta", 0.0537)):
        assert abs(getattr(f, k) - true) < 4 * f.std_errors[k] + 1e-3, k
    assert len(f.yhat) == len(y)


def test_bad_data_raise_value_error():
    with pytest.raises(ValueError, match="same length"):
        wncs.sysid.fit([0, 1, 2], [1, 1], [0, 1, 2])
    with pytest.raises(ValueError):
        wncs.sysid.fit([0, 1, 1], [1, 1, 1], [0, 1, 2])
    with pytest.raises(ValueError, match="model"):
        wncs.sysid.fit(np.arange(10.0), np.ones(10), np.arange(10.0), model="second-order")


def test_fit_windows_equal_the_cli():
    t, u, y = np.loadtxt(LOG, delimiter=",", comments="#", skiprows=4, unpack=True)
    mid = float(t[len(t) // 2])
    f = wncs.sysid.fit(t, u, y, model="first-order-delay", estimate=(0, mid), validate=f"{mid}:{t[-1]}")
    j = cli_json("sysid", "fit", str(LOG), "--model", "first-order-delay", "--estimate", f"0:{mid}",
                 "--validate", f"{mid}:{t[-1]}")
    for k in ("K", "a", "theta", "offset"):
        assert getattr(f, k) == pytest.approx(j[k], rel=1e-9, abs=1e-12), k
    assert f.estimation["n"] == j["n_estimation"] < len(t)
    assert f.validation["fit_percent"] == pytest.approx(j["validation"]["fit_percent"], rel=1e-12)
    whole = wncs.sysid.fit(t, u, y, model="first-order-delay")
    assert whole.validation is None and whole.estimation["n"] == len(t)
    with pytest.raises(ValueError, match="estimate: STOP must be > START"):
        wncs.sysid.fit(t, u, y, estimate=(2, 1))
    with pytest.raises(ValueError, match="validate: no samples"):
        wncs.sysid.fit(t, u, y, validate=(1000, 1001))
