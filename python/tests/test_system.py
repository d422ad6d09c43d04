import numpy as np
import pytest

import wncs
from conftest import SOURCE, cli_error


def test_paper_system_is_the_built_in_file():
    s = wncs.System.paper()
    assert np.allclose(s.num, [4.159]) and np.allclose(s.den, [1, 3.888])
    assert (s.T, s.kp, s.ki) == (0.02, 1.69, 0.1488)
    f = wncs.System.from_file(SOURCE / "examples" / "paper.toml")
    assert np.array_equal(f.den, s.den) and f.T == s.T and f.ki == s.ki
    assert "System(num=[4.159], den=[1, 3.888]" in repr(s)


def test_arrays_equal_the_same_file(other, other_file):
    f = wncs.System.from_file(other_file)
    for k in ("T", "kp", "ki", "setpoint", "dead_time", "i_thres", "drive_min", "drive_max"):
        assert getattr(other, k) == getattr(f, k), k
    assert np.array_equal(other.num, f.num) and np.array_equal(other.den, f.den)
    assert sorted(p.real for p in other.poles()) == pytest.approx([-2, -1])


def test_units_and_state_space():
    s = wncs.System([1], [1, 1], T="20ms", kp=1, ki=0.1, dead_time="40ms")
    assert s.T == pytest.approx(0.02) and s.dead_time == pytest.approx(0.04)
    ss = wncs.System.from_state_space([[-3.888]], [1], [4.159], T=0.02, kp=1.69, ki=0.1488)
    assert np.allclose(ss.num, [4.159]) and np.allclose(ss.den, [1, 3.888])


def _message_core(msg):
    """The CLI's message without its location (file:line) and program prefix."""
    msg = msg.removeprefix("wncs: ").removeprefix("error: ")
    return msg.split(" (in ")[0]


@pytest.mark.parametrize(
    "plant, T, message_key",
    [
        ("num = [1]\nden = [0, 0]", "0.02", "plant.den"),
        ("num = [1]\nden = [1, 1]\ndead_time = -1", "0.02", "plant.dead_time"),
        ("num = [1]\nden = [1, 1]", "0", "sampling.T"),
        ("num = [1]\nden = [1, 1]\nkpp = 1", "0.02", "kpp"),
    ],
)
def test_bad_file_raises_the_cli_message(tmp_path, plant, T, message_key):
    toml = f"[plant]\n{plant}\n[sampling]\nT = {T}\n[controller]\nkp = 1\nki = 0.1\n"
    f = tmp_path / "bad.toml"
    f.write_text(toml)
    expected = _message_core(cli_error("analyze", "tcrit", config=f))
    with pytest.raises(ValueError) as e:
        wncs.tds.critical_delay(wncs.System.from_toml(toml, "bad.toml"))
    assert "bad.toml:" in str(e.value)  # the file and line, as the CLI gives them
    assert _message_core(str(e.value)) == expected
    assert message_key in str(e.value)


def test_bad_arrays_raise_value_error():
    with pytest.raises(ValueError, match=r"sampling.T must be in \(0, 60\] s, got -1 s"):
        wncs.System([1], [1, 1], T=-1, kp=1, ki=0.1)
    with pytest.raises(ValueError, match="duration"):
        wncs.System([1], [1, 1], T="20 parsecs", kp=1, ki=0.1)
    with pytest.raises(ValueError, match="not-a-file"):
        wncs.System.from_file("not-a-file.toml")
    with pytest.raises(TypeError):
        wncs.System([1], [1, 1], T=0.02, kp="one", ki=0.1)
    with pytest.raises(TypeError):
        wncs.System([1], [1, 1], T=0.02)  # the gains are the user's, never the paper's
