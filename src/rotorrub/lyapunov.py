"""Deprecated alias of :mod:`rotorrub.analysis.lyapunov` (use ``rotorrub.analysis.lyapunov_spectrum``); removed in 0.5."""

import warnings

from .analysis.lyapunov import *  # noqa: F401,F403
from .analysis.lyapunov import lyapunov_spectrum  # noqa: F401

warnings.warn("rotorrub.lyapunov is deprecated: import from rotorrub.analysis.lyapunov (rotorrub.analysis.lyapunov_spectrum); the alias goes in 0.5",
              DeprecationWarning, stacklevel=2)
