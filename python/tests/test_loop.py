"""wncs.loop against `wncs analyze loop --format json` for the same input, and against independent computations:
numpy's eigenvalues of the closed-loop matrix the module returns (the constant-delay radius), numpy's dense
second-moment operator sum_d P(d) A_d (x) A_d (the mean-square radius the library finds matrix-free by Arnoldi)."""
import numpy as np
import pytest

import wncs
from conftest import cli_error, cli_json


def test_constant_equals_the_cli(lag, lag_file):
    cases = [
        (wncs.System.paper(), None, dict(predictor="asp"), ["--predictor", "asp"]),
        (wncs.System.paper(), None, dict(predictor="csp", tm="60ms"), ["--predictor", "csp", "--tm", "60ms"]),
        (lag, lag_file, dict(predictor="dsp", tm_error=0.05), ["--predictor", "dsp", "--tm-error", "0.05"]),
        (lag, lag_file, dict(), []),
    ]
    for system, config, kw, flags in cases:
        r = wncs.loop.constant(system, "0:12samples", **kw)
        j = cli_json("analyze", "loop", "--delays", "0:12samples", *flags, config=config)
        assert r.predictor == j["predictor"] and r.series == j["series"] and r.T == j["T"]
        assert r.max_stable_delay_samples == j["max_stable_delay_samples"] and r.limited == j["limited"]
        assert r.max_stable_delay == pytest.approx(j["max_stable_delay"], rel=1e-12)
        assert r.search_max == j["search_max"] == 250
        assert len(r.delays) == len(j["delays"]) == 13
        for p, q in zip(r.delays, j["delays"]):
            assert (p.d, p.stable) == (q["d"], q["stable"])
            assert p.tm == pytest.approx(q["tm"], rel=1e-12, abs=1e-15)
            assert p.spectral_radius == pytest.approx(q["spectral_radius"], rel=1e-12)
            assert p.poles == pytest.approx(np.array([complex(*z) for z in q["poles"]]), rel=1e-9, abs=1e-12)
            assert len(p.poles_at_rest) == len(q["poles_at_rest"])
        assert np.array_equal(r.spectral_radius, [p.spectral_radius for p in r.delays])
    # the user's plant, not the paper's: its own period and first instability
    assert r.T == 0.05 and r.max_stable_delay_samples == 24 and r.max_stable_delay == pytest.approx(24 * 0.05)


def test_constant_radius_is_numpys_eigenvalues_of_the_closed_loop(lag):
    for system, kw in ((wncs.System.paper(), dict(predictor="asp")), (lag, dict(predictor="dsp")),
                       (lag, dict(predictor="none"))):
        r = wncs.loop.constant(system, [0, 3, 7, 11], **kw)
        for p in r.delays:
            cl = wncs.loop.closed_loop(system, p.d, **kw)
            assert cl.tm == pytest.approx(p.tm)
            eig = np.linalg.eigvals(cl.moving)
            assert np.max(np.abs(eig)) == pytest.approx(p.spectral_radius, rel=1e-9)
            assert cl.A.shape[0] == cl.moving.shape[0] + len(cl.at_rest)
    # the first instability: stable up to D, unstable one sample beyond (numpy again)
    r = wncs.loop.constant(lag, "0:1samples")
    D = r.max_stable_delay_samples
    assert D > 0 and not r.limited
    rho = lambda d: np.max(np.abs(np.linalg.eigvals(wncs.loop.closed_loop(lag, d).moving)))
    assert rho(D) < 1 < rho(D + 1)


def test_map_equals_the_cli():
    r = wncs.loop.constant(wncs.System.paper(), "0:6samples", predictor="asp", map=True)
    j = cli_json("analyze", "loop", "--predictor", "asp", "--delays", "0:6samples", "--map")
    assert np.array_equal(r.map["d"], j["map"]["d"]) and r.map["tm"] == pytest.approx(j["map"]["tm"])
    assert r.map["spectral_radius"] == pytest.approx(np.array(j["map"]["spectral_radius"]), rel=1e-12)
    assert r.map["spectral_radius"].shape == (7, len(j["map"]["tm"]))
    for a, b in zip(r.tm_interval, j["tm_interval"]):
        assert a["d"] == b["d"]
        for k in ("tm_min", "tm_max"):
            assert (a[k] is None and b[k] is None) or a[k] == pytest.approx(b[k], rel=1e-12)
    assert r.to_dict()["map"]["spectral_radius"][0] == list(r.map["spectral_radius"][0])


def test_jump_equals_the_cli(lag, lag_file):
    cases = [
        (wncs.System.paper(), None, "uniform:0.03:0.13", dict(predictor="asp", noise=0.5),
         ["--predictor", "asp", "--noise", "0.5"]),
        (lag, lag_file, "uniform:0.05:0.25", dict(predictor="csp", tm=0.1, cost_weights=0.01, no_startup=True),
         ["--predictor", "csp", "--tm", "0.1", "--cost-weights", "0.01", "--no-startup"]),
        (wncs.System.paper(), None, "bursty:0.03:0.13:0.3", dict(predictor="dsp", tm_max=0.4, setpoint=50),
         ["--predictor", "dsp", "--tm-max", "0.4", "--setpoint", "50"]),
    ]
    for system, config, delay, kw, flags in cases:
        r = wncs.loop.jump(system, delay, **kw)
        j = cli_json("analyze", "loop", "--delay", delay, *flags, config=config)
        for k in ("predictor", "series", "delay", "ms_stable", "modes", "states", "method", "setpoint", "noise",
                  "cost_weights"):
            assert getattr(r, k) == j[k], k
        for k in ("ms_spectral_radius", "decay_rate", "cost"):
            assert getattr(r, k) == pytest.approx(j[k], rel=1e-9), k
        for k in ("error", "drive"):
            assert (r.variance[k] is None and j["variance"][k] is None) or r.variance[k] == pytest.approx(
                j["variance"][k], rel=1e-9)
            assert r.cost_parts[k] == pytest.approx(j["cost_parts"][k], rel=1e-9)
        assert np.array_equal(r.round_trip["d"], j["round_trip"]["d"]) and r.round_trip["d"].dtype.kind == "i"
        assert r.round_trip["p"] == pytest.approx(j["round_trip"]["p"], rel=1e-12)
        assert (r.startup is None) == (j["startup"] is None)
        if r.startup:
            assert r.startup["mean_wait_samples"] == pytest.approx(j["startup"]["mean_wait_samples"], rel=1e-12)
        if "channel" in j["round_trip"]:
            assert r.round_trip["channel"]["transition"] == pytest.approx(
                np.array(j["round_trip"]["channel"]["transition"]))
    assert "JumpLoop(predictor=" in repr(r) and r.to_dict()["round_trip"]["method"] == j["round_trip"]["method"]


def test_mean_square_radius_is_numpys_dense_second_moment_operator(lag):
    # i.i.d. round trips without a model delay to follow (no predictor, csp): E[x x^T] evolves by
    # X -> sum_d P(d) A_d X A_d^T, i.e. vec X by sum_d P(d) A_d (x) A_d, all A_d on one state (buffer = max d)
    for system, delay, kw in ((wncs.System.paper(), "uniform:0.03:0.13", dict(predictor="none")),
                              (lag, "uniform:0.05:0.25", dict(predictor="csp", tm=0.1))):
        r = wncs.loop.jump(system, delay, **kw)
        d, p = r.round_trip["d"], r.round_trip["p"]
        A = [wncs.loop.closed_loop(system, int(x), buffer=int(d[-1]), **kw).A for x in d]
        assert A[0].shape == (r.states, r.states)
        L = sum(pi * np.kron(a, a) for pi, a in zip(p, A))
        assert np.max(np.abs(np.linalg.eigvals(L))) == pytest.approx(r.ms_spectral_radius, rel=1e-7)


def test_bad_settings_raise_the_cli_message(lag, lag_file):
    with pytest.raises(ValueError, match="series applies to predictor csp or asp") as e:
        wncs.loop.constant(lag, series="pade")
    assert cli_error("analyze", "loop", "--series", "pade").endswith("--series applies to --predictor csp or asp")
    with pytest.raises(ValueError, match=r"delays: the end must be >= the start, got '5:2samples'"):
        wncs.loop.constant(lag, "5:2samples")
    with pytest.raises(ValueError, match=r"noise must be >= 0, got -1"):
        wncs.loop.jump(lag, "uniform:0.05:0.25", noise=-1)
    with pytest.raises(ValueError, match="tm_range applies to map=True"):
        wncs.loop.constant(lag, tm_range=[0, 0.1])
    with pytest.raises(ValueError, match="bounded:MIN:MAX"):
        wncs.loop.jump(lag, "bounded:0.05:0.1")
    with pytest.raises(ValueError) as e:  # milliseconds typed as seconds: the CLI's words, then the keyword
        wncs.loop.jump(lag, "uniform:300:1300")
    cli = cli_error("analyze", "loop", "--delay", "uniform:300:1300", config=lag_file)
    assert str(e.value) == cli.removeprefix("wncs: error: ").replace("--allow-implausible", "allow_implausible=True")
    with pytest.raises(TypeError):
        wncs.loop.constant(lag, predictor=3)
