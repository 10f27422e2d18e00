"""A model known by its content: one digest of every input that makes the model (issue 24).

A store, a resumed study, study reuse and the ROSS table cache must know that the model they meet is the model
that wrote them — not only a model of the same name.  The inputs are:

* the model table itself (the ``[model]``, ``[[contact]]``, ``[[unbalance]]`` … tables of a model file or of a
  study's ``[model]`` table), canonically serialised (sorted keys, JSON);
* every file that table names (``model.file`` of a matrices or Python model, ``model.rotor`` of a ROSS model),
  hashed byte for byte (SHA-256), relative paths read from the model file's folder;
* the resolved values (``--value NAME=VALUE``, ``--speed``), as the strings or numbers given;
* the versions of rotorrub and, for a ROSS model, of ROSS (read from the installed distribution: ROSS is never
  imported here).

:func:`identify_table` and :func:`identify_file` give a :class:`ModelIdentity`; ``identity.digest`` is the key,
``identity.to_attrs()`` what a store records, and :meth:`ModelIdentity.difference` names the input that changed
between a recorded identity and the present one (the message of a refused ``--resume``).
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, Mapping

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: the key of each kind's file in the ``[model]`` table
FILE_KEYS = {"matrices": ("file",), "python": ("file",), "ross": ("rotor",), "overhung": ()}
_CHUNK = 1 << 20


@dataclass(frozen=True)
class ModelIdentity:
    """The digest of a model's inputs and what went into it (module docstring)."""

    digest: str
    table: str
    files: tuple[tuple[str, str], ...] = ()
    values: tuple[tuple[str, str], ...] = ()
    versions: tuple[tuple[str, str], ...] = field(default=())

    def to_attrs(self) -> dict[str, Any]:
        """A JSON-able record for a store's attributes (``model_identity``)."""
        return {"digest": self.digest, "table": self.table, "files": [list(f) for f in self.files],
                "values": [list(v) for v in self.values], "versions": [list(v) for v in self.versions]}

    @classmethod
    def from_attrs(cls, attrs: Mapping[str, Any]) -> "ModelIdentity":
        return cls(digest=str(attrs["digest"]), table=str(attrs.get("table", "")),
                   files=tuple((str(a), str(b)) for a, b in attrs.get("files", ())),
                   values=tuple((str(a), str(b)) for a, b in attrs.get("values", ())),
                   versions=tuple((str(a), str(b)) for a, b in attrs.get("versions", ())))

    def difference(self, other: "ModelIdentity") -> str | None:
        """``None`` when both digests are equal, else one line naming what differs (a file first)."""
        if self.digest == other.digest:
            return None
        mine, theirs = dict(self.files), dict(other.files)
        for name in sorted(set(mine) | set(theirs)):
            if mine.get(name) != theirs.get(name):
                if name not in theirs:
                    return f"the model no longer names {name}"
                if name not in mine:
                    return f"the model now names {name}"
                return f"{name} changed (sha256 {mine[name][:12]}… then, {theirs[name][:12]}… now)"
        if self.table != other.table:
            return "the model table changed"
        if self.values != other.values:
            return f"the model's values changed ({_short(self.values)} then, {_short(other.values)} now)"
        if self.versions != other.versions:
            return f"the versions changed ({_short(self.versions)} then, {_short(other.versions)} now)"
        return "the model's inputs changed"


def file_digest(path: str | Path) -> str:
    """SHA-256 of a file's bytes, read in 1-MiB chunks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(_CHUNK), b""):
            h.update(block)
    return h.hexdigest()


def identify_table(data: Mapping[str, Any], base_dir: str | Path,
                   values: Mapping[str, Any] | None = None) -> ModelIdentity:
    """The identity of the model of a parsed model file or study ``[model]`` table ``data`` (``base_dir``: the
    folder its relative paths are read from), with the resolved ``values``; a named file that cannot be read is
    recorded as ``missing`` (the model's own loader refuses it with its message)."""
    table_text = json.dumps(_plain(data), sort_keys=True, separators=(",", ":"))
    model = data.get("model") if isinstance(data.get("model"), Mapping) else {}
    kind = model.get("kind")
    files = []
    for key in FILE_KEYS.get(kind, ()):
        name = model.get(key)
        if isinstance(name, str) and name:
            path = Path(name) if Path(name).is_absolute() else Path(base_dir) / name
            try:
                digest = file_digest(path)
            except OSError:
                digest = "missing"
            files.append((f"model.{key} = {name}", digest))
    from .. import __version__

    versions = [("rotorrub", __version__)]
    if kind == "ross":
        versions.append(("ross", _version("ross-rotordynamics")))
    vals = tuple(sorted((str(k), repr(v)) for k, v in (values or {}).items()))
    h = hashlib.sha256()
    for part in (table_text, json.dumps(files), json.dumps(vals), json.dumps(versions)):
        h.update(part.encode())
        h.update(b"\0")
    return ModelIdentity(digest=h.hexdigest(), table=hashlib.sha256(table_text.encode()).hexdigest(),
                         files=tuple(files), values=vals, versions=tuple(versions))


def identify_file(path: str | Path, values: Mapping[str, Any] | None = None) -> ModelIdentity:
    """The identity of the model file ``path`` (TOML) with the resolved ``values``; the file itself is one of
    the inputs through its parsed table (comments and layout do not count)."""
    path = Path(path)
    data = tomllib.loads(path.read_text())
    return identify_table(data, path.resolve().parent, values)


def _plain(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def _short(pairs) -> str:
    return ", ".join(f"{a}={b}" for a, b in pairs) or "none"


__all__ = ["FILE_KEYS", "ModelIdentity", "file_digest", "identify_file", "identify_table"]
