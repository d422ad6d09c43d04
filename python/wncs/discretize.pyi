from typing import Any

import numpy as np

from . import SystemLike

class DiscreteTf:
    method: str
    T: float
    num: np.ndarray  # coefficients of z^-k
    den: np.ndarray  # coefficients of z^-k, den[0] = 1
    alpha: float | None
    prewarp: float | None
    def poles(self) -> list[complex]: ...
    def dc_gain(self) -> float: ...
    def __call__(self, z: complex) -> complex: ...
    def to_dict(self) -> dict[str, Any]: ...

def c2d(
    system: SystemLike, method: str = "zoh", *, T: float | str | None = None, prewarp: float | None = None,
    alpha: float | None = None
) -> DiscreteTf: ...
def methods() -> list[str]: ...

class Predictor:
    series: str
    T: float
    series_method: str
    plant_method: str
    series_num: np.ndarray
    series_den: np.ndarray
    gdm_num: list[np.ndarray]
    gdm_den: list[np.ndarray]
    ghat_num: np.ndarray
    ghat_den: np.ndarray
    num: list[np.ndarray]  # num[k]: the coefficient of z^-k, a polynomial in tau (ascending)
    den: list[np.ndarray]
    exact_num: list[str]
    exact_den: list[str]
    tau: float | None
    coefficients: tuple[np.ndarray, np.ndarray] | None
    def evaluate(self, tau: float) -> tuple[np.ndarray, np.ndarray]: ...
    def to_dict(self) -> dict[str, Any]: ...

def predictor(
    system: SystemLike, *, series: str = ..., series_method: str = ..., plant_method: str = ...,
    ghat_num: list[float] | None = ..., ghat_den: list[float] | None = ..., T: float | str | None = ...,
    tau: float | str | None = ...
) -> Predictor: ...
