"""Social Spider Optimization (Cuevas et al., 2013) for box-constrained minimisation.

The optimizer knows only a cost function; see :func:`minimize`.

Examples
--------
>>> import sso
>>> res = sso.minimize(lambda x: float((x**2).sum()), [(-5.0, 5.0)] * 2, seed=0)
>>> bool(res.fun < 0.1)
True
"""

from ._minimize import minimize
from ._result import IntermediateResult, SSOHistory, SSOResult

__all__ = ["IntermediateResult", "SSOHistory", "SSOResult", "minimize"]
