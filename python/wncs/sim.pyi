from typing import Any

import numpy as np

from . import SystemLike
from .freq import StepInfo

class Run:
    stable: bool
    oscillating: bool
    iae: float
    ise: float
    overshoot_percent: float
    settling_time: float
    settled: bool
    steady_state_error: float
    duty_min_percent: float
    duty_max_percent: float
    saturation_percent: float
    step_info: StepInfo | None
    counters: dict[str, int]
    predictor: str
    series: str | None
    delay: str
    loss: float
    setpoint: float
    duration: float
    seed: int
    t: np.ndarray
    y: np.ndarray
    r: np.ndarray
    duty_percent: np.ndarray
    rtt: np.ndarray
    tm: np.ndarray
    def to_dict(self) -> dict[str, Any]: ...

class MonteCarlo:
    runs: int
    threads: int
    predictor: str
    delay: str
    stable_share: float
    oscillating_share: float
    iae: dict[str, float | int | None]
    ise: dict[str, float | int | None]
    overshoot_percent: dict[str, float | int | None]
    settling_time: dict[str, float | int | None]
    steady_state_error: dict[str, float | int | None]
    duty_min_percent: dict[str, float | int | None]
    duty_max_percent: dict[str, float | int | None]
    saturation_percent: dict[str, float | int | None]
    step_info: dict[str, Any]
    per_run: dict[str, np.ndarray]
    def to_dict(self) -> dict[str, Any]: ...

def scenarios() -> list[str]: ...
# options: the keys of lib/sim's option table (predictor, series, tm, tm_min, tm_max, tm_initial, delay, loss,
# duplicate, setpoint, duration, seed, settling_band, threads, noise, fractional); see help(wncs.sim.simulate).
def simulate(system: SystemLike, scenario: str | None = None, *, allow_implausible: bool = False, **options: Any) -> Run: ...
def monte_carlo(
    system: SystemLike, runs: int, scenario: str | None = None, *, allow_implausible: bool = False, **options: Any
) -> MonteCarlo: ...
