"""Compatibility alias: this module moved to :mod:`rotorrub.analysis.lyapunov` (use ``rotorrub.analysis.lyapunov_spectrum``)."""

from .analysis.lyapunov import *  # noqa: F401,F403
from .analysis.lyapunov import lyapunov_spectrum  # noqa: F401
