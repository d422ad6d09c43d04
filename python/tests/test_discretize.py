import numpy as np
import pytest
from scipy import signal

import wncs
from conftest import cli_json

PLANTS = [
    ([4.159], [1, 3.888], 0.02),  # the paper's motor
    ([2], [1, 3, 2], 0.05),
    ([1, 2], [1, 2, 5], 0.1),  # a zero and a complex pole pair
]
# wncs name -> scipy.signal.cont2discrete's (method, alpha)
SCIPY = {
    "zoh": ("zoh", None),
    "foh": ("foh", None),
    "impulse": ("impulse", None),
    "tustin": ("bilinear", None),
    "euler": ("euler", None),
    "backward_diff": ("backward_diff", None),
    "gbt": ("gbt", 0.3),
}
Z = [np.exp(1j * w) for w in (0.1, 0.7, 2.0, 3.0)] + [0.5 + 0.2j, -1.5 + 1j]


def h_negative(num, den, z):
    """sum num[k] z^-k / sum den[k] z^-k"""
    return sum(b * z ** -k for k, b in enumerate(num)) / sum(a * z ** -k for k, a in enumerate(den))


def h_positive(num, den, z):
    return np.polyval(np.ravel(num), z) / np.polyval(np.ravel(den), z)


@pytest.mark.parametrize("num, den, T", PLANTS)
@pytest.mark.parametrize("method", sorted(SCIPY))
def test_c2d_equals_scipy_cont2discrete(num, den, T, method):
    s = wncs.System(num, den, T=T, kp=1, ki=0.1)
    name, alpha = SCIPY[method]
    g = wncs.discretize.c2d(s, method, alpha=alpha) if alpha is not None else wncs.discretize.c2d(s, method)
    args = {"alpha": alpha} if alpha is not None else {}
    bn, an, _ = signal.cont2discrete((num, den), T, method=name, **args)
    for z in Z:
        assert g(z) == pytest.approx(h_positive(bn, an, z), rel=1e-9, abs=1e-12)
        assert h_negative(g.num, g.den, z) == pytest.approx(g(z), rel=1e-12)
    assert g.den[0] == 1 and g.method == method


def test_biproper_plant_tustin_and_zoh_equal_scipy():
    s = wncs.System([1, 2], [1, 5], T=0.02, kp=1, ki=0.1)
    for method, name in (("zoh", "zoh"), ("tustin", "bilinear"), ("foh", "foh")):
        g = wncs.discretize.c2d(s, method)
        bn, an, _ = signal.cont2discrete(([1, 2], [1, 5]), 0.02, method=name)
        for z in Z:
            assert g(z) == pytest.approx(h_positive(bn, an, z), rel=1e-9)
    with pytest.raises(ValueError, match="impulse"):
        wncs.discretize.c2d(s, "impulse")


def test_c2d_equals_the_cli(other, other_file):
    j = cli_json("discretize", "plant", "--method", "all", config=other_file)
    for gj in j:
        g = wncs.discretize.c2d(other, gj["method"])
        assert g.num == pytest.approx(gj["num"], rel=1e-14) and g.den == pytest.approx(gj["den"], rel=1e-14)
    assert [gj["method"] for gj in j] == wncs.discretize.methods()
    with pytest.raises(ValueError, match="method"):
        wncs.discretize.c2d(other, "zoh2")
    with pytest.raises(ValueError, match="alpha applies"):
        wncs.discretize.c2d(other, "zoh", alpha=0.2)


@pytest.mark.parametrize("dead_time", [0.0, 0.04, 0.03])
def test_zoh_step_response_is_the_sampled_continuous_one(dead_time):
    # ZOH is exact at the samples: the dlti step response of G(z) equals the continuous step response at kT,
    # also with a dead time that is not a whole number of samples (modified z-transform).
    num, den, T = [2.0], [1.0, 3.0, 2.0], 0.02
    g = wncs.discretize.c2d(wncs.System(num, den, T=T, kp=1, ki=0.1, dead_time=dead_time), "zoh")
    n = max(len(g.num), len(g.den))
    # in positive powers of z: both padded to one length (leading zeros of the numerator dropped: same polynomial)
    d = signal.dlti(np.trim_zeros(np.pad(g.num, (0, n - len(g.num))), "f"), np.pad(g.den, (0, n - len(g.den))), dt=T)
    t, (y,) = d.step(n=200)
    tc = np.clip(t - dead_time, 0, None)
    expected = 1 - 2 * np.exp(-tc) + np.exp(-2 * tc)  # the step response of 2/((s + 1)(s + 2)), closed form
    assert np.ravel(y) == pytest.approx(expected, abs=1e-12)

def test_predictor_equals_the_cli_and_its_definition():
    p = wncs.discretize.predictor(wncs.System.paper(), series="dfr")
    j = cli_json("discretize", "predictor", "--emit", "json", "--series", "dfr")
    assert [list(c) for c in p.num] == [pytest.approx(c, rel=1e-14) for c in j["num"]]
    assert [list(c) for c in p.den] == [pytest.approx(c, rel=1e-14) for c in j["den"]]
    jt = cli_json("discretize", "predictor", "--tau", "0.3")
    num, den = p.evaluate(0.3)
    assert num == pytest.approx(jt["num"], rel=1e-13) and den == pytest.approx(jt["den"], rel=1e-13)
    # eq. (11): G_sp(z) = (1 - G_dm(z)) G_hat(z), G_dm the series e^{-s tau} ~ num(s tau)/den(s tau) by Tustin,
    # G_hat the plant by forward Euler (eq. (2)), both from scipy.
    tau, T = 0.3, 0.02
    sn = [c * tau**k for k, c in enumerate(p.series_num)][::-1]
    sd = [c * tau**k for k, c in enumerate(p.series_den)][::-1]
    dn, dd, _ = signal.cont2discrete((sn, sd), T, method="bilinear")
    hn, hd, _ = signal.cont2discrete(([4.159], [1, 3.888]), T, method="euler")
    for z in Z:
        expected = (1 - h_positive(dn, dd, z)) * h_positive(hn, hd, z)
        assert h_negative(num, den, z) == pytest.approx(expected, rel=1e-9)
    with pytest.raises(ValueError, match="series"):
        wncs.discretize.predictor(wncs.System.paper(), series="nope")
    q = wncs.discretize.predictor(wncs.System.paper(), series="pade(2,2)", tau=0.1)
    assert q.coefficients[0] == pytest.approx(q.evaluate(0.1)[0])
