"""The model's identity in a store: recorded when the store is made, checked when it is resumed or reused (issue 24).

Every store a model writes — a study's results, a branch store, a basin map, a
run-up — records the root attribute ``model_identity``: the JSON of
:meth:`rotorrub.model.identity.ModelIdentity.to_attrs`, a SHA-256 digest of the
model's inputs (its table, every file it names byte for byte, the resolved
values, the rotorrub and ROSS versions) and what went into it. ``--resume``
(and study reuse) compute the identity of the model they are given again and
refuse a store whose recorded identity differs (:func:`check_unchanged`:
:class:`~rotorrub.store.errors.ModelChangedError`, one line naming the file or
input that changed, exit code 2). A store written before 0.4 records none and
is resumed as before.

The built-in overhung rotor has no file: its identity is that of the table
``{"model": {"kind": "builtin"}}`` with its parameters as values
(:func:`builtin_identity`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

from ..model.identity import ModelIdentity, identify_table
from .errors import ModelChangedError

ATTRIBUTE = "model_identity"


def builtin_identity(params: Mapping[str, Any]) -> ModelIdentity:
    """The identity of the built-in rotor at ``params`` (its parameters as the model's values)."""
    return identify_table({"model": {"kind": "builtin"}}, ".", values=dict(params))


def identity_attrs(identity: ModelIdentity | None) -> dict[str, str]:
    """The root attribute a store records (none for ``None``)."""
    return {} if identity is None else {ATTRIBUTE: json.dumps(identity.to_attrs(), sort_keys=True)}


def recorded(attrs: Mapping[str, Any]) -> ModelIdentity | None:
    """The identity a store's root attributes record (None: none, or unreadable — a store older than 0.4)."""
    value = attrs.get(ATTRIBUTE)
    if value is None:
        return None
    try:
        return ModelIdentity.from_attrs(json.loads(value) if isinstance(value, str) else value)
    except (TypeError, ValueError, KeyError):
        return None


def check_unchanged(path: str | Path, attrs: Mapping[str, Any], identity: ModelIdentity | None) -> None:
    """Refuse (:class:`ModelChangedError`) a store at ``path`` whose recorded model identity differs from ``identity``."""
    stored = recorded(attrs)
    if stored is None or identity is None:
        return
    why = stored.difference(identity)
    if why is not None:
        raise ModelChangedError(f"{path}: the model's inputs changed since the store was written: {why}; allowed: "
                                "the model it was made with, or a new --out")


def describe(attrs: Mapping[str, Any]) -> dict[str, Any] | None:
    """What ``rotorrub info`` shows: the digest and the files (name, sha256) the recorded identity covers."""
    stored = recorded(attrs)
    if stored is None:
        return None
    return {"digest": stored.digest, "files": [{"name": name, "sha256": digest} for name, digest in stored.files],
            "versions": dict(stored.versions)}


__all__ = ["ATTRIBUTE", "builtin_identity", "check_unchanged", "describe", "identity_attrs", "recorded"]
