# Type stubs of the wncs package (the extension wncs._wncs and its submodules).
from os import PathLike
from typing import Sequence, Union

import numpy as np
import numpy.typing as npt

from . import approx as approx
from . import design as design
from . import discretize as discretize
from . import freq as freq
from . import loop as loop
from . import sim as sim
from . import sysid as sysid
from . import tds as tds

__version__: str

Duration = Union[float, str]  # seconds, or a number with a unit: "20ms", "0.02s", "500us"

class System:
    def __init__(
        self,
        num: npt.ArrayLike,
        den: npt.ArrayLike,
        *,
        T: Duration,
        kp: float,
        ki: float,
        dead_time: Duration | None = None,
        i_thres: float | None = None,
        drive_min: float | None = None,
        drive_max: float | None = None,
        setpoint: float | None = None,
    ) -> None: ...
    @staticmethod
    def from_state_space(
        A: npt.ArrayLike,
        B: npt.ArrayLike,
        C: npt.ArrayLike,
        D: float = 0.0,
        *,
        T: Duration,
        kp: float,
        ki: float,
        dead_time: Duration | None = None,
        i_thres: float | None = None,
        drive_min: float | None = None,
        drive_max: float | None = None,
        setpoint: float | None = None,
    ) -> System: ...
    @staticmethod
    def from_file(path: Union[str, PathLike[str]]) -> System: ...
    @staticmethod
    def from_toml(text: str, source: str = "<string>") -> System: ...
    @staticmethod
    def paper() -> System: ...
    @property
    def num(self) -> np.ndarray: ...
    @property
    def den(self) -> np.ndarray: ...
    @property
    def dead_time(self) -> float: ...
    @property
    def T(self) -> float: ...
    @property
    def kp(self) -> float: ...
    @property
    def ki(self) -> float: ...
    @property
    def i_thres(self) -> float: ...
    @property
    def drive_min(self) -> float: ...
    @property
    def drive_max(self) -> float: ...
    @property
    def setpoint(self) -> float: ...
    @property
    def source(self) -> str: ...
    def poles(self) -> list[complex]: ...
    def zeros(self) -> list[complex]: ...

SystemLike = Union[System, str, PathLike[str]]
