"""Points another study has already computed: taken from its store instead of run again.

Two studies often share points: the paper's Fig. 5 study is Fig. 4a's
``μ = 0`` and ``0.1`` rows with a Lyapunov spectrum and the full spectrum
added. A point of study *A* is **the same run** as a point of a finished
study *B* when

* both are independent points of the built-in rotor (``rest``, from the same
  ``x0``: no continuation, no multi-start, no ``[model]``);
* their model parameters are equal (every field of
  :class:`~rotorrub.model.parameters.RotorParameters`, bit for bit) and so are
  the settings (:class:`~rotorrub.model.parameters.SimulationSettings`);
* *A*'s analyses are among *B*'s: the same ``motion`` and ``peaks``, a
  ``spectrum`` only on the same frequency axis, ``lyapunov`` only if *B* has it;
* *B*'s point is done and succeeded (a point that failed in an analysis *A*
  does not run is computed again).

Such a point is then a function of the same inputs through the same code
(:func:`rotorrub.analysis.pipeline.compute_point`), and its record is copied
from *B*'s verified store: every variable *A* stores is one *B* stores, with
one exception. The periodicity label ``chaotic`` needs the Lyapunov spectrum,
so when *B* has one and *A* does not, *A*'s label is computed again from *B*'s
stored Poincaré points without it
(:func:`rotorrub.analysis.motion.poincare_periodicity`). The copied record is
bit-identical to the one a run would store (``tests/study/test_reuse.py``
compares the two stores variable by variable), so reusing never changes a
study's results, only how long it takes.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..model.parameters import ParameterError
from ..vocabulary import PointStatus
from .plan import Segment, lines, pending_runs
from .segment import single_threaded_blas
from .spec import Study
from .store import variables


def reuse_refusal(study: Study, donor: Study, donor_version: str | None = None, donor_attrs=None) -> str | None:
    """Why no point of ``study`` can be taken from ``donor``'s store (module docstring); ``None`` when some may.

    ``donor_version``: the rotorrub version that wrote the donor's store (another version's points are not taken);
    ``donor_attrs``: its root attributes, whose ``model_identity`` (rotorrub.store.identity) must name the same
    model files, with the same bytes, and the same versions as this study's model.
    """
    from .. import __version__
    from ..store.identity import recorded
    from .layout import model_identity

    if donor_version is not None and donor_version != __version__:
        return f"the other study's store was written by rotorrub {donor_version} (this is {__version__})"
    theirs = recorded(donor_attrs or {})
    if theirs is not None:
        mine = model_identity(study)
        if (theirs.files, theirs.versions) != (mine.files, mine.versions):
            return f"the other study's model inputs differ ({theirs.difference(mine)})"
    for s, role in ((study, "the study"), (donor, "the other study")):
        if s.model is not None:
            return f"{role} has a [model] (only the built-in rotor's points are matched)"
        if s.initial.continuation or s.initial.multi_start:
            return f"{role}'s points depend on others ({s.initial.strategy})"
    if tuple(study.initial.x0) != tuple(donor.initial.x0):
        return "the start states differ"
    if study.settings != donor.settings:
        return "the settings differ"
    a, b = study.analysis, donor.analysis
    if a.motion != b.motion or (a.motion and a.peaks != b.peaks):
        return "the motion analyses differ"
    if a.spectrum and not (b.spectrum and np.array_equal(a.frequency, b.frequency)):
        return "the other study has no spectrum on the same axis"
    if a.lyapunov and not b.lyapunov:
        return "the other study has no Lyapunov spectrum"
    names = {v.name for v in variables(donor)}
    missing = [v.name for v in variables(study) if v.name not in names]
    if missing:
        return f"the other study does not store {', '.join(missing)}"
    return None


def _key(params) -> tuple:
    return tuple(sorted(params.to_dict().items()))


def _donor(item) -> tuple[Study, Any]:
    """``(study, dataset)`` of a donor: a store's path (verified and opened here) or the Dataset
    :func:`~rotorrub.study.store.open_results` returned for it, with its verification (the default;
    a Dataset is taken as it is)."""
    from .integrity import stored_study
    from .store import open_results

    if hasattr(item, "data_vars"):
        return stored_study(item.encoding.get("source", "the dataset"), {"attributes": dict(item.attrs)}), item
    return stored_study(item), open_results(item, dask=False)


def reuse_points(study: Study, store, donors: Sequence[Any]) -> int:
    """Copy into ``store`` (``study``'s, open for writing) every pending point a finished donor holds.

    ``donors``: paths of stores, each verified (:func:`rotorrub.study.store.open_results`)
    before anything is read from it, or Datasets that :func:`~rotorrub.study.store.open_results`
    returned (verified when opened). A donor's variables are read whole. Returns the number of
    points copied.
    """
    done = store.done()
    if study.line_dim is None or done.all():
        return 0
    copied = 0
    for item in donors:
        donor, ds = _donor(item)
        if reuse_refusal(study, donor, str(ds.attrs.get("rotorrub_version")), ds.attrs) is not None:
            continue
        donor_done = np.asarray(ds["done"].values, dtype=bool)
        status = np.asarray(ds["status"].values)
        where: dict[tuple, tuple[int, ...]] = {}
        for index in np.ndindex(*donor.shape):
            if donor_done[index] and status[index] == PointStatus.OK:
                try:
                    where[_key(donor.point_parameters(index))] = index
                except ParameterError:
                    continue
        if not where:
            continue
        values = {v.name: np.asarray(ds[v.name].values) for v in variables(study) if v.name != "done"}
        relabel = donor.analysis.lyapunov and not study.analysis.lyapunov and study.analysis.motion
        with single_threaded_blas():  # the relabelling's drift fit, as in every computed point
            copied += _copy(study, store, done, where, values, relabel)
        done = store.done()
    return copied


def _copy(study: Study, store, done: np.ndarray, where: dict, values: dict[str, np.ndarray], relabel: bool) -> int:
    """Write the pending points of ``study`` found in ``where`` (their donor index), run by run along each line."""
    ld = study.line_dim
    copied = 0
    for line in lines(study):
        found: dict[int, tuple[int, ...]] = {}
        for pos in range(study.shape[ld]):
            index = list(line)
            index[ld] = pos
            index = tuple(index)
            if done[index]:
                continue
            try:
                donor_index = where.get(_key(study.point_parameters(index)))
            except ParameterError:
                continue
            if donor_index is not None:
                found[pos] = donor_index
        if not found:
            continue
        mask = np.ones(study.shape[ld], dtype=bool)
        mask[list(found)] = False
        starts, stops = pending_runs(mask, study.batch)
        for a, b in zip(starts.tolist(), stops.tolist()):
            seg = Segment(line, ld, a, b, 0)
            records = [_record(study, values, found[pos], relabel) for pos in range(a, b)]
            store.write(seg.slab, {name: np.stack([r[name] for r in records]) for name in values})
            copied += b - a
    return copied


def _record(study: Study, values: dict[str, np.ndarray], donor_index: tuple[int, ...], relabel: bool) -> dict[str, Any]:
    """The donor's values at ``donor_index``; the periodicity labelled again without the Lyapunov spectrum."""
    record = {name: arr[donor_index] for name, arr in values.items()}
    if relabel:
        from ..analysis.motion import poincare_periodicity

        label = poincare_periodicity(record["poincare"], study.settings.rtol)["periodicity"]
        record["periodicity"] = np.asarray(label or "", dtype=object)
    return record


__all__ = ["reuse_points", "reuse_refusal"]
