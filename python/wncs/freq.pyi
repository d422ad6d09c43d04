from typing import Any, Sequence

import numpy.typing as npt

from . import SystemLike

class LoopMargins:
    gain_margin: float | None
    gain_margin_db: float | None
    phase_crossover: float | None
    phase_margin: float | None
    gain_crossover: float | None
    delay_margin: float | None
    delay_margin_frequency: float | None
    delay_margin_samples: float | None
    all_gain_margins: list[tuple[float, float]]
    all_phase_margins: list[tuple[float, float]]
    all_delay_margins: list[tuple[float, float]]
    frequency_range: tuple[float, float]
    closed_loop_stable: bool | None
    T: float | None
    loop: str
    plant: str
    def to_dict(self) -> dict[str, Any]: ...

class Margins:
    continuous: LoopMargins
    sampled: LoopMargins
    def to_dict(self) -> dict[str, Any]: ...

def margins(system: SystemLike, model: str = ...) -> Margins: ...

class StepInfo:
    rise_time: float | None
    settling_time: float | None
    settling_min: float | None
    settling_max: float | None
    overshoot: float
    undershoot: float
    peak: float
    peak_time: float
    steady_state_value: float
    steady_state_error: float | None
    def to_dict(self) -> dict[str, Any]: ...

def step_info(
    t: npt.ArrayLike, y: npt.ArrayLike, *, settling_band: float = 0.02, rise_low: float = 0.1,
    rise_high: float = 0.9, y_final: float | None = None, y_init: float = 0.0, target: float | None = None,
    interpolate: bool = True
) -> StepInfo: ...
