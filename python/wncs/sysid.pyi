from typing import Any

import numpy as np
import numpy.typing as npt

class Fit:
    model: str
    K: float
    a: float
    theta: float
    offset: float
    std_errors: dict[str, float]
    estimation: dict[str, float]
    validation: dict[str, float] | None
    status: str
    termination: str
    evaluations: int
    local_searches: int
    yhat: np.ndarray
    def num(self) -> np.ndarray: ...
    def den(self) -> np.ndarray: ...
    def to_dict(self) -> dict[str, Any]: ...

# options: model ("first-order", "first-order-delay"), no_offset, initial ("rest", "steady"), algorithm
# ("lbfgs", "bobyqa"), restarts, max_evaluations; see help(wncs.sysid.fit).
# estimate, validate: time windows (start, stop) [s] or "START:STOP" (the CLI's --estimate, --validate).
def fit(
    t: npt.ArrayLike, u: npt.ArrayLike, y: npt.ArrayLike, *, estimate: tuple[float, float] | str | None = None,
    validate: tuple[float, float] | str | None = None, **options: Any
) -> Fit: ...
