from os import PathLike
from typing import Any, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import SystemLike

class Series:
    name: str
    num: np.ndarray  # ascending in x = s tau
    den: np.ndarray
    poles: list[complex]
    zeros: list[complex]
    stability: str
    dc_gain: float
    all_pass: bool
    def step_response(self, tau: float, t: npt.ArrayLike) -> np.ndarray: ...
    def to_dict(self) -> dict[str, Any]: ...

def series(name: str, system: SystemLike | None = None) -> Series: ...
def series_names(system: SystemLike | None = None) -> list[str]: ...
def pade(m: int, n: int) -> Series: ...

class Ise:
    value: float | None
    horizon: float
    reason: str
    finite_value: float | None
    finite_horizon: float
    head: float
    lyapunov_residual: float
    stability: str
    def to_dict(self) -> dict[str, Any]: ...

def ise(
    series: Series | str, tau: float, *, horizon: float | str | None = None, fallback_horizon: float = 20.0,
    system: SystemLike | None = None
) -> Ise: ...

class CompareCell:
    tau: float
    ise: Ise
    paper: float | None
    ratio: float | None
    def to_dict(self) -> dict[str, Any]: ...

class CompareRow:
    series: Series
    cells: list[CompareCell]
    average: float | None
    average_finite: float | None
    paper_average: float | None
    rank: int
    paper_rank: int | None
    wtau_5deg: float | None
    def to_dict(self) -> dict[str, Any]: ...

class Compare:
    taus: np.ndarray
    average_taus: np.ndarray
    rows: list[CompareRow]
    ranking_differs: bool
    def to_dict(self) -> dict[str, Any]: ...

def compare(
    system: SystemLike | None = None, *, tau: Sequence[float] = ..., series: Sequence[str] | str = ...,
    horizon: float | str = ..., fallback_horizon: float = ..., average_over: Sequence[float] = ...
) -> Compare: ...

class Fit:
    series: Series
    ise: float
    start_ise: float
    params: np.ndarray
    status: str
    evaluations: int
    restarts: int
    gradient_norm: float
    def to_dict(self) -> dict[str, Any]: ...

def fit(*, order: int = ..., general: str = ...) -> Fit: ...
