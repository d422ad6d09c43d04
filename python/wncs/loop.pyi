from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

from . import Duration, SystemLike

class DelayPoint:
    d: int
    tau: float
    tm: float
    spectral_radius: float
    stable: bool
    poles: np.ndarray  # complex, decreasing modulus
    poles_at_rest: np.ndarray
    def to_dict(self) -> dict[str, Any]: ...

class ConstantLoop:
    predictor: str
    series: str | None
    T: float
    tm: float | None
    tm_error: float | None
    delays: list[DelayPoint]
    spectral_radius: np.ndarray
    max_stable_delay_samples: int
    max_stable_delay: float
    limited: bool
    search_max: int
    map: dict[str, np.ndarray] | None  # d, tm, spectral_radius[d, tm]
    tm_interval: list[dict[str, Any]] | None
    def to_dict(self) -> dict[str, Any]: ...

class JumpLoop:
    predictor: str
    series: str | None
    delay: str
    round_trip: dict[str, Any]  # d, p, method[, channel]
    ms_spectral_radius: float
    ms_stable: bool
    decay_rate: float | None
    cost: float | None
    cost_parts: dict[str, float | None]
    cost_weights: float
    setpoint: float
    noise: float
    startup: dict[str, float] | None
    variance: dict[str, float | None]
    modes: int
    states: int
    method: str
    def to_dict(self) -> dict[str, Any]: ...

class ClosedLoop:
    d: int
    tm: float
    A: np.ndarray
    B: np.ndarray
    Ce: np.ndarray
    Cu: np.ndarray
    Du: float
    yd_state: int
    at_rest: list[int]
    moving: np.ndarray
    def to_dict(self) -> dict[str, Any]: ...

def constant(
    system: SystemLike, delays: str | Sequence[int] = ..., *, predictor: str | None = None,
    series: str | None = None, tm: Duration | None = None, tm_error: Duration | None = None,
    tm_max: Duration | None = None, fractional: bool = False, model: str | None = None,
    search_max: int | None = None, map: bool = False, tm_range: npt.ArrayLike | None = None,
    allow_implausible: bool = False
) -> ConstantLoop: ...
def jump(
    system: SystemLike, delay: str, *, predictor: str | None = None, series: str | None = None,
    tm: Duration | None = None, tm_max: Duration | None = None, fractional: bool = False, model: str | None = None,
    noise: float | None = None, cost_weights: float | None = None, setpoint: float | None = None,
    tm_initial: Duration | None = None, no_startup: bool = False, allow_implausible: bool = False
) -> JumpLoop: ...
def closed_loop(
    system: SystemLike, d: int, *, predictor: str | None = None, series: str | None = None,
    tm: Duration | None = None, tm_error: Duration | None = None, tm_max: Duration | None = None,
    fractional: bool = False, model: str | None = None, buffer: int | None = None
) -> ClosedLoop: ...
