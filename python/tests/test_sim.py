import threading
import time

import numpy as np
import pytest

import wncs
from conftest import SOURCE, cli_json

METRICS = ["iae", "ise", "overshoot_percent", "settling_time", "steady_state_error", "duty_min_percent",
           "duty_max_percent", "saturation_percent"]


def test_simulate_equals_the_cli():
    r = wncs.sim.simulate(wncs.System.paper(), "fig12", duration=5, seed=3)
    j = cli_json("simulate", "--scenario", "fig12", "--duration", "5", "--seed", "3")
    for k in METRICS:
        assert getattr(r, k) == pytest.approx(j[k], rel=1e-12, abs=1e-12), k
    assert r.stable == j["stable"] and r.counters == j["counters"] and r.delay == j["delay"]
    assert r.step_info.rise_time == pytest.approx(j["step_info"]["rise_time"], rel=1e-12)
    assert isinstance(r.y, np.ndarray) and len(r.t) == len(r.y) == r.counters["ticks"]
    assert r.t[1] - r.t[0] == pytest.approx(0.02)
    assert np.all(r.r == 100.0)
    assert "Run(stable=" in repr(r) and "array(shape=" in repr(r)


def test_simulate_other_plant_and_lossy_link(other, other_file):
    kw = dict(predictor="asp", delay="uniform:0.05:0.15", loss=0.2, duration=6, seed=7)
    r = wncs.sim.simulate(other, **kw)
    j = cli_json("simulate", "--predictor", "asp", "--delay", "uniform:0.05:0.15", "--loss", "0.2",
                 "--duration", "6", "--seed", "7", config=other_file)
    assert r.iae == pytest.approx(j["iae"], rel=1e-12) and r.counters == j["counters"]
    assert r.counters["drives_lost"] > 0
    assert r.setpoint == 10 and np.all(r.r == 10)  # the user's set-point, not the paper's


def test_monte_carlo_equals_the_cli():
    mc = wncs.sim.monte_carlo(wncs.System.paper(), 16, "fig12", duration=4, threads=2)
    j = cli_json("simulate", "--scenario", "fig12", "--duration", "4", "--runs", "16", "--threads", "2")
    assert mc.runs == 16 and mc.stable_share == j["stable_share"]
    for k in METRICS:
        for q in ("median", "p95", "min", "max"):
            assert getattr(mc, k)[q] == pytest.approx(j[k][q], rel=1e-12, abs=1e-12), (k, q)
    assert np.median(mc.per_run["iae"]) == pytest.approx(mc.iae["median"], rel=0.2)
    assert mc.to_dict()["iae"]["median"] == mc.iae["median"]


def test_bad_settings_raise_the_cli_message():
    with pytest.raises(ValueError, match=r"loss must be in \[0, 1\], got 1.5"):
        wncs.sim.simulate(wncs.System.paper(), loss=1.5)
    with pytest.raises(ValueError, match="fig99"):
        wncs.sim.simulate(wncs.System.paper(), "fig99")
    with pytest.raises(ValueError, match="allow_implausible"):
        wncs.sim.simulate(wncs.System.paper(), delay="uniform:30:130", duration=100)
    with pytest.raises(ValueError, match="runs"):
        wncs.sim.monte_carlo(wncs.System.paper(), 0)
    with pytest.raises(TypeError, match="unexpected keyword argument 'los'"):
        wncs.sim.simulate(wncs.System.paper(), los=0.1)


def test_long_calls_release_the_gil():
    # A Monte Carlo in a thread: the main thread keeps running Python meanwhile.
    done = threading.Event()
    ticks = 0

    def work():
        wncs.sim.monte_carlo(wncs.System.paper(), 300, "fig12", threads=1)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    th.join()
    assert ticks > 10


def test_simulate_applies_the_files_fail_safe_as_the_cli(tmp_path):
    # [codegen] link_timeout and safe_drive: the plant applies the safe drive during an outage longer than the
    # timeout, in wncs.sim as in `wncs simulate` (lib/codegen fail_safe.hpp, called by both)
    base = (SOURCE / "examples" / "paper.toml").read_text()
    f = tmp_path / "failsafe.toml"
    f.write_text(base + "\n[codegen]\nlink_timeout = 0.1\nsafe_drive = 0\n")
    kw = dict(outage="3:1.5", duration=8, seed=4)
    r = wncs.sim.simulate(str(f), "fig12", **kw)
    j = cli_json("simulate", "--scenario", "fig12", "--outage", "3:1.5", "--duration", "8", "--seed", "4", config=f)
    assert r.iae == pytest.approx(j["iae"], rel=1e-12) and r.counters == j["counters"]
    plain = wncs.sim.simulate(str(SOURCE / "examples" / "paper.toml"), "fig12", **kw)
    assert r.iae > plain.iae  # the safe drive 0 lets the motor slow down during the outage
    during = (r.t > 3.5) & (r.t < 4.5)
    assert np.all(r.duty_percent[during] == 0)
