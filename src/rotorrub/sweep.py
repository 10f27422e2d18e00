"""Compatibility alias: this module moved to :mod:`rotorrub.study.sweep` (use ``rotorrub.study.run_study``)."""

from .study.sweep import *  # noqa: F401,F403
from .study.sweep import run_study  # noqa: F401
