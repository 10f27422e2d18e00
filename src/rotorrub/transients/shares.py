"""Attractor shares along a parameter: which attractor a disturbed rotor ends on, value by value (docs/shares.md).

At each value ``p_j`` of one model parameter (``along``, e.g. ``speed``) the
same ``n`` starts, drawn once from a stated **disturbance set**
(:class:`Disturbance`: a box or a ball in chosen state coordinates, seeded),
are labelled by the attractor they reach, and the attractors are **matched**
from one value to the next by their features, as Attractors.jl's global
continuation (``AttractorSeedContinueMatch``) does:

1. **Reference attractors** at ``p_j``: the synchronous no-contact state
   where that solution exists (``ζ > 0``, ``|A| + |Z_g| < 1``, docs/model.md
   §4), the rest state, one Poincaré point of each attractor found at
   ``p_{j−1}`` (the *seeds*: an attractor that persists is found again from
   its old position), and the first ``n_reference`` draws are run for the
   full ``settings.periods`` and grouped with the multi-start rule
   (:func:`rotorrub.study.segment.label_attractors`).
2. **Every draw** is run with early stopping
   (:func:`rotorrub.transients.early_stop.settle`, the basin map's capture of
   a reference attractor) and labelled in draw order
   (:func:`rotorrub.transients.basins.assign_labels`); a start that never
   settles runs the full length and may reveal a new attractor. Where the
   no-contact solution exists it is the only motion without contact (the
   linear steady state is unique), so a full-length run without contact in
   its kept window is counted on it even while its free vibration is still
   decaying (at high speed, ``ζ = 0.01``, 1000 periods do not bring it within
   the 1 % label tolerance, and such runs would otherwise split into
   spurious "attractors").
3. **Features** of each attractor ``A`` from one full-length run of its first
   start: motion class, whirl direction ``sign ψ̄`` (the mean whirl speed),
   ``r_min``, ``r_max`` and the dominant signed frequency ``f`` of the full
   spectrum of ``Z = φy − iφx`` (``+`` forward, ``−`` backward).
4. **Matching** (:func:`match_attractors`) of the attractors at ``p_j`` to the
   tracks alive at ``p_{j−1}``: a pair is admissible when motion class and
   whirl direction agree, and its distance

       d = max(|Δr_min|, |Δr_max|) / max(1, r_max)
           + min(|Δf| / max(1, |f|), |Δ(f/Ω̂)|)

   (the old attractor's ``r_max`` and ``f``; the frequency term is the
   smaller of the change of the frequency and of its order ``f/Ω̂``, so a
   synchronous line that follows the spin and a whirl near a natural
   frequency both continue) is at most ``match_tol``;
   admissible pairs are taken greedily by increasing ``d`` (ties: lower old,
   then new label), each side at most once. An unmatched attractor at ``p_j``
   starts a new track (a new label); a track without a match at ``p_j`` ends
   and its label is never reused.
5. **Shares** ``n_k / n_ok`` over the successful starts, with the Wilson score
   interval at 95 % (:func:`rotorrub.transients.basins.wilson_interval`).

Every start's result depends only on the start, the value and the reference
attractors, which are fixed before the draws run: the numbers are the same to
the last bit for any number of workers.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.parameters import MODEL_FIELDS, ParameterError, RotorParameters, SimulationSettings
from ..model.parameters import as_parameters, as_settings
from ..solver.simulate import run_point
from ..vocabulary import Motion, PointStatus
from .basin_map import _json_ready, wilson_interval
from .basins import assign_labels
from .starts import _summary
from .disturbance import COORDINATES, DEFAULT_DISTURBANCE, MAX_DRAWS, MAX_VALUES, Disturbance, parse_along
from .early_stop import Attractor, References, linear_modes, synchronous_state

# ---------------------------------------------------------------- one value


def _features(resp, motion: int) -> dict[str, Any]:
    """Whirl direction (``sign ψ̄``) and dominant signed frequency of a full-length response (module docstring, 3)."""
    from ..analysis.motion import whirl_speed
    from ..analysis.spectrum import find_peaks, full_spectrum

    ws = whirl_speed(resp) if resp.ok else math.nan
    peaks = find_peaks(full_spectrum(resp, detrend=True), n=1) if resp.ok else []
    return {"motion": int(motion), "whirl": int(np.sign(ws)) if math.isfinite(ws) else 0,
            "frequency": float(peaks[0]["frequency"]) if peaks else math.nan}


def _full_run(params, settings, x0):
    """One full-length run (a worker's task: picklable, one BLAS thread)."""
    from ..study.sweep import single_threaded_blas

    with single_threaded_blas():
        return run_point(params, settings, x0)


def _full_runs(params, settings, starts, workers) -> list:
    """Full-length runs of ``starts``, in order: on the shared worker processes, or here (``workers=0``)."""
    from ..study.backends import shared_pool

    pool = None
    if workers != 0 and len(starts) > 1:
        from ..solver.warmup import prepare
        from .execute import _default_workers

        prepare(["trajectory"])  # the kernel cache is written here, once
        pool = shared_pool(_default_workers() if workers is None else int(workers))
    if pool is None:
        return [run_point(params, settings, x0) for x0 in starts]
    return list(pool.map(_full_run, *zip(*[(params, settings, x0) for x0 in starts])))


def _references(params, settings, starts, attractor_tol, linear: bool, workers=0):
    """Reference attractors from full-length runs of ``starts`` (module docstring, 1) and each one's first run.

    ``linear``: ``starts[0]`` is the synchronous no-contact state, and every
    other run without contact is counted on its attractor (step 2).
    """
    from ..study.segment import label_attractors

    runs = _full_runs(params, settings, starts, workers)
    summaries = [_summary(res) for res in runs]
    if linear and summaries[0]["motion"] == int(Motion.NO_CONTACT):
        for s in summaries[1:]:
            if s["motion"] == int(Motion.NO_CONTACT):
                s.update({key: summaries[0][key] for key in ("r_min", "r_max", "periodicity")})
    labels, count = label_attractors(summaries, attractor_tol)
    attractors, first = [], []
    for k in range(count):
        i = int(np.nonzero(labels == k)[0][0])
        s = summaries[i]
        attractors.append(Attractor(k, Motion(s["motion"]), s["periodicity"], s["r_min"], s["r_max"],
                                    np.array(runs[i].poincare, dtype=np.float64)))
        first.append(runs[i])
    return attractors, first


def value_shares(params: RotorParameters, settings: SimulationSettings, draws: np.ndarray, seeds=(), *,
                 early_stop: bool = True, n_reference: int = 4, attractor_tol: float = 0.01,
                 capture_tol: float = 0.05, block: int = 25, settle_periods: int = 100, workers=None,
                 chunk: int = 16) -> dict[str, Any]:
    """Label ``draws`` ``(n, 4)`` at one operating point (module docstring, steps 1–3).

    ``seeds``: extra reference starts (points on the previous value's
    attractors). Returns ``{"labels" (n,), "attractors": [Attractor], "features": [dict],
    "early_stopped", "periods", "status", "reference_s", "compute_s", "startup_s"}``.
    """
    from .execute import execute_starts

    t0 = time.perf_counter()
    a, zg, _, _ = linear_modes(params)
    linear = abs(a) + abs(zg) < 1.0 and params.zeta > 0.0  # the no-contact steady state exists (docs/model.md §4)
    ref_starts = [np.asarray(synchronous_state(params))] if linear else []
    ref_starts.append(np.asarray(settings.x0, dtype=float))
    ref_starts += [np.asarray(s, dtype=float) for s in seeds]
    ref_starts += list(draws[: min(n_reference, draws.shape[0])])
    attractors, first = _references(params, settings, ref_starts, attractor_tol, linear, workers)
    references = References.build(attractors, capture_tol)
    t_ref = time.perf_counter() - t0
    task = {"params": params, "settings": settings, "references": references, "early_stop": bool(early_stop),
            "block": int(block), "settle_periods": int(settle_periods)}
    res, info = execute_starts(task, draws, workers, None, int(chunk), False)
    if linear and attractors[0].motion == Motion.NO_CONTACT:  # a full-length run without contact is on its way to the one no-contact attractor (step 2)
        late = (res["motion"] == int(Motion.NO_CONTACT)) & (res["settled"] < 0) & (res["status"] == PointStatus.OK)
        res["r_min"][late], res["r_max"][late] = attractors[0].r_min, attractors[0].r_max
        res["periodicity"][late] = attractors[0].periodicity
    labels, all_attractors = assign_labels(res, attractors, attractor_tol)
    features = [_features(run, att.motion) for run, att in zip(first, attractors)]
    points = [run.poincare[-1].copy() for run in first]
    new = all_attractors[len(attractors):]  # new ones: one full-length run of their first start
    for att, run in zip(new, _full_runs(params, settings, [draws[int(np.nonzero(labels == a.label)[0][0])]
                                                           for a in new], workers)):
        features.append(_features(run, att.motion))
        points.append(run.poincare[-1].copy() if run.ok else np.zeros(4))
    for f, att in zip(features, all_attractors):
        f.update(r_min=float(att.r_min), r_max=float(att.r_max), periodicity=att.periodicity,
                 speed=float(params.speed))
    return {"labels": labels, "attractors": all_attractors, "features": features, "points": points,
            "early_stopped": res["settled"] >= 0, "periods": res["periods"],
            "status": res["status"], "reference_s": t_ref, "compute_s": info["compute_s"],
            "startup_s": info["startup_s"], "backend": info["backend"], "workers": info["workers"]}


# ---------------------------------------------------------------- matching


def feature_distance(old: dict, new: dict) -> float:
    """``d`` of the module docstring (step 4); ``inf`` when motion class or whirl direction differ."""
    if old["motion"] != new["motion"] or old["whirl"] != new["whirl"]:
        return math.inf
    scale = max(1.0, abs(old["r_max"]))
    d = max(abs(new["r_min"] - old["r_min"]), abs(new["r_max"] - old["r_max"])) / scale
    fo, fn = old["frequency"], new["frequency"]
    if math.isfinite(fo) and math.isfinite(fn):
        d += min(abs(fn - fo) / max(1.0, abs(fo)), abs(fn / new["speed"] - fo / old["speed"]))
    elif math.isfinite(fo) != math.isfinite(fn):
        return math.inf
    return d


def match_attractors(old: list[dict], new: list[dict], tol: float) -> dict[int, int]:
    """Greedy matching ``{new index: old index}`` by increasing :func:`feature_distance` ≤ ``tol`` (step 4)."""
    pairs = sorted((feature_distance(o, n), i, j) for i, o in enumerate(old) for j, n in enumerate(new))
    used_old, out = set(), {}
    for d, i, j in pairs:
        if d > tol:
            break
        if i in used_old or j in out:
            continue
        used_old.add(i)
        out[j] = i
    return out


# ---------------------------------------------------------------- along a parameter


@dataclass
class AttractorShares:
    """Shares of the attractors along ``along`` = ``values``.

    ``labels`` ``(n_values, n)``: the global (matched) label of each draw at
    each value (−1: failed); ``tracks``: per global label its features at each
    value where it exists; ``counts`` ``(n_values, n_labels)``;
    ``early_stopped``/``periods`` ``(n_values, n)``; ``timing`` in seconds.
    """

    params: RotorParameters
    settings: SimulationSettings
    along: str
    values: np.ndarray
    disturbance: Disturbance | None
    seed: int | None
    draws: np.ndarray
    labels: np.ndarray
    tracks: list
    early_stopped: np.ndarray
    periods: np.ndarray
    match_tol: float
    attractor_tol: float
    capture_tol: float
    timing: dict = field(default_factory=dict)
    typed: dict | None = None  # the values as typed, with their unit (``--machine``): {"unit", "values"}

    def point(self) -> dict[str, Any]:
        """The operating point's values (the built-in rotor's fields, or a model's ``describe()``)."""
        p = self.params
        return p.to_dict() if hasattr(p, "to_dict") else p.describe()

    @property
    def counts(self) -> np.ndarray:
        return np.stack([np.bincount(row[row >= 0], minlength=len(self.tracks)) for row in self.labels])

    @property
    def n_ok(self) -> np.ndarray:
        return np.sum(self.labels >= 0, axis=1)

    def shares(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(share, low, high)``, each ``(n_values, n_labels)``: ``n_k/n_ok`` and its Wilson 95 % interval."""
        counts, n = self.counts, self.n_ok
        share = np.where(n[:, None] > 0, counts / np.maximum(n, 1)[:, None], np.nan)
        bounds = np.array([[wilson_interval(int(k), int(m)) for k in row] for row, m in zip(counts, n)])
        bounds = bounds.reshape(counts.shape + (2,))
        return share, bounds[..., 0], bounds[..., 1]

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of ``rotorrub shares --json`` (non-finite numbers as ``None``)."""
        share, low, high = self.shares()
        counts = self.counts
        return _json_ready({
            "along": self.along, "values": self.values.tolist(), "n": int(self.draws.shape[0]),
            "disturbance": self.disturbance.text() if self.disturbance else "given starts", "seed": self.seed,
            "attractors": [{"label": k, "motion": Motion(t["motion"]).label,
                            "whirl": {1: "forward", -1: "backward"}.get(t["whirl"], "none"),
                            "first": t["values"][0], "last": t["values"][-1],
                            "exists": [j in t["index"] for j in range(self.values.size)],
                            "share": share[:, k].tolist(), "share_low": low[:, k].tolist(),
                            "share_high": high[:, k].tolist(), "count": counts[:, k].tolist(),
                            "features": t["features"]} for k, t in enumerate(self.tracks)],
            "failed": (self.draws.shape[0] - self.n_ok).tolist(),
            "early_stopped": np.mean(self.early_stopped, axis=1).tolist(),
            "mean_periods": np.mean(self.periods, axis=1).tolist(),
            "params": self.point(), "match_tol": self.match_tol, "timing": self.timing,
            **({"values_typed": self.typed} if self.typed else {}),
        })

    def to_dataset(self):
        """The shares as an :class:`xarray.Dataset` over ``(along, attractor)`` and the draws over ``(along, start)``."""
        import json

        import xarray as xr

        share, low, high = self.shares()
        k = len(self.tracks)
        exists = np.zeros((self.values.size, k), dtype=bool)
        for lab, t in enumerate(self.tracks):
            exists[t["index"], lab] = True
        return xr.Dataset(
            {
                "share": ((self.along, "attractor"), share, {"long_name": "share of the disturbance set"}),
                "share_low": ((self.along, "attractor"), low, {"long_name": "Wilson 95% lower bound"}),
                "share_high": ((self.along, "attractor"), high, {"long_name": "Wilson 95% upper bound"}),
                "count": ((self.along, "attractor"), self.counts),
                "exists": ((self.along, "attractor"), exists, {"long_name": "found at this value"}),
                "attractor_motion": ("attractor", np.array([t["motion"] for t in self.tracks], dtype=np.int8),
                                     {"flag_values": [int(m) for m in Motion],
                                      "flag_meanings": " ".join(Motion.labels())}),
                "attractor_whirl": ("attractor", np.array([t["whirl"] for t in self.tracks], dtype=np.int8),
                                    {"long_name": "whirl direction", "flag_values": [-1, 0, 1],
                                     "flag_meanings": "backward none forward"}),
                "label": ((self.along, "start"), self.labels, {"flag_note": "-1: failed start"}),
                "early_stopped": ((self.along, "start"), self.early_stopped),
                "periods": ((self.along, "start"), self.periods, {"units": "1"}),
                "initial_state": (("start", "state"), self.draws,
                                  {"long_name": "initial state (phi_x, phi_y, phi_x', phi_y')"}),
            },
            coords={self.along: self.values, "attractor": np.arange(k), "start": np.arange(self.draws.shape[0])},
            attrs={"kind": "attractor_shares", "params": json.dumps(_json_ready(self.point())),
                   "settings": json.dumps(self.settings.to_dict()),
                   "disturbance": self.disturbance.text() if self.disturbance else "given starts",
                   "seed": -1 if self.seed is None else int(self.seed), "match_tol": self.match_tol,
                   "attractor_tol": self.attractor_tol, "capture_tol": self.capture_tol},
        )


    def save(self, path) -> None:
        """Write the shares to ``FILE.nc`` (:meth:`to_dataset`, netCDF 3 by SciPy) or ``FILE.json`` (:meth:`to_dict`)."""
        import json
        from pathlib import Path

        path = Path(path)
        if path.suffix == ".json":
            path.write_text(json.dumps(self.to_dict(), allow_nan=False))
            return
        ds = self.to_dataset()
        for name, var in ds.variables.items():  # netCDF 3 has no bool and no 64-bit integers
            if var.dtype == bool or var.dtype == np.int64:
                ds[name] = var.astype(np.int32)
        ds.to_netcdf(path, engine="scipy")


def track_attractors(values, n: int, compute, match_tol: float):
    """Label ``n`` starts at every value and match the attractors from one value to the next (steps 4–5).

    ``compute(j, seeds)`` labels the starts at ``values[j]`` (the dict of
    :func:`value_shares`; ``seeds``: a point on each attractor of the previous
    value). Returns ``(labels, early_stopped, periods, tracks, timing)`` with global labels.
    """
    labels = np.full((len(values), n), -1, dtype=np.int16)
    early = np.zeros(labels.shape, dtype=bool)
    periods = np.zeros(labels.shape, dtype=np.int32)
    tracks: list[dict] = []
    alive: list[int] = []  # global labels of the tracks found at the previous value
    seeds: list[np.ndarray] = []
    timing = {"reference_s": 0.0, "compute_s": 0.0, "startup_s": 0.0}
    for j in range(len(values)):
        out = compute(j, seeds)
        for key in ("reference_s", "compute_s", "startup_s"):
            timing[key] += out[key]
        timing.update(backend=out["backend"], workers=out["workers"])
        feats = out["features"]
        matched = match_attractors([tracks[g]["features"][-1] for g in alive], feats, match_tol)
        glob = []
        for local, f in enumerate(feats):
            if local in matched:
                g = alive[matched[local]]
            else:
                g = len(tracks)
                tracks.append({"motion": f["motion"], "whirl": f["whirl"], "index": [], "values": [],
                               "features": []})
            tracks[g]["index"].append(j)
            tracks[g]["values"].append(float(values[j]))
            tracks[g]["features"].append(f)
            glob.append(g)
        lab = out["labels"]
        labels[j] = np.where(lab >= 0, np.asarray(glob, dtype=np.int16)[np.maximum(lab, 0)], -1)
        early[j], periods[j] = out["early_stopped"], out["periods"]
        alive = glob  # every attractor found here, reached by a draw or by a reference start only
        seeds = out["points"]
    return labels, early, periods, tracks, timing


def _check_number(name, value, low=0.0):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= low:
        raise ParameterError(name, f"got {value!r}; allowed: a finite number > {low:g}")


def _check_count(name, value, low=1, high=MAX_DRAWS):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise ParameterError(name, f"got {value!r}; allowed: an integer from {low} to {high}")


def attractor_shares(params, along: str = "speed", values=(), n: int = 200, disturbance=DEFAULT_DISTURBANCE,
                     seed: int = 1, settings: SimulationSettings | None = None, *, starts=None,
                     early_stop: bool = True, match_tol: float = 0.5, n_reference: int = 4,
                     attractor_tol: float = 0.01, capture_tol: float = 0.05, workers: int | None = None,
                     chunk: int = 16) -> AttractorShares:
    """Attractor shares of ``n`` seeded draws from ``disturbance`` at each of ``values`` of ``along`` (module docstring).

    ``params``: the operating point (its ``along`` field is replaced by each
    value); ``disturbance``: a :class:`Disturbance` or its text;
    ``starts``: explicit initial states ``(n, 4)`` instead of draws;
    ``workers``: local processes (default every core, 0: this process).

    >>> sh = attractor_shares(RotorParameters(speed=3.0, e=0.353, mu=0.1), "speed", [3.0, 3.39], n=100)  # doctest: +SKIP
    >>> sh.shares()[0]                                                                                   # doctest: +SKIP
    """
    params = as_parameters(params)
    settings = SimulationSettings() if settings is None else as_settings(settings)
    if along not in MODEL_FIELDS or along == "speed_rate":
        raise ParameterError("along", f"got {along!r}; allowed: one of {', '.join(f for f in MODEL_FIELDS if f != 'speed_rate')}")
    values = np.asarray(values, dtype=float).ravel()
    if values.size < 1 or values.size > MAX_VALUES or not np.all(np.isfinite(values)):
        raise ParameterError("values", f"got {values.size} values; allowed: 1 to {MAX_VALUES} finite numbers")
    if params.speed_rate != 0.0:
        raise ParameterError("speed_rate", f"got {params.speed_rate!r}; allowed: 0 (shares are taken at constant speed)")
    point = [params.replace(**{along: float(v)}) for v in values]  # every value checked before any work
    for name, value in (("match_tol", match_tol), ("attractor_tol", attractor_tol), ("capture_tol", capture_tol)):
        _check_number(name, value)
    _check_count("n_reference", n_reference, 0)
    _check_count("chunk", chunk)
    if workers is not None:
        _check_count("workers", workers, 0, 4096)
    if starts is None:
        _check_count("n", n)
        _check_count("seed", seed, 0, 2**63 - 1)
        disturbance = disturbance if isinstance(disturbance, Disturbance) else Disturbance.parse(disturbance)
        draws = disturbance.draw(int(n), int(seed))
    else:
        draws = np.asarray(starts, dtype=float)
        if draws.ndim != 2 or draws.shape[1] != 4 or draws.shape[0] < 1 or not np.all(np.isfinite(draws)):
            raise ParameterError("starts", f"got shape {draws.shape}; allowed: finite initial states (n, 4)")
        disturbance, seed = None, None
    from ..study.backends import shared_workers

    t0 = time.perf_counter()

    def compute(j, seeds):
        return value_shares(point[j], settings, draws, seeds, early_stop=early_stop, n_reference=n_reference,
                            attractor_tol=attractor_tol, capture_tol=capture_tol, workers=workers, chunk=chunk)

    with shared_workers():  # one set of worker processes for every value
        labels, early, periods, tracks, timing = track_attractors(values, draws.shape[0], compute, match_tol)
    timing["total_s"] = time.perf_counter() - t0
    return AttractorShares(params=params, settings=settings, along=along, values=values, disturbance=disturbance,
                           seed=seed, draws=draws, labels=labels, tracks=tracks, early_stopped=early,
                           periods=periods, match_tol=float(match_tol), attractor_tol=float(attractor_tol),
                           capture_tol=float(capture_tol), timing=timing)


OUT_SUFFIXES = (".nc", ".json")


def run_shares(options: dict[str, Any], along: str, *, n: int = 200, disturbance: str = DEFAULT_DISTURBANCE,
               seed: int = 1, match_tol: float = 0.5, early_stop: bool = True, workers=None, out=None,
               machine=None) -> AttractorShares:
    """The one library call behind ``rotorrub shares``: validate everything (``out`` included), then compute.

    ``options``: the operating point's fields and settings as typed (``speed``
    may be left out when it is the ``along`` parameter); ``along``: ``NAME=START:STOP:STEP``.
    ``machine``: a machine file (docs/units.md); ``--along speed=1500:3000:500 rpm`` then takes
    a speed unit and every value is made nondimensional by the machine.
    The caller writes ``out`` with :meth:`AttractorShares.save` (and draws the figure).
    """
    from ..model.parameters import split_options

    model_opts, settings_opts = split_options(options)
    if machine is not None:
        params, name, values, typed = _machine_along(machine, model_opts, along)
    else:
        name, values = parse_along(along)
        typed = None
        if name in model_opts:
            raise ParameterError(name, f"given and varied by --along {along!r}; allowed: one of the two")
        model_opts[name] = float(values[0])
        if "speed" not in model_opts:
            raise ParameterError("speed", "required when --along varies another parameter; allowed: a finite "
                                          "number > 0")
        params = RotorParameters(**model_opts)
    settings = SimulationSettings(**settings_opts)
    if out is not None and not str(out).endswith(OUT_SUFFIXES):
        raise ParameterError("out", f"got {str(out)!r}; allowed: a file ending in {', '.join(OUT_SUFFIXES)} "
                                    "(the Zarr store comes with rotorrub.store)")
    result = attractor_shares(params, name, values, n=n, disturbance=disturbance, seed=seed, settings=settings,
                              early_stop=early_stop, match_tol=match_tol, workers=workers)
    result.typed = typed
    return result


def _machine_along(machine, model_opts: dict, along: str):
    """``(params, name, nondimensional values, typed values)`` of ``--along`` with a machine file."""
    from ..model.machine import fixed_by, load_machine, machine_parameters

    rotor = load_machine(machine)
    name, _, spec = str(along).partition("=")
    name = name.strip()
    if name in fixed_by(rotor) - {"speed"}:
        raise ParameterError("along", f"got {name!r}: the machine fixes it; allowed: speed or a parameter the "
                                      "machine leaves free (mu, v_min, ...)")
    speed = model_opts.pop("speed", None)
    if name == "speed":
        if speed is not None:
            raise ParameterError("speed", f"given and varied by --along {along!r}; allowed: one of the two")
        numbers, _, unit = spec.strip().partition(" ")
        if not unit.strip():
            raise ParameterError("along", f"got {along!r}; allowed with --machine: speed=START:STOP:STEP UNIT, "
                                          "e.g. speed=1500:3000:500 rpm")
        _, raw = parse_along(f"speed={numbers}")
        values = np.array([machine_parameters(rotor, speed=f"{float(v)!r} {unit.strip()}", **model_opts).speed
                           for v in raw])
        params = machine_parameters(rotor, speed=f"{float(raw[0])!r} {unit.strip()}", **model_opts)
        return params, name, values, {"unit": unit.strip(), "values": raw.tolist()}
    name, values = parse_along(along)
    if name in model_opts:
        raise ParameterError(name, f"given and varied by --along {along!r}; allowed: one of the two")
    params = machine_parameters(rotor, speed=speed, **model_opts).replace(**{name: float(values[0])})
    return params, name, values, None


__all__ = ["COORDINATES", "DEFAULT_DISTURBANCE", "AttractorShares", "Disturbance", "attractor_shares",
           "feature_distance", "match_attractors", "parse_along", "run_shares", "track_attractors", "value_shares"]
