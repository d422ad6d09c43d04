import numpy as np
import pytest
from scipy import signal

import wncs
from conftest import cli_json


def loop_response(system, w):
    """L(jw) of the loop the continuous margins are of: the PI the boards run, Kp + (Ki/T)/s (eq. (3) adds Ki e(i)
    once per period), times G(s) e^{-s theta}."""
    s = 1j * w
    return (system.kp + system.ki / system.T / s) * np.polyval(system.num, s) / np.polyval(system.den, s) * np.exp(-s * system.dead_time)


def same(a, b, what):
    """Equal to 1e-12 relative, or both None (an infinite margin is JSON null)."""
    assert (a is None and b is None) or (a is not None and b is not None and a == pytest.approx(b, rel=1e-12)), what


def test_margins_equal_the_cli(other, other_file):
    for system, config in ((wncs.System.paper(), None), (other, other_file)):
        m = wncs.freq.margins(system)
        j = cli_json("analyze", "margins", config=config)
        for key in ("gain_margin", "phase_margin", "gain_crossover", "phase_crossover", "delay_margin"):
            same(getattr(m.continuous, key), j[key], key)
            same(getattr(m.sampled, key), j["sampled"][key], key)
        assert m.continuous.closed_loop_stable == j["closed_loop_stable"]
        assert m.sampled.closed_loop_stable == j["sampled"]["closed_loop_stable"]
        assert m.sampled.delay_margin_samples == pytest.approx(j["sampled"]["delay_margin_samples"])


def test_margins_satisfy_their_definitions(other):
    m = wncs.freq.margins(other).continuous
    L = loop_response(other, m.gain_crossover)
    assert abs(L) == pytest.approx(1, rel=1e-9)
    pm = (180 + np.degrees(np.angle(L)) + 180) % 360 - 180  # in (-180, 180]
    assert pm == pytest.approx(m.phase_margin, rel=1e-9)
    assert m.delay_margin == pytest.approx(np.radians(pm % 360) / m.gain_crossover, rel=1e-9)
    # the sampled loop: ZOH G(z) from scipy, C(z) = Kp + Ki/(z - 1)
    s = wncs.freq.margins(other).sampled
    bn, an, _ = signal.cont2discrete((other.num, other.den), other.T, method="zoh")
    z = np.exp(1j * s.gain_crossover * other.T)
    Ld = (other.kp + other.ki / (z - 1)) * np.polyval(np.ravel(bn), z) / np.polyval(an, z)
    assert abs(Ld) == pytest.approx(1, rel=1e-9)
    assert (180 + np.degrees(np.angle(Ld)) + 180) % 360 - 180 == pytest.approx(s.phase_margin, rel=1e-9)


def test_step_info_of_a_first_order_lag_is_its_closed_form():
    tc = 0.5
    t = np.linspace(0, 10, 200001)
    y = 2 * (1 - np.exp(-t / tc))
    si = wncs.freq.step_info(t, y, y_final=2.0)
    assert si.rise_time == pytest.approx(tc * np.log(9), rel=1e-6)
    assert si.settling_time == pytest.approx(tc * np.log(50), rel=1e-6)
    assert si.overshoot == 0 and si.peak == pytest.approx(2 * (1 - np.exp(-20)))
    assert set(si.to_dict()) >= {"rise_time", "settling_time", "overshoot", "peak"}
    with pytest.raises(ValueError):
        wncs.freq.step_info([0, 1], [0])


def test_step_info_of_a_dlti_step_response():
    # a discrete second-order step response (scipy.signal.dlti), held between samples: the overshoot and peak
    # are the samples' own
    d = signal.dlti([0.2], [1, -1.2, 0.52], dt=0.1)
    t, (y,) = d.step(n=300)
    y = np.ravel(y)
    si = wncs.freq.step_info(t, y, interpolate=False)
    final = y[-1]
    assert si.overshoot == pytest.approx(100 * (y.max() - final) / final, rel=1e-12)
    assert si.peak_time == pytest.approx(t[np.argmax(y)])
    i10 = np.argmax(y >= 0.1 * final)
    i90 = np.argmax(y >= 0.9 * final)
    assert si.rise_time == pytest.approx(t[i90] - t[i10])
