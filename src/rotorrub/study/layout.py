"""The layout of a study's results store: its dimensions, variables, chunks, coordinates and attributes.

One xarray Dataset (:func:`template`): one dimension per swept parameter (the
study's ``[grid]`` order, values as coordinates), ``start`` for multi-start
studies, and ``section`` (Poincaré points of the kept window), ``state``
(``phi_x, phi_y, dphi_x, dphi_y``), ``frequency`` (the common spectrum axis),
``peak``, ``exponent``. The variables are :func:`variables`; ``done`` marks the
grid points whose data are stored. Attributes hold the fixed parameters, the
settings, the initial-state strategy, the analyses, the package version, the
study file itself and the model's identity (docs/study-format.md). Every array
is written with :func:`rotorrub.store.zarr_io.checksummed_compressors`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.parameters import MODEL_FIELDS
from ..store.identity import builtin_identity, identity_attrs
from ..store.zarr_io import checksummed_compressors
from ..vocabulary import Motion, Periodicity, PointStatus
from .spec import Study

# variable-length strings (Zarr's "string" data type); NumPy < 2 has only object arrays
_STRING_DTYPE = np.dtypes.StringDType() if hasattr(np.dtypes, "StringDType") else np.dtype(object)
STATE_NAMES = ("phi_x", "phi_y", "dphi_x", "dphi_y")
# the stored codes (rotorrub.vocabulary), as plain ints for the arrays' fill values
STATUS_PENDING, STATUS_OK, STATUS_FAILED = (int(s) for s in PointStatus)
STATUS_MEANINGS = PointStatus.labels()
MOTION_MEANINGS = Motion.labels()


@dataclass(frozen=True)
class Variable:
    """One stored variable: trailing dimensions after the grid (and ``start``), dtype, fill, attributes."""

    name: str
    trailing: tuple[str, ...]
    dtype: Any
    fill: Any
    attrs: dict
    per_start: bool = True


def variables(study: Study) -> list[Variable]:
    """The variables a study stores, in writing order (``done`` last)."""
    a = study.analysis
    out = [
        Variable("poincare", ("section", "state"), np.float64, np.nan,
                 {"long_name": "state on the stroboscopic Poincaré section tau = k 2 pi / speed (docs/model.md §2)", "units": "1"}),
        Variable("r_max", (), np.float64, np.nan, {"long_name": "largest radial displacement r over the kept window", "units": "1"}),
        Variable("r_min", (), np.float64, np.nan, {"long_name": "smallest radial displacement r over the kept window", "units": "1"}),
        Variable("contact_fraction", (), np.float64, np.nan,
                 {"long_name": "share of kept samples in contact (r > 1)", "units": "1"}),
        Variable("initial_state", ("state",), np.float64, np.nan, {"long_name": "initial state of the run", "units": "1"}),
        Variable("final_state", ("state",), np.float64, np.nan, {"long_name": "state at the end of the run", "units": "1"}),
        Variable("steps", (), np.int64, 0, {"long_name": "accepted integration steps", "units": "1"}),
        Variable("rejected", (), np.int64, 0, {"long_name": "rejected integration steps", "units": "1"}),
        Variable("status", (), np.int8, STATUS_PENDING,
                 {"long_name": "outcome of the run", "flag_values": list(range(3)), "flag_meanings": " ".join(STATUS_MEANINGS)}),
        Variable("reason", (), str, "", {"long_name": "why the run failed (empty when ok)"}),
    ]
    if a.motion:
        out += [
            Variable("motion", (), np.int8, 0,
                     {"long_name": "motion class (rotorrub.analysis.motion)", "flag_values": list(range(len(MOTION_MEANINGS))),
                      "flag_meanings": " ".join(MOTION_MEANINGS)}),
            Variable("periodicity", (), str, "",
                     {"long_name": "periodicity of the Poincaré sequence (" + ", ".join(Periodicity.labels()) + ")"}),
            Variable("whirl_speed", (), np.float64, np.nan,
                     {"long_name": "mean angular speed of the disc centre (+ with the spin)", "units": "rad per unit tau"}),
            Variable("drift", (), np.float64, np.nan,
                     {"long_name": "largest step of the Poincaré points over the second half of the kept window, "
                                   "relative to their RMS size (unsettled above the periodicity tolerance while "
                                   "the steps shrink or grow; rotorrub.analysis.motion.drift_details)", "units": "1"}),
        ]
        if a.peaks:
            out += [
                Variable("peak_frequency", ("peak",), np.float64, np.nan,
                         {"long_name": "frequency of a full-spectrum peak (+ forward, - backward whirl)", "units": "rad per unit tau"}),
                Variable("peak_amplitude", ("peak",), np.float64, np.nan,
                         {"long_name": "amplitude of a full-spectrum peak", "units": "1"}),
            ]
    if study.settings.settle != "off":
        out.append(Variable("periods_run", (), np.int64, 0,
                            {"long_name": "forcing periods integrated: the kept window ends here (more than "
                                          "settings.periods where settle = extend continued a drifting run)"}))
    if a.spectrum:
        out.append(Variable("spectrum", ("frequency",), np.float32, np.nan,
                            {"long_name": "full-spectrum amplitude of Z = phi_y - i phi_x on the common frequency axis", "units": "1"}))
    if a.lyapunov:
        out += [
            Variable("lyapunov", ("exponent",), np.float64, np.nan,
                     {"long_name": "Lyapunov exponents, largest first", "units": "per unit tau"}),
            Variable("lyapunov_error", ("exponent",), np.float64, np.nan,
                     {"long_name": "estimated uncertainty of the Lyapunov exponents", "units": "per unit tau"}),
            Variable("lyapunov_divergence", (), np.float64, np.nan,
                     {"long_name": "time average of the divergence (equals the sum of the exponents)", "units": "per unit tau"}),
            Variable("lyapunov_status", (), str, "", {"long_name": "outcome of the Lyapunov computation"}),
        ]
    if study.model is not None:  # a [model] study: one set of variables per contact (docs/models.md)
        out += contact_variables(study)
    if study.initial.multi_start:
        out += [
            Variable("attractor", (), np.int16, -1,
                     {"long_name": "which of the point's distinct attractors the start landed on (0, 1, ...; -1 failed)"}),
            Variable("n_attractors", (), np.int16, 0,
                     {"long_name": "distinct attractors found by the starts of the point"}, per_start=False),
        ]
    out.append(Variable("done", (), bool, False, {"long_name": "the point's results are stored"}, per_start=False))
    return out


def contact_variables(study: Study) -> list[Variable]:
    """The per-contact variables of a ``[model]`` study, along the ``contact`` dimension (model units)."""
    out = [
        Variable("contact_r_max", ("contact",), np.float64, np.nan,
                 {"long_name": "largest displacement from the stator centre at the contact", "units": "model length"}),
        Variable("contact_r_min", ("contact",), np.float64, np.nan,
                 {"long_name": "smallest displacement from the stator centre at the contact", "units": "model length"}),
        Variable("contact_share", ("contact",), np.float64, np.nan,
                 {"long_name": "share of kept samples in contact at the contact", "units": "1"}),
        Variable("contact_force_max", ("contact",), np.float64, np.nan,
                 {"long_name": "largest normal contact force", "units": "model force"}),
        Variable("contact_penetration_max", ("contact",), np.float64, np.nan,
                 {"long_name": "largest penetration r - clearance at the contact (>= 0)", "units": "model length"}),
        Variable("contact_outside_validity", ("contact",), np.int8, -1,
                 {"long_name": "1: penetration beyond the contact's max_penetration, outside the contact model's "
                               "validity (docs/models.md, Validity); 0: inside; -1: not computed"}),
    ]
    if getattr(study.model, "probe_names", ()):  # an N-DOF model's [[probe]] tables
        out += [
            Variable("probe_r_max", ("probe",), np.float64, np.nan,
                     {"long_name": "largest displacement at the probe", "units": "model length"}),
            Variable("probe_r_min", ("probe",), np.float64, np.nan,
                     {"long_name": "smallest displacement at the probe", "units": "model length"}),
        ]
    if bearing_names(study.model):  # a ROSS model's bearings and seals
        out.append(Variable("bearing_load_max", ("bearing",), np.float64, np.nan,
                            {"long_name": "largest load |K_b u + C_b u'| on the bearing or seal", "units": "N"}))
    if study.analysis.motion:
        out += [
            Variable("contact_motion", ("contact",), np.int8, 0,
                     {"long_name": "motion class at the contact (rotorrub.analysis.motion)",
                      "flag_values": list(range(len(MOTION_MEANINGS))), "flag_meanings": " ".join(MOTION_MEANINGS)}),
            Variable("contact_whirl_speed", ("contact",), np.float64, np.nan,
                     {"long_name": "mean whirl speed at the contact (+ with the spin)", "units": "rad per model time"}),
        ]
    return out


def _dims(study: Study, var: Variable) -> tuple[str, ...]:
    start = ("start",) if (study.initial.multi_start and var.per_start) else ()
    return study.dims + start + var.trailing


def _trailing_sizes(study: Study) -> dict[str, int]:
    return {
        "start": study.starts,
        "section": study.settings.keep,
        "state": study.n_states,
        "frequency": len(study.analysis.frequency),
        "peak": study.analysis.peaks,
        "exponent": study.n_states,
        "contact": 0 if study.model is None else len(study.model.contacts),
        "probe": len(getattr(study.model, "probe_names", ())),
        "bearing": len(bearing_names(study.model)),
    }


def bearing_names(model) -> tuple[str, ...]:
    """The labels of a ROSS model's bearings and seals (none for another model)."""
    return tuple(e.label for e in getattr(model, "bearing_elements", ()))


def chunks(study: Study, var: Variable) -> tuple[int, ...]:
    """Chunk shape: ``batch`` along the task axis, 1 along the other grid axes, whole trailing axes."""
    sizes = _trailing_sizes(study)
    grid = [1] * len(study.dims)
    if study.line_dim is not None:
        grid[study.line_dim] = study.batch
    return tuple(grid) + tuple(sizes[d] for d in _dims(study, var)[len(study.dims):])


def _coordinates(study: Study) -> dict[str, Any]:
    import xarray as xr

    coords: dict[str, Any] = {}
    for axis in study.grid:
        if axis.name == "friction":
            attrs = {"long_name": "friction law"}
            values = np.array(axis.values, dtype=object)
        elif study.model is not None:
            attrs = {"long_name": f"value {axis.name} of model {study.model.name}", "units": "model units"}
            values = np.array(axis.values, dtype=np.float64)
        else:
            spec = MODEL_FIELDS[axis.name]
            attrs = {"long_name": spec.long_name, "symbol": spec.symbol, "units": spec.units}
            values = np.array(axis.values, dtype=np.float64)
        coords[axis.name] = xr.Variable((axis.name,), values, attrs)
    keep, periods = study.settings.keep, study.settings.periods
    coords["section"] = xr.Variable(("section",), np.arange(keep, dtype=np.int64),
                                    {"long_name": "Poincaré point of the kept window"})
    coords["period"] = xr.Variable(("section",), np.arange(periods - keep + 1, periods + 1, dtype=np.int64),
                                   {"long_name": "forcing period that ends at the section point"})
    if study.model is None:
        coords["state"] = xr.Variable(("state",), np.array(STATE_NAMES, dtype=object),
                                      {"long_name": "state (scaled rotations and their tau-derivatives)"})
    else:
        coords["state"] = xr.Variable(("state",), np.array(study.model.state_names, dtype=object),
                                      {"long_name": f"state of model {study.model.name}"})
        coords["contact"] = xr.Variable(("contact",), np.array([c.name for c in study.model.contacts], dtype=object),
                                        {"long_name": "rub location of the model"})
        if getattr(study.model, "probe_names", ()):
            coords["probe"] = xr.Variable(("probe",), np.array(study.model.probe_names, dtype=object),
                                          {"long_name": "probe of the model ([[probe]])"})
        if bearing_names(study.model):
            coords["bearing"] = xr.Variable(("bearing",), np.array(bearing_names(study.model), dtype=object),
                                            {"long_name": "bearing or seal of the ROSS rotor"})
    if study.analysis.spectrum:
        coords["frequency"] = xr.Variable(("frequency",), study.analysis.frequency,
                                          {"long_name": "signed angular frequency (+ forward, - backward whirl)",
                                           "units": "rad per unit tau"})
    if study.analysis.motion and study.analysis.peaks:
        coords["peak"] = xr.Variable(("peak",), np.arange(study.analysis.peaks, dtype=np.int64),
                                     {"long_name": "spectral peak, strongest first"})
    if study.analysis.lyapunov:
        coords["exponent"] = xr.Variable(("exponent",), np.arange(1, study.n_states + 1, dtype=np.int64),
                                         {"long_name": "Lyapunov exponent index, largest first"})
    if study.initial.multi_start:
        coords["start"] = xr.Variable(("start",), np.arange(study.starts, dtype=np.int64),
                                      {"long_name": "initial state of a multi-start point"})
    if "machine" in (study.text or ""):  # physical coordinates of a [machine] study (docs/units.md)
        from ..model.machine import store_coordinates

        coords.update(store_coordinates(study))
    if study.model is not None and getattr(study.model, "scales", None) is not None and "speed" in study.dims:
        # a model store's speed in rpm beside the model speed Ω T (rotorrub.model.conversion.speed_si; docs/units.md)
        rpm = 60.0 / (2.0 * np.pi * study.model.scales.time_s)
        coords["speed_rpm"] = xr.Variable(("speed",), np.asarray(study.axis("speed").values, dtype=np.float64) * rpm,
                                          {"long_name": "spin speed", "units": "rpm"})
    return coords


def attributes(study: Study) -> dict[str, Any]:
    """Dataset attributes: what the results are of and how they were computed."""
    from .. import __version__

    d = study.to_dict()
    settings = d["settings"]
    extra = {}
    if study.model is not None and getattr(study.model, "scales", None) is not None:
        sc = study.model.scales  # the figures' SI axes (plots.study.model_physical_dataset)
        extra["model_scales"] = {"length_m": sc.length_m, "time_s": sc.time_s, "force_N": sc.force_N}
        extra["model_units"] = {"speed": f"rad per {sc.time_s:.9g} s (speed_rpm: rpm)", "length": f"{sc.length_m:.9g} m",
                                "force": f"{sc.force_N:.9g} N", "time": f"{sc.time_s:.9g} s"}
    return {
        "title": study.name,
        "description": study.description,
        "rotorrub_version": __version__,
        "strategy": study.initial.strategy,
        "parameters": d["parameters"],
        "swept": list(study.dims),
        "settings": settings,
        "rtol": settings["rtol"],
        "atol": settings["atol"],
        "initial": d["initial"],
        "analysis": d["analysis"],
        "seed": study.seed,
        "layout": {"line": None if study.line_dim is None else study.dims[study.line_dim], "batch": study.batch},
        "study_fingerprint": study.fingerprint(),
        "study": json.dumps(d, sort_keys=True),
        "study_toml": study.text,
        "conventions": "status/motion codes: see flag_values and flag_meanings; data are valid where done",
        "chunk_records": "rotorrub.chunks",  # rotorrub.store.records: where each chunk belongs
        **identity_attrs(model_identity(study)),  # rotorrub.store.identity: checked by --resume
        **extra,
    }


def model_identity(study: Study):
    """The :class:`~rotorrub.model.identity.ModelIdentity` of a study's model: its model file (and every file
    that names), or its inline ``[model]`` table (and its files, read from its ``base_dir``); the built-in rotor
    at the study's fixed parameters."""
    from ..model.identity import identify_file, identify_table

    table = study.model_table
    if table is None:
        return builtin_identity(study.fixed)
    if "kind" not in table:  # [model] file = "model.toml" (recorded with its path absolute)
        try:
            return identify_file(table["file"])
        except (OSError, ValueError):  # unreadable now: the loader names it; its identity cannot match
            return identify_table({"model": dict(table)}, ".")
    inline = {k: v for k, v in table.items() if k not in ("contact", "unbalance", "probe", "base_dir")}
    data = {"model": inline, **{k: table[k] for k in ("contact", "unbalance", "probe") if k in table}}
    return identify_table(data, table.get("base_dir", "."))


def template(study: Study):
    """The empty Dataset of a study (lazy dask arrays of fill values) and its Zarr encoding."""
    import dask.array as da
    import xarray as xr

    coords = _coordinates(study)
    sizes = {**{a.name: a.size for a in study.grid}, **_trailing_sizes(study)}
    data_vars = {}
    encoding = {}
    for var in variables(study):
        dims = _dims(study, var)
        shape = tuple(sizes[d] for d in dims)
        chunk = chunks(study, var)
        # one lazy block per variable (never computed: only the metadata is written), so that
        # planning a large grid builds no task graph of its chunks
        if var.dtype is str:
            arr = da.full(shape, "", dtype=_STRING_DTYPE, chunks=-1)
        else:
            arr = da.full(shape, var.fill, dtype=var.dtype, chunks=-1)
        data_vars[var.name] = xr.Variable(dims, arr, dict(var.attrs))
        enc: dict[str, Any] = {"chunks": chunk, "compressors": checksummed_compressors()}
        if var.dtype is not str and np.issubdtype(np.dtype(var.dtype), np.floating):
            enc["_FillValue"] = var.fill
        encoding[var.name] = enc
    for name, c in coords.items():
        encoding[name] = {"compressors": checksummed_compressors()}
        if c.dtype.kind == "f":
            encoding[name]["_FillValue"] = None
    ds = xr.Dataset(data_vars, coords=coords, attrs=attributes(study))
    return ds, encoding


__all__ = ["MOTION_MEANINGS", "STATE_NAMES", "STATUS_FAILED", "STATUS_OK", "STATUS_PENDING", "Variable", "attributes",
           "chunks", "contact_variables", "model_identity", "template", "variables"]
