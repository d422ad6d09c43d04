"""wncs.design.tune_pi against `wncs design pi --format json` for the same input (small budgets: a few seconds),
and its figures against wncs.loop's analyses of the designed gains (the margin is the constant-delay analysis'
first instability, the cost the jump-linear loop's)."""
import numpy as np
import pytest

import wncs
from conftest import cli_json, cli_error

BUDGET = dict(starts=1, max_evals=10, runs=8)
FLAGS = ["--starts", "1", "--max-evals", "10", "--runs", "8"]


def with_gains(system, kp, ki):
    return wncs.System(system.num, system.den, T=system.T, kp=kp, ki=ki, dead_time=system.dead_time,
                       i_thres=system.i_thres, drive_min=system.drive_min, drive_max=system.drive_max,
                       setpoint=system.setpoint)


def same_figures(a, b):
    for k in ("kp", "ki", "margin", "nominal_cost", "ms_spectral_radius", "cost", "objective"):
        x, y = getattr(a, k), b[k]
        assert (x is None and y is None) or x == pytest.approx(y, rel=1e-9), k
    assert (a.margin_samples, a.margin_limited, a.ms_stable) == (b["margin_samples"], b["margin_limited"],
                                                                 b["ms_stable"])
    for k in ("iae_median", "overshoot_median", "settling_median", "stable_share"):
        assert a.check[k] == pytest.approx(b["check"][k], rel=1e-9), k


def test_delay_margin_design_equals_the_cli(lag, lag_file):
    d = wncs.design.tune_pi(lag, predictor="none", **BUDGET)
    j = cli_json("design", "pi", "--predictor", "none", *FLAGS, config=lag_file)
    for k in ("objective", "predictor", "series", "delay", "setpoint", "tau", "evaluations", "algorithm",
              "termination", "runs", "seed"):
        assert getattr(d, k) == j[k], k
    assert d.kp_max_drive == pytest.approx(j["kp_max_drive"]) and d.ki_min_integral == pytest.approx(j["ki_min_integral"])
    same_figures(d.reference, j["reference"])
    same_figures(d.designed, j["designed"])
    assert d.setpoint == 10 and d.reference.kp == 0.8 and d.reference.ki == 0.05  # the user's file, not the paper's
    # the designed margin is the constant-delay analysis' first instability for the designed gains
    g = with_gains(lag, d.designed.kp, d.designed.ki)
    assert wncs.loop.constant(g, predictor="none").max_stable_delay_samples == d.designed.margin_samples
    assert d.designed.margin_samples >= d.reference.margin_samples
    assert "PiDesign(objective='delay-margin'" in repr(d) and d.to_dict()["designed"]["kp"] == d.designed.kp


def test_cost_design_equals_the_cli_and_the_jump_analysis():
    d = wncs.design.tune_pi(wncs.System.paper(), objective="cost", scenario="fig12", **BUDGET)
    j = cli_json("design", "pi", "--objective", "cost", "--scenario", "fig12", *FLAGS)
    assert d.delay == j["delay"] and d.predictor == j["predictor"] == "asp"
    same_figures(d.reference, j["reference"])
    same_figures(d.designed, j["designed"])
    assert d.designed.cost <= d.reference.cost
    jl = wncs.loop.jump(with_gains(wncs.System.paper(), d.designed.kp, d.designed.ki), d.delay, predictor="asp")
    assert jl.cost == pytest.approx(d.designed.cost, rel=1e-9) and jl.ms_stable


def test_bad_settings_raise_the_cli_message(lag):
    with pytest.raises(ValueError, match="objective cost needs delay SPEC or scenario NAME"):
        wncs.design.tune_pi(lag, objective="cost")
    assert "--objective cost needs --delay SPEC or --scenario NAME" in cli_error("design", "pi", "--objective", "cost")
    with pytest.raises(ValueError, match=r"kp_range must satisfy 0 < MIN <= MAX"):
        wncs.design.tune_pi(lag, kp_range=(2, 1))
    with pytest.raises(ValueError, match=r"max_evals must be >= 4"):
        wncs.design.tune_pi(lag, max_evals=3)
    with pytest.raises(ValueError, match="positive feedback"):
        wncs.design.tune_pi(wncs.System([-2], [1, 3, 2], T=0.05, kp=0.8, ki=0.5, setpoint=10))
    with pytest.raises(RuntimeError, match="no gains in Kp"):
        wncs.design.tune_pi(lag, predictor="none", kp_range=(9, 10), ki_range=(1.9, 2), **BUDGET)
