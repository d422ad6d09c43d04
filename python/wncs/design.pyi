from typing import Any

from . import Duration, SystemLike

class GainFigures:
    kp: float
    ki: float
    margin_samples: int
    margin: float
    margin_limited: bool
    nominal_cost: float | None
    ms_spectral_radius: float | None
    ms_stable: bool | None
    cost: float | None
    abscissa: dict[str, Any] | None  # tau, value, root, residual, multiplicity
    objective: float | None
    check: dict[str, float]  # iae_median, overshoot_median, settling_median, stable_share
    def to_dict(self) -> dict[str, Any]: ...

class PiDesign:
    objective: str
    predictor: str
    series: str | None
    delay: str | None
    setpoint: float
    tau: float
    kp_max_drive: float
    ki_min_integral: float
    reference: GainFigures
    designed: GainFigures
    evaluations: int
    algorithm: str
    termination: str
    runs: int
    seed: int
    def to_dict(self) -> dict[str, Any]: ...

def tune_pi(
    system: SystemLike, *, objective: str | None = None, scenario: str | None = None, predictor: str | None = None,
    series: str | None = None, tm: Duration | None = None, tm_max: Duration | None = None, delay: str | None = None,
    kp_range: tuple[float, float] | None = None, ki_range: tuple[float, float] | None = None,
    cost_weights: float | None = None, cost_slack: float | None = None, setpoint: float | None = None,
    starts: int | None = None, max_evals: int | None = None, seed: int | None = None, runs: int | None = None,
    iae_runs: int | None = None, max_overshoot: float | None = None, tau: Duration | None = None
) -> PiDesign: ...
