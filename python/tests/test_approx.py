import math

import numpy as np
import pytest
from scipy import integrate, interpolate, signal

import wncs
from conftest import SOURCE, cli_json


@pytest.mark.parametrize("m, n", [(1, 1), (2, 2), (2, 3), (3, 3)])
def test_pade_equals_scipy(m, n):
    s = wncs.approx.pade(m, n)
    taylor = [(-1) ** k / math.factorial(k) for k in range(m + n + 1)]
    p, q = interpolate.pade(taylor, n, m)  # scipy: numerator and denominator as numpy poly1d (descending)
    num = np.array(s.num) / s.den[0]
    den = np.array(s.den) / s.den[0]
    assert num == pytest.approx(p.coeffs[::-1] / q.coeffs[-1], rel=1e-12)
    assert den == pytest.approx(q.coeffs[::-1] / q.coeffs[-1], rel=1e-12)
    assert s.dc_gain == pytest.approx(1) and s.stability == "stable"


@pytest.mark.parametrize("name, tau", [("dfr", 0.24), ("pade", 1.0), ("pade(3,3)", 0.5)])
def test_ise_equals_the_integral_of_the_squared_step_error(name, tau):
    s = wncs.approx.series(name)
    exact = wncs.approx.ise(s, tau)
    # e(t) = u(t - tau) - y(t), y the approximant's step response (scipy), integrated numerically
    num = [c * tau**k for k, c in enumerate(s.num)][::-1]
    den = [c * tau**k for k, c in enumerate(s.den)][::-1]
    t = np.linspace(0, 40 * tau, 400001)
    _, y = signal.step(signal.lti(num, den), T=t)
    e = (t >= tau).astype(float) - y
    assert exact.value == pytest.approx(integrate.trapezoid(e**2, t), rel=2e-4)
    assert s.step_response(tau, t[:1000]) == pytest.approx(y[:1000], abs=1e-9)


def test_compare_equals_the_cli():
    c = wncs.approx.compare(tau=[0.04, 0.24, 1.0], series=["dfr", "pade(2,2)"])
    j = cli_json("approx", "compare", "--tau", "0.04,0.24,1", "--series", "dfr,pade(2,2)")
    assert len(c.rows) == len(j["series"]) == 2
    for r, rj in zip(c.rows, j["series"]):
        assert r.series.name == rj["name"] and r.rank == rj["rank"]
        assert [x.ise.value for x in r.cells] == pytest.approx([x["value"] for x in rj["ise"]], rel=1e-12)
        assert [x.paper for x in r.cells] == [x.get("paper") for x in rj["ise"]]
        assert r.average == pytest.approx(rj["average"], rel=1e-12)
    with pytest.raises(ValueError, match="series"):
        wncs.approx.compare(series=["nope"])


def test_user_series_from_a_file():
    names = wncs.approx.series_names(SOURCE / "examples" / "user-series.toml")
    user = [n for n in names if n not in wncs.approx.series_names()]
    assert user
    s = wncs.approx.series(user[0], SOURCE / "examples" / "user-series.toml")
    assert s.name == user[0]


def test_fit_equals_the_cli():
    f = wncs.approx.fit(order=2)
    j = cli_json("approx", "fit", "--order", "2")
    assert f.ise == pytest.approx(j["ise_tau1"], rel=1e-12)
    assert f.series.num == pytest.approx(j["num"], rel=1e-12)
    assert f.ise < f.start_ise and f.series.all_pass
