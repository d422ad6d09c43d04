from typing import Any, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import SystemLike

class Dde:
    def __init__(self, A0: npt.ArrayLike, A: Sequence[npt.ArrayLike], delays: npt.ArrayLike) -> None: ...
    @property
    def A0(self) -> np.ndarray: ...
    @property
    def A(self) -> list[np.ndarray]: ...
    @property
    def delays(self) -> np.ndarray: ...

class Root:
    s: complex
    re: float
    im: float
    multiplicity: int
    residual: float
    newton_iterations: int
    def to_dict(self) -> dict[str, Any]: ...

class Roots:
    tau: float
    roots: list[Root]
    verdict: str  # "stable", "marginal" or "unstable"
    rightmost: float
    reason: str
    order: int
    path: str
    converged: bool
    count: int
    found: int
    exhausted: bool
    note: str
    axis_tolerance: float
    axis_tolerance_unit: float
    def to_dict(self) -> dict[str, Any]: ...

class SweepPoint:
    tau: float
    roots: list[Root]
    branch: list[int]
    converged: bool
    def to_dict(self) -> dict[str, Any]: ...

class Sweep:
    taus: np.ndarray
    points: list[SweepPoint]
    order: int
    branches: int
    converged: bool
    def to_dict(self) -> dict[str, Any]: ...

class Crossing:
    tau: float
    omega: float
    direction: str  # "destabilizing" or "stabilizing"
    re_dsdtau: float
    residual: float
    def to_dict(self) -> dict[str, Any]: ...

class SampledLoopMargin:
    max_stable_delay_samples: int
    tau_crit: float
    limited: bool
    def to_dict(self) -> dict[str, Any]: ...

class CriticalDelay:
    tau_crit: float | None
    omega: float | None
    stable_at_zero: bool
    rightmost_at_zero: float
    crossings: list[Crossing]
    omegas: np.ndarray
    max_tau: float
    crossings_truncated: bool
    method: str
    paper_tau_crit: float | None
    sampled_loop: SampledLoopMargin | None
    sampled_note: str
    def to_dict(self) -> dict[str, Any]: ...

Analysed = Union[SystemLike, Dde]

def rightmost_roots(
    system: Analysed, *, tau: float | str | None = ..., count: int = ..., order: int = ..., method: str = ...,
    model: str = ...
) -> Roots: ...
def sweep(
    system: Analysed, taus: Sequence[float] | np.ndarray, *, count: int = ..., order: int = ..., method: str = ...,
    threads: int = ..., model: str = ...
) -> Sweep: ...
def critical_delay(system: Analysed, *, max_tau: float | str | None = ..., model: str = ...) -> CriticalDelay: ...
def crossings(system: Analysed, *, max_tau: float | str | None = ..., model: str = ...) -> list[Crossing]: ...
