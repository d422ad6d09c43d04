"""The pytest suite of the Python module: each function against the CLI's JSON for the same input, and against
scipy where scipy computes the same thing. Run by ctest (python.pytest), which sets PYTHONPATH to the built
package and WNCS_EXE to the built CLI."""
import json
import os
import subprocess
from pathlib import Path

import pytest

EXE = os.environ.get("WNCS_EXE")
SOURCE = Path(os.environ.get("WNCS_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def _exe():
    if not EXE:
        pytest.fail("WNCS_EXE is not set: run the suite through ctest (python.pytest)")
    return EXE


def cli_json(*args, config=None):
    """The CLI's JSON for the same input (exit 0 required)."""
    cmd = [_exe(), *args]
    if config is not None:
        cmd += ["--config", str(config)]
    p = subprocess.run(cmd + ["--format", "json"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def cli_error(*args, config=None):
    """The CLI's one-line message for a bad input (non-zero exit required)."""
    cmd = [_exe(), *args]
    if config is not None:
        cmd += ["--config", str(config)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode != 0
    return p.stderr.strip()


# A plant that is not the paper's: a second-order lag with its own gains and period.
OTHER_TOML = """
[plant]
num = [2]
den = [1, 3, 2]
[sampling]
T = 0.05
[controller]
kp = 0.8
ki = 0.5
setpoint = 10
"""


@pytest.fixture
def other_file(tmp_path):
    p = tmp_path / "other.toml"
    p.write_text(OTHER_TOML)
    return p


@pytest.fixture
def other(other_file):
    import wncs

    return wncs.System([2], [1, 3, 2], T=0.05, kp=0.8, ki=0.5, setpoint=10)


# The same lag with gains its sampled loop is stable with (`other`'s Ki = 0.5 per sample is unstable at round trip
# 0): the loop analyses and the PI design need a stable reference.
LAG_TOML = OTHER_TOML.replace("ki = 0.5", "ki = 0.05")


@pytest.fixture
def lag_file(tmp_path):
    p = tmp_path / "lag.toml"
    p.write_text(LAG_TOML)
    return p


@pytest.fixture
def lag():
    import wncs

    return wncs.System([2], [1, 3, 2], T=0.05, kp=0.8, ki=0.05, setpoint=10)
