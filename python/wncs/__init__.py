"""wncs: exact delay analyses of networked control loops, from Python.

A thin layer over the libraries of the wncs command-line tool (the same checks, messages and numbers):

    import wncs
    sys = wncs.System([4.159], [1, 3.888], T=0.02, kp=1.69, ki=0.1488)
    print(wncs.tds.critical_delay(sys).tau_crit)

Submodules: tds (rightmost roots, sweeps, critical delays), discretize (c2d, the predictor's coefficients),
freq (margins, step info), sim (simulate, Monte Carlo), loop (the sampled loop with its predictor under constant
and random round trips), design (PI tuning), approx (delay series, exact ISE, compare, fit), sysid (first-order
fit of logged data). Bad input raises ValueError with the CLI's message;
a computation that could not be done raises RuntimeError.
"""
import sys as _sys

from . import _wncs
from ._wncs import System, __version__, approx, design, discretize, freq, loop, sim, sysid, tds

__all__ = ["System", "__version__", "approx", "design", "discretize", "freq", "loop", "sim", "sysid", "tds"]

# `import wncs.tds` and `from wncs.sim import simulate` work as for a package's modules.
for _name in ("tds", "discretize", "freq", "sim", "approx", "sysid", "loop", "design"):
    _sys.modules[__name__ + "." + _name] = getattr(_wncs, _name)
del _name
