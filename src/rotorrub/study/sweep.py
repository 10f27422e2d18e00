"""Compatibility: the names of the former ``sweep`` module, now in single-concept modules.

* :mod:`rotorrub.study.plan` — segments and chains (:func:`plan`);
* :mod:`rotorrub.study.segment` — the points of a segment as store records
  (:func:`compute_segment`; each point by :func:`rotorrub.analysis.pipeline.compute_point`);
* :mod:`rotorrub.study.backends` — in-process, local processes, Dask, behind one interface;
* :mod:`rotorrub.study.execute` — the driver: :func:`execute`, :func:`run_study`.
"""

from .backends import BLAS_THREAD_VARIABLES, SweepError, default_workers, tune_allocator
from .execute import SweepStats, execute, run_study
from .plan import Segment, chain_direction, guided_size, plan
from .segment import (
    SegmentResult,
    check_analyses,
    compute_segment,
    label_attractors,
    multi_start_states,
    point_record,
    resample_spectrum,
    single_threaded_blas,
    warm_up,
)
from .store import StoreError

__all__ = [
    "BLAS_THREAD_VARIABLES",
    "Segment",
    "SegmentResult",
    "SweepError",
    "SweepStats",
    "StoreError",
    "chain_direction",
    "check_analyses",
    "compute_segment",
    "default_workers",
    "execute",
    "guided_size",
    "label_attractors",
    "multi_start_states",
    "plan",
    "point_record",
    "resample_spectrum",
    "run_study",
    "single_threaded_blas",
    "tune_allocator",
    "warm_up",
]
