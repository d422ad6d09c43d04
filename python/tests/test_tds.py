import numpy as np
import pytest
from scipy.special import lambertw

import wncs
from conftest import SOURCE, cli_json


def test_critical_delay_equals_the_cli():
    r = wncs.tds.critical_delay(wncs.System.paper())
    j = cli_json("analyze", "tcrit")
    assert r.tau_crit == pytest.approx(j["tau_crit"], rel=1e-12)
    assert r.omega == pytest.approx(j["omega"], rel=1e-12)
    assert r.stable_at_zero == j["stable_at_zero"] and r.method == j["method"]
    assert len(r.crossings) == len(j["crossings"])
    for c, cj in zip(r.crossings, j["crossings"]):
        assert c.tau == pytest.approx(cj["tau"], rel=1e-10) and c.direction == cj["direction"]
    assert r.paper_tau_crit == j["paper_tau_crit"]
    s = j["sampled_loop"]
    assert r.sampled_loop.max_stable_delay_samples == s["max_stable_delay_samples"]
    assert r.sampled_loop.tau_crit == pytest.approx(s["tau_crit"])
    assert "CriticalDelay(tau_crit=" in repr(r)
    d = r.to_dict()
    assert d["tau_crit"] == r.tau_crit and d["crossings"][0]["tau"] == r.crossings[0].tau


def test_critical_delay_other_plant_and_max_tau(other, other_file):
    r = wncs.tds.critical_delay(other, max_tau=5)
    j = cli_json("analyze", "tcrit", "--max-tau", "5", config=other_file)
    assert r.tau_crit == pytest.approx(j["tau_crit"], rel=1e-12)
    assert [c.tau for c in wncs.tds.crossings(other, max_tau=5)] == pytest.approx([c["tau"] for c in j["crossings"]])
    assert r.paper_tau_crit is None
    with pytest.raises(ValueError, match="max_tau must be in"):
        wncs.tds.critical_delay(other, max_tau=-1)
    with pytest.raises(TypeError, match="unexpected keyword argument 'maxtau'"):
        wncs.tds.critical_delay(other, maxtau=1)


def test_rightmost_roots_equal_the_cli(other, other_file):
    for system, config in ((wncs.System.paper(), None), (other, other_file)):
        r = wncs.tds.rightmost_roots(system, tau=0.3, count=6)
        j = cli_json("analyze", "roots", "--tau", "0.3", "--count", "6", config=config)
        assert r.verdict == j["verdict"] and r.order == j["order"] and r.found == j["found"]
        assert len(r.roots) == len(j["roots"])
        for x, xj in zip(r.roots, j["roots"]):
            assert x.s == pytest.approx(complex(xj["re"], xj["im"]), rel=1e-12, abs=1e-12)
            assert x.multiplicity == xj["multiplicity"] and x.residual <= 1e-9


def test_roots_of_a_dde_file_and_a_double_root():
    r = wncs.tds.rightmost_roots(SOURCE / "examples" / "double-root.toml", count=2)
    assert r.roots[0].s == pytest.approx(-1) and r.roots[0].multiplicity == 2


@pytest.mark.parametrize("a, b, tau", [(-1.0, -2.0, 1.0), (0.5, -1.0, 0.8), (-2.0, 1.5, 0.3)])
def test_scalar_dde_roots_are_lambert_w(a, b, tau):
    # x' = a x + b x(t - tau): s = a + W_k(b tau e^{-a tau}) / tau on every branch k.
    r = wncs.tds.rightmost_roots(wncs.tds.Dde(a, [b], [tau]), count=6)
    exact = [a + lambertw(b * tau * np.exp(-a * tau), k) / tau for k in range(-6, 7)]
    for x in r.roots:
        assert min(abs(x.s - e) for e in exact) < 1e-9 * (1 + abs(x.s))
    # the rightmost one is the principal branch's (or the k = -1 branch's, its conjugate)
    best = max(exact, key=lambda e: e.real)
    assert r.rightmost == pytest.approx(best.real, abs=1e-10)
    assert r.verdict == ("stable" if best.real < 0 else "unstable")


def test_sweep_equals_the_cli():
    s = wncs.tds.sweep(wncs.System.paper(), [0.1, 0.2, 0.3, 0.4], count=4)
    j = cli_json("analyze", "roots", "--sweep", "0.1:0.4:0.1", "--count", "4")
    assert s.taus == pytest.approx(j["taus"]) and s.order == j["order"]
    for p, row in zip(s.points, j["roots"]):
        assert [x.s for x in p.roots] == pytest.approx([complex(x["re"], x["im"]) for x in row], rel=1e-10)
        assert p.branch == [x["branch"] for x in row]
    with pytest.raises(ValueError, match="taus"):
        wncs.tds.sweep(wncs.System.paper(), [0.1, -0.2])


def test_unconverged_roots_raise_runtime_error():
    with pytest.raises(RuntimeError, match="analyze roots at tau"):
        wncs.tds.rightmost_roots(wncs.System.paper(), tau=0.3, count=40, order=4)
