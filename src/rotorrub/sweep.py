"""Deprecated alias of :mod:`rotorrub.study.sweep` (use ``rotorrub.study.run_study``); removed in 0.5."""

import warnings

from .study.sweep import *  # noqa: F401,F403
from .study.sweep import run_study  # noqa: F401

warnings.warn("rotorrub.sweep is deprecated: import from rotorrub.study.sweep (rotorrub.study.run_study); the alias goes in 0.5",
              DeprecationWarning, stacklevel=2)
