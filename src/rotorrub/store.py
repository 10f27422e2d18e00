"""Compatibility alias: this module moved to :mod:`rotorrub.study.store` (use ``rotorrub.study.open_results``)."""

from .study.store import *  # noqa: F401,F403
from .study.store import open_results  # noqa: F401
