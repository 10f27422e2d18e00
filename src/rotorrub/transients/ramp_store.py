"""A run-up or coast-down on disk: ``rotorrub runup --out RAMP.zarr`` writes it, ``plot --kind spectrogram`` reads it.

The store holds the ramp's samples (``t``, the four states ``y``) and its
per-revolution summary (``speed``, ``r_max``, ``r_min``, ``motion``), with the
parameters, settings, rate and status as attributes (``kind = "ramp"``), so that
:func:`load_ramp` gives back the :class:`~rotorrub.transients.runup.RampResponse`
the figures (:func:`rotorrub.plots.runup.ramp_figure`: trace and spectrogram) need.
A model's ramp (``rotorrub runup --model``, :func:`save_model_ramp`) holds its
state samples, the whirl ``x, y`` at each contact and per contact and revolution
``r_max``, ``r_min``, ``force_max``, ``motion``, with ``speed_rpm`` beside the
model speed where the model has SI scales; :func:`load_ramp` gives it back as a
:class:`~rotorrub.transients.model_ramp.ModelRampResponse` without reading the
model file (no ROSS import).

Like every store (:mod:`rotorrub.store`) it is checksummed (each chunk ends in a
CRC-32C), every file is recorded with its position before it is written (chunk
records), and its root metadata has a copy. :func:`verify_ramp` checks the files
against the records; :func:`load_ramp` refuses a damaged store naming its files;
:func:`repair_ramp` computes the ramp again from the stored request (a ramp is
deterministic: the same numbers to the last bit) and writes it in place, after
checking that the recomputation reproduces every file that is intact. A store
written before the records (rotorrub < 0.4) is read as before, with a note.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import fields
from pathlib import Path

import numpy as np

from .. import __version__
from ..model.parameters import ParameterError, RotorParameters, SimulationSettings
from ..store.records import ATTRIBUTE, RECORDS
from ..store.root import find_root, write_root_copy
from ..store.verify import FileReport, check_files, repair_bookkeeping
from ..store.zarr_io import checksummed_compressors, quiet_zarr, write_dataset
from .runup import RampResponse

KIND = "ramp"
#: the root attribute that marks a model's ramp (``rotorrub runup --model``; its layout: :func:`save_model_ramp`)
MODEL_RAMP = "model_ramp"
_LEGACY = "a ramp store written before chunk records (rotorrub < 0.4): its files cannot be checked"


def _dataset(response: RampResponse, extra_attrs: dict):
    import xarray as xr

    return xr.Dataset(
        {
            "y": (("sample", "state"), np.asarray(response.y, dtype=np.float64),
                  {"long_name": "state (phi_x, phi_y, phi_x', phi_y') of the ramp's samples", "units": "1"}),
            "r_max": ("revolution", np.asarray(response.r_max, dtype=np.float64), {"long_name": "largest r of a revolution"}),
            "r_min": ("revolution", np.asarray(response.r_min, dtype=np.float64), {"long_name": "smallest r of a revolution"}),
            "motion": ("revolution", np.asarray(response.motion, dtype=np.int8), {"long_name": "motion class code"}),
        },
        coords={
            "t": ("sample", np.asarray(response.t, dtype=np.float64), {"long_name": "tau from the start of the ramp"}),
            "speed": ("revolution", np.asarray(response.speed, dtype=np.float64), {"long_name": "mean spin speed"}),
        },
        attrs={"kind": KIND, "params": json.dumps(response.params.to_dict()),
               "settings": json.dumps(response.settings.to_dict()), "speed_from": response.speed_from,
               "speed_to": response.speed_to, "rate": response.rate, "status": response.status,
               "lead_in": response.lead_in, "rotorrub_version": __version__, ATTRIBUTE: RECORDS, **extra_attrs},
    )


def save_ramp(response: RampResponse, path, model_identity: dict | None = None) -> Path:
    """Write ``response`` to the Zarr store ``path`` (a new folder): checksummed, every file recorded.

    ``model_identity``: :meth:`rotorrub.model.identity.ModelIdentity.to_attrs` of the model that ran it, recorded
    as the attribute ``model_identity`` (docs/study-format.md).
    """
    extra = {} if model_identity is None else {"model_identity": json.dumps(model_identity, sort_keys=True)}
    ds = _dataset(response, extra)
    encoding = {name: {"compressors": checksummed_compressors()} for name in ds.variables}
    path = Path(path)
    write_dataset(ds, path, mode="w-", encoding=encoding)
    (path / RECORDS).touch()
    write_root_copy(path)
    return path


def _model_dataset(response, extra_attrs: dict):
    """A model's ramp (:class:`~rotorrub.transients.model_ramp.ModelRampResponse`) as a Dataset: its samples, the
    whirl ``x, y`` at each contact (so that a figure needs no model), the per-revolution, per-contact summary."""
    import xarray as xr

    model = response.model
    whirl = np.stack([response.whirl(c) for c in range(len(response.contact_names))]) if response.t.size else \
        np.zeros((len(response.contact_names), 0), dtype=complex)
    per_rev = ("contact", "revolution")
    coords = {"t": ("sample", np.asarray(response.t, dtype=np.float64), {"long_name": "time from the start of the ramp",
                                                                        "units": "model time unit"}),
              "speed": ("revolution", np.asarray(response.speed, dtype=np.float64),
                        {"long_name": "mean spin speed of the revolution", "units": "model units"}),
              "contact": ("contact", list(response.contact_names)),
              "state": ("state", list(model.state_names))}
    if model.scales is not None:
        coords["speed_rpm"] = ("revolution", np.asarray(response.speed) * (30.0 / np.pi) / model.scales.time_s,
                               {"long_name": "mean spin speed of the revolution", "units": "rpm"})
    scales = None if model.scales is None else {"length_m": model.scales.length_m, "time_s": model.scales.time_s,
                                                "force_N": model.scales.force_N}
    return xr.Dataset(
        {
            "y": (("sample", "state"), np.asarray(response.y, dtype=np.float64), {"long_name": "the model's state"}),
            "contact_x": (("contact", "sample"), whirl.real.copy(), {"long_name": "x at the contact (from its stator centre)"}),
            "contact_y": (("contact", "sample"), whirl.imag.copy(), {"long_name": "y at the contact (from its stator centre)"}),
            "r_max": (per_rev, np.asarray(response.r_max, dtype=np.float64), {"long_name": "largest r of a revolution"}),
            "r_min": (per_rev, np.asarray(response.r_min, dtype=np.float64), {"long_name": "smallest r of a revolution"}),
            "force_max": (per_rev, np.asarray(response.force_max, dtype=np.float64),
                          {"long_name": "largest normal force of a revolution"}),
            "motion": (per_rev, np.asarray(response.motion, dtype=np.int8), {"long_name": "motion class code"}),
        },
        coords=coords,
        attrs={"kind": KIND, MODEL_RAMP: 1, "model": json.dumps(model.describe(), default=float),
               "clearances": json.dumps([float(c.clearance) for c in model.contacts]),
               "scales": json.dumps(scales), "criticals": json.dumps(list(response.criticals)),
               "settings": json.dumps(response.settings.to_dict()), "speed_from": response.speed_from,
               "speed_to": response.speed_to, "rate": response.rate, "status": response.status,
               "lead_in": response.lead_in, "rotorrub_version": __version__, ATTRIBUTE: RECORDS, **extra_attrs},
    )


def save_model_ramp(response, path, model_identity: dict | None = None) -> Path:
    """Write a model's ramp to the Zarr store ``path`` (a new folder), checksummed and recorded as :func:`save_ramp`.

    ``model_identity``: the model file's :func:`rotorrub.model.identity.identify_file` ``.to_attrs()``.
    """
    extra = {} if model_identity is None else {"model_identity": json.dumps(model_identity, sort_keys=True)}
    ds = _model_dataset(response, extra)
    encoding = {name: {"compressors": checksummed_compressors()} for name in ds.variables if name not in ("contact", "state")}
    path = Path(path)
    write_dataset(ds, path, mode="w-", encoding=encoding)
    (path / RECORDS).touch()
    write_root_copy(path)
    return path


def _root(path) -> tuple[dict, bool]:
    found = find_root(path, lambda attrs: attrs.get("kind") == KIND) if Path(path).is_dir() else None
    if found is None:
        raise ParameterError("store", f"{str(path)!r} is not a ramp store; allowed: a store `rotorrub runup --out` wrote")
    return found


def verify_ramp(path) -> FileReport:
    """Check a ramp store's files against its chunk records (:func:`rotorrub.store.verify.check_files`)."""
    root, lost = _root(path)
    report, _ = check_files(path, root, lost, legacy_note=_LEGACY)
    return report


def _message(report: FileReport) -> str:
    return (f"{report.path} is damaged: " + "; ".join(report.lines(limit=3))
            + ". Repair it with rotorrub.transients.ramp_store.repair_ramp (the ramp is computed again), "
              "or run `rotorrub runup ... --out` again")


def _response(path, attrs: dict) -> RampResponse:
    import xarray as xr

    try:
        with quiet_zarr():
            ds = xr.open_zarr(str(path), consolidated=False)
    except Exception as exc:  # noqa: BLE001
        raise ParameterError("store", f"{str(path)!r} is not a readable Zarr store ({exc})") from None
    if attrs.get(MODEL_RAMP):
        return _model_response(ds, attrs)
    params, settings = _request(attrs)
    return RampResponse(params=params, settings=settings, speed_from=float(attrs["speed_from"]),
                        speed_to=float(attrs["speed_to"]), rate=float(attrs["rate"]),
                        t=np.asarray(ds["t"].values), y=np.asarray(ds["y"].values), speed=np.asarray(ds["speed"].values),
                        r_max=np.asarray(ds["r_max"].values), r_min=np.asarray(ds["r_min"].values),
                        motion=np.asarray(ds["motion"].values), status=str(attrs["status"]),
                        lead_in=int(attrs["lead_in"]), elapsed_s=0.0)


def _model_response(ds, attrs: dict):
    """The stored model ramp, with a stand-in for the model (its record, contacts and scales: no model file read)."""
    from ..model.interface import Contact, Model, Scales
    from .model_ramp import ModelRampResponse

    record = json.loads(attrs["model"])
    scales = json.loads(attrs["scales"])
    names = [str(v) for v in ds["contact"].values]

    class StoredModel(Model):
        """What a stored model ramp keeps of its model."""

        name = record.get("name", "model")
        state_names = tuple(str(v) for v in ds["state"].values)
        contacts = tuple(Contact(n, c) for n, c in zip(names, json.loads(attrs["clearances"])))

        def describe(self):
            return record

    model = StoredModel()
    model.scales = None if scales is None else Scales(**scales)
    settings = SimulationSettings(**{k: v for k, v in json.loads(attrs["settings"]).items()
                                     if k in {f.name for f in fields(SimulationSettings) if f.init}})
    response = ModelRampResponse(model, settings, float(attrs["speed_from"]), float(attrs["speed_to"]),
                                 float(attrs["rate"]), np.asarray(ds["t"].values), np.asarray(ds["y"].values),
                                 np.asarray(ds["speed"].values), np.asarray(ds["r_max"].values),
                                 np.asarray(ds["r_min"].values), np.asarray(ds["force_max"].values),
                                 np.asarray(ds["motion"].values), str(attrs["status"]), int(attrs["lead_in"]), 0.0,
                                 tuple(names), tuple(json.loads(attrs["criticals"])))
    response.__dict__["_whirl"] = np.asarray(ds["contact_x"].values) + 1j * np.asarray(ds["contact_y"].values)
    return response


def _request(attrs: dict) -> tuple[RotorParameters, SimulationSettings]:
    init = {f.name for f in fields(RotorParameters) if f.init}
    params = RotorParameters(**{k: v for k, v in json.loads(attrs["params"]).items() if k in init})
    sinit = {f.name for f in fields(SimulationSettings) if f.init}
    settings = SimulationSettings(**{k: v for k, v in json.loads(attrs["settings"]).items() if k in sinit})
    return params, settings


def load_ramp(path) -> RampResponse:
    """The :class:`RampResponse` a ramp store holds; a ParameterError naming ``store`` for anything else,
    a damaged store included (its damaged files named)."""
    report = verify_ramp(path)
    if not report.ok:
        raise ParameterError("store", _message(report))
    return _response(path, report.attrs)


def repair_ramp(path) -> FileReport:
    """Make a damaged ramp store whole again; the report it acted on (``ok``: nothing was done).

    A lost root is restored from its copy and lost records are written again
    (:func:`rotorrub.store.verify.repair_bookkeeping`); damaged data are
    computed again from the stored request and the store is rewritten, after
    the recomputation is checked to give every intact file's data again
    (else a ParameterError: the ramp did not start from the default state).
    """
    from .runup import ramp

    path = Path(path)
    report = verify_ramp(path)
    if report.ok or report.legacy:
        return report
    repair_bookkeeping(path, report)
    if not report.problems:
        write_root_copy(path)
        return report
    attrs = report.attrs
    if attrs.get(MODEL_RAMP):
        raise ParameterError("store", f"{str(path)!r} is damaged: " + "; ".join(report.lines(limit=3))
                             + ". A model's ramp is not computed again from its store (the model file is not kept); "
                               "run `rotorrub runup --model ... --out` again")
    params, settings = _request(attrs)
    rate = abs(float(attrs["rate"]))
    again = ramp(params, float(attrs["speed_from"]), float(attrs["speed_to"]), rate, settings,
                 lead_in=int(attrs["lead_in"]))
    damaged = {key.split("/")[0] for key, _ in report.problems}
    fresh = path.parent / f".{path.name}.repair-{os.getpid()}"
    shutil.rmtree(fresh, ignore_errors=True)
    identity = json.loads(attrs["model_identity"]) if "model_identity" in attrs else None
    save_ramp(again, fresh, identity)
    _check_same(path, fresh, damaged)
    old = path.parent / f".{path.name}.damaged-{os.getpid()}"
    os.rename(path, old)
    os.rename(fresh, path)
    shutil.rmtree(old, ignore_errors=True)
    return report


def _check_same(path: Path, fresh: Path, damaged: set[str]) -> None:
    """Every array of ``path`` that is not damaged holds the recomputed values (else refuse the repair)."""
    import xarray as xr

    with quiet_zarr():
        old, new = xr.open_zarr(str(path), consolidated=False), xr.open_zarr(str(fresh), consolidated=False)
    for name in list(new.variables):
        if name in damaged:
            continue
        try:
            same = np.array_equal(np.asarray(old[name].values), np.asarray(new[name].values), equal_nan=True)
        except Exception:  # noqa: BLE001 - unreadable: damaged after all
            continue
        if not same:
            shutil.rmtree(fresh, ignore_errors=True)
            raise ParameterError("store", f"{str(path)!r}: the ramp computed again from its stored request differs "
                                          f"from its intact array {name!r} (it did not start from the default state); "
                                          "run `rotorrub runup ... --out` again")


__all__ = ["load_ramp", "repair_ramp", "save_model_ramp", "save_ramp", "verify_ramp"]
