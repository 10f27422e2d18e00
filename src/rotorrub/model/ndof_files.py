"""Model files of the N-DOF rotor: ``[model]``, ``[[contact]]``, ``[[unbalance]]`` (docs/ndof.md §3).

Values are pint strings, converted once here to SI (:mod:`rotorrub.model.units`);
every key is checked, with its dotted name in the refusal
(``contact[0].clearance: …``), before the matrices are read or reduced::

    [model]
    kind = "matrices"            # or "ross" (then: rotor = "rotor.toml", by ROSS's Rotor.save)
    file = "rotor.npz"           # arrays M, C, G, K (n × n, SI)
    modes = 12                   # optional: keep the lowest 12 undamped modes (else every dof)
    speed = "1200 rpm"           # optional
    [[contact]]
    dofs = [0, 1]                # kind "ross": node = 12
    clearance = "79.5 um"
    stiffness = "1.1e6 N/m"
    max_penetration = 1          # optional: clearances (or a length, "80 um"); default 1 (docs/models.md)
    [[unbalance]]
    dofs = [0, 1]
    value = "5e-4 kg*m"
    [[probe]]                    # optional: a displacement every summary reports
    dofs = [4, 5]                # kind "ross": node = 20
    name = "coupling"
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from . import ndof_units as u
from .ndof_build import build
from .ndof_rotor import NDofRotor
from .ndof_specs import CONTACT_LAWS, FRICTION_LAWS, ContactSpec, ProbeSpec, UnbalanceSpec
from .parameters import ParameterError

KINDS = ("matrices", "ross")
MODEL_KEYS = ("kind", "file", "rotor", "modes", "speed", "speed_rate", "gravity", "gravity_dofs", "name", "bearings")
CONTACT_QUANTITIES = {
    "clearance": u.LENGTH, "damping": u.DAMPING, "hunt_crossley": u.HUNT_CROSSLEY, "v_min": u.VELOCITY,
    "radius": u.LENGTH, "stator_mass": u.MASS, "stator_stiffness": u.STIFFNESS, "stator_damping": u.DAMPING,
}
CONTACT_KEYS = ("node", "dofs", "name", "stiffness", "law", "exponent", "mu", "friction", "offset",
                "max_penetration", *CONTACT_QUANTITIES)
UNBALANCE_KEYS = ("node", "dofs", "value", "phase")
PROBE_KEYS = ("node", "dofs", "name")


def from_table(table: dict, base_dir: Path) -> NDofRotor:
    """The :class:`~rotorrub.model.ndof.NDofRotor` of a parsed model file (see the module docstring)."""
    if not isinstance(table, dict):
        raise ParameterError("model", f"got {table!r}; allowed: a TOML document with a [model] table")
    model = table.get("model")
    if not isinstance(model, dict):
        raise ParameterError("model", "missing or not a table; allowed: a [model] table with kind = "
                             f"{' or '.join(map(repr, KINDS))}")
    _known(model, MODEL_KEYS, "model")
    kind = model.get("kind")
    if kind not in KINDS:
        raise ParameterError("model.kind", f"got {kind!r}; allowed: {', '.join(KINDS)}")
    source_key = "file" if kind == "matrices" else "rotor"
    other = "rotor" if kind == "matrices" else "file"
    if other in model:
        raise ParameterError(f"model.{other}", f"not a key of kind {kind!r}; allowed: {source_key}")
    source = model.get(source_key)
    if not isinstance(source, str) or not source:
        raise ParameterError(f"model.{source_key}", f"required for kind {kind!r}; allowed: a file path (relative to "
                             "the model file)")
    path = Path(source) if Path(source).is_absolute() else Path(base_dir) / source
    if not path.is_file():
        raise ParameterError(f"model.{source_key}", f"{str(path)!r} is not a file")
    modes = model.get("modes")
    if modes is not None and modes != "auto" and (isinstance(modes, bool) or not isinstance(modes, int) or modes < 1):
        raise ParameterError("model.modes", f"got {modes!r}; allowed: an integer >= 1 or \"auto\" (omit it to keep "
                             "every dof)")
    bearings = model.get("bearings", "follow")
    if bearings not in ("follow", "frozen") or (kind != "ross" and "bearings" in model):
        raise ParameterError("model.bearings", f"got {bearings!r}; allowed: 'follow' or 'frozen' (kind 'ross' only)")
    speed = _quantity(model, "speed", u.SPEED, "model")
    if speed is not None and not speed > 0:
        raise ParameterError("model.speed", f"got {model['speed']!r}; allowed: a spin speed > 0")
    rate = _quantity(model, "speed_rate", u.SPIN_RATE, "model") or 0.0
    gravity = _quantity(model, "gravity", u.ACCELERATION, "model") or 0.0
    gravity_dofs = model.get("gravity_dofs")
    if kind == "matrices" and gravity and gravity_dofs is None:
        raise ParameterError("model.gravity_dofs", "required with gravity for kind 'matrices': the indices of the "
                             "vertical (y) translation dofs, e.g. [1, 3, 5]")
    if kind == "ross" and gravity_dofs is not None:
        raise ParameterError("model.gravity_dofs", "not a key of kind 'ross' (gravity acts on every node's y)")
    name = model.get("name", path.stem)
    if not isinstance(name, str):
        raise ParameterError("model.name", f"got {name!r}; allowed: a string")
    by = "dofs" if kind == "matrices" else "node"
    contacts = _list(table, "contact")
    if not contacts:
        raise ParameterError("contact", "none given; allowed: one or more [[contact]] tables")
    parsed_contacts = [_contact(c, i, by) for i, c in enumerate(contacts)]
    parsed_unbalances = [_unbalance(x, i, by) for i, x in enumerate(_list(table, "unbalance"))]
    parsed_probes = [_probe(x, i, by) for i, x in enumerate(_list(table, "probe"))]

    drop: tuple[int, ...] = ()
    tables = None
    if kind == "matrices":
        M, C, G, K = _read_npz(path)
        n = M.shape[0]
        K_basis = None
        dof_of = _identity_dofs
        radius_of = None
        f_g = None
        if gravity:
            dofs = _dof_list(gravity_dofs, n, "model.gravity_dofs")
            a = np.zeros(n)
            a[dofs] = -gravity
            f_g = M @ a
    else:
        from .ndof_ross import read_rotor

        rotor = read_rotor(path, speed, source)
        M, C, G, K, K_basis, tables = rotor.M, rotor.C, rotor.G, rotor.K, rotor.K_basis, rotor.tables
        drop = _decoupled(rotor)
        dof_of = rotor.node_dofs
        radius_of = rotor.radius
        f_g = None
        if gravity:
            a = np.zeros(M.shape[0])
            a[rotor.y_dofs] = -gravity
            f_g = M @ a
    specs = []
    taken: dict[int, int] = {}  # dof -> the contact that holds it
    for i, (where, values) in enumerate(parsed_contacts):
        dofs = dof_of(where, f"contact[{i}].{by}")
        for d in dofs:
            if d in taken:
                raise ParameterError(f"contact[{i}].{by}", f"got {list(where) if by == 'dofs' else where}: dof {d} "
                                     f"is already a dof of contact[{taken[d]}]; allowed: one contact per "
                                     f"{'dof' if by == 'dofs' else 'node'}")
            taken[d] = i
        if values.get("radius") is None:
            if radius_of is not None:
                values["radius"] = radius_of(where)
            elif values.get("mu", 0.0):
                raise ParameterError(f"contact[{i}].radius", "required with friction for kind 'matrices': the rotor's "
                                     "surface radius at the contact (its slip speed is radius × spin speed)")
            else:
                values["radius"] = 0.0
        specs.append(ContactSpec(dofs=dofs, name=values.pop("name", None) or _label(by, where), **values))
    unbalances = [UnbalanceSpec(dofs=dof_of(where, f"unbalance[{i}].{by}"), **values)
                  for i, (where, values) in enumerate(parsed_unbalances)]
    probes = [ProbeSpec(dofs=dof_of(w, f"probe[{i}].{by}"), name=nm or _label(by, w))
              for i, (w, nm) in enumerate(parsed_probes)]
    try:
        return build(M, C, G, K, specs, unbalances, modes=modes, speed=speed, speed_rate=rate, gravity_force=f_g,
                     K_basis=K_basis, name=name, drop_dofs=drop, speed_tables=tables, bearings=bearings,
                     rotor_source=(str(path), source), probes=probes)
    except ParameterError as exc:
        if exc.field != "model.speed" or "speed" not in model:
            raise
        raise ParameterError("model.speed", f"got {model['speed']!r};{str(exc).split(';', 1)[1]}") from None


def _decoupled(rotor) -> tuple[int, ...]:
    """A ROSS rotor's axial and torsional dofs when exactly decoupled from the lateral ones (docs/ndof.md §2), else ().

    Their undamped rigid modes (0 Hz) would sit in the basis with Floquet
    multipliers at 1, and a branch would read every point as unstable; where
    they are coupled they stay, with a warning.
    """
    from .modal import coupling

    dofs = rotor.axial_torsional_dofs
    if not dofs:
        return ()
    entries = coupling({"M": rotor.M, "C": rotor.C, "G": rotor.G, "K": rotor.K, "K_basis": rotor.K_basis}, dofs)
    coupled = {k: v for k, v in entries.items() if v != 0.0}
    if coupled:
        warnings.warn("model.rotor: the axial and torsional dofs are coupled to the lateral ones (largest entry "
                      + ", ".join(f"{k} {v:.3g}" for k, v in coupled.items()) + "), so they stay in the modal "
                      "basis; rigid axial or torsional modes among the kept ones have Floquet multipliers at 1 "
                      "and make every branch point read unstable", RuntimeWarning, stacklevel=3)
        return ()
    return dofs


def _known(table: dict, keys, prefix: str) -> None:
    for key in table:
        if key not in keys:
            raise ParameterError(f"{prefix}.{key}", f"unknown key; allowed: {', '.join(keys)}")


def _list(table: dict, key: str) -> list:
    value = table.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ParameterError(key, f"got {value!r}; allowed: [[{key}]] tables")
    return value


def _quantity(table: dict, key: str, dimension, prefix: str):
    if key not in table:
        return None
    return u.to_si(table[key], f"{prefix}.{key}", dimension)


def _where(table: dict, prefix: str, by: str):
    other = "node" if by == "dofs" else "dofs"
    if other in table:
        kind = "matrices" if by == "dofs" else "ross"
        raise ParameterError(f"{prefix}.{other}", f"not a key of kind {kind!r}; allowed: {by}")
    if by not in table:
        example = "[0, 1]" if by == "dofs" else "12"
        raise ParameterError(f"{prefix}.{by}", f"required; allowed: e.g. {by} = {example}")
    value = table[by]
    if by == "node":
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ParameterError(f"{prefix}.node", f"got {value!r}; allowed: a node number >= 0")
        return value
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(d, int) and not isinstance(d, bool) and d >= 0 for d in value)):
        raise ParameterError(f"{prefix}.dofs", f"got {value!r}; allowed: two dof indices [ix, iy] (x, y; spin "
                             "positive from x to y)")
    return tuple(value)


def _contact(table: dict, i: int, by: str):
    prefix = f"contact[{i}]"
    _known(table, CONTACT_KEYS, prefix)
    where = _where(table, prefix, by)
    values: dict[str, Any] = {}
    law = table.get("law", "linear")
    if law not in CONTACT_LAWS:
        raise ParameterError(f"{prefix}.law", f"got {law!r}; allowed: {', '.join(CONTACT_LAWS)}")
    values["law"] = law
    if "exponent" in table:
        e = table["exponent"]
        if law != "hertz":
            raise ParameterError(f"{prefix}.exponent", "only with law = 'hertz'")
        if isinstance(e, bool) or not isinstance(e, (int, float)) or not (math.isfinite(e) and e >= 1):
            raise ParameterError(f"{prefix}.exponent", f"got {e!r}; allowed: a number >= 1 (1.5: Hertz)")
        values["exponent"] = float(e)
    elif law == "hertz":
        values["exponent"] = 1.5
    if "stiffness" not in table:
        raise ParameterError(f"{prefix}.stiffness", f"required; allowed: {u.STIFFNESS.allowed()}")
    dim = u.STIFFNESS
    if law == "hertz":
        ex = values["exponent"]
        dim = u.Dimension(f"a Hertz stiffness (exponent {ex:g})", f"N/m**{ex:g}", f"1e9 N/m^{ex:g}")
    values["stiffness"] = u.to_si(table["stiffness"], f"{prefix}.stiffness", dim)
    if not values["stiffness"] > 0:
        raise ParameterError(f"{prefix}.stiffness", f"got {table['stiffness']!r}; allowed: a stiffness > 0")
    if "clearance" not in table:
        raise ParameterError(f"{prefix}.clearance", f"required; allowed: {u.LENGTH.allowed()}")
    for key, dimension in CONTACT_QUANTITIES.items():
        if key in table:
            v = u.to_si(table[key], f"{prefix}.{key}", dimension)
            strict = key in ("clearance", "v_min", "stator_mass")
            if not (v > 0 if strict else v >= 0):
                raise ParameterError(f"{prefix}.{key}", f"got {table[key]!r}; allowed: {dimension.name} "
                                     f"{'>' if strict else '>='} 0")
            values[key] = v
    mu = table.get("mu", 0.0)
    if isinstance(mu, bool) or not isinstance(mu, (int, float)) or not (math.isfinite(mu) and mu >= 0):
        raise ParameterError(f"{prefix}.mu", f"got {mu!r}; allowed: a friction coefficient >= 0")
    values["mu"] = float(mu)
    friction = table.get("friction", "ramp")
    if friction not in FRICTION_LAWS:
        raise ParameterError(f"{prefix}.friction", f"got {friction!r}; allowed: {', '.join(FRICTION_LAWS)}")
    values["friction"] = friction
    if "offset" in table:
        off = table["offset"]
        if not isinstance(off, list) or len(off) != 2:
            raise ParameterError(f"{prefix}.offset", f"got {off!r}; allowed: two lengths [x, y], e.g. ['10 um', '0 um']")
        values["offset"] = tuple(u.to_si(v, f"{prefix}.offset[{k}]", u.LENGTH) for k, v in enumerate(off))
    if ("stator_mass" in values) != ("stator_stiffness" in values):
        raise ParameterError(f"{prefix}.stator_mass", "stator_mass and stator_stiffness come together (a stator of "
                             "its own); give both or neither")
    if "stator_damping" in values and "stator_mass" not in values:
        raise ParameterError(f"{prefix}.stator_damping", "only with stator_mass and stator_stiffness")
    if "name" in table:
        if not isinstance(table["name"], str):
            raise ParameterError(f"{prefix}.name", f"got {table['name']!r}; allowed: a string")
        values["name"] = table["name"]
    if "max_penetration" in table:
        values["max_penetration"] = _max_penetration(table["max_penetration"], values["clearance"], prefix)
    return where, values


def _max_penetration(value, clearance: float, prefix: str) -> float:
    """``max_penetration``: a length (``"80 um"``) or a plain number of clearances (``2``), in m, > 0."""
    key = f"{prefix}.max_penetration"
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        v = float(value) * clearance
    else:
        v = u.to_si(value, key, u.LENGTH)
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(key, f"got {value!r}; allowed: a length > 0 (\"80 um\") or a number of clearances > 0")
    return v


def _probe(table: dict, i: int, by: str):
    """A ``[[probe]]``: where (``node`` or ``dofs``, as a contact) and an optional ``name``."""
    prefix = f"probe[{i}]"
    _known(table, PROBE_KEYS, prefix)
    where = _where(table, prefix, by)
    name = table.get("name", "")
    if not isinstance(name, str):
        raise ParameterError(f"{prefix}.name", f"got {name!r}; allowed: a string")
    return where, name


def _unbalance(table: dict, i: int, by: str):
    prefix = f"unbalance[{i}]"
    _known(table, UNBALANCE_KEYS, prefix)
    where = _where(table, prefix, by)
    if "value" not in table:
        raise ParameterError(f"{prefix}.value", f"required; allowed: {u.UNBALANCE.allowed()}")
    value = u.to_si(table["value"], f"{prefix}.value", u.UNBALANCE)
    if value < 0:
        raise ParameterError(f"{prefix}.value", f"got {table['value']!r}; allowed: an unbalance >= 0")
    phase = u.to_si(table["phase"], f"{prefix}.phase", u.ANGLE) if "phase" in table else 0.0
    return where, {"value": value, "phase": phase}


#: the largest .npz read, on disk and its arrays unpacked (docs/ndof.md §3)
MAX_NPZ_BYTES = 2 * 1024**3


def _read_npz(path: Path):
    """M, C, G, K of the .npz ``path`` as float64, each checked before it is read: a regular file of at most
    ``MAX_NPZ_BYTES``, a zip archive whose arrays are real (integer or float, not complex) and unpack to at
    most ``MAX_NPZ_BYTES`` in all; a truncated or garbled archive is refused, naming ``model.file``."""
    import stat
    import zipfile

    allowed = "allowed: an .npz with real arrays M, C, G, K (n × n, SI), e.g. by np.savez"
    try:
        info = path.stat()
    except OSError as exc:
        raise ParameterError("model.file", f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ParameterError("model.file", f"{str(path)!r} is not a regular file (a FIFO, device or folder); {allowed}")
    if info.st_size > MAX_NPZ_BYTES:
        raise ParameterError("model.file", f"{str(path)!r} has {info.st_size:,} bytes; allowed: at most "
                             f"{MAX_NPZ_BYTES:,} bytes (2 GiB)")
    try:
        with zipfile.ZipFile(path) as archive:
            headers = {}
            for member in archive.infolist():
                key = member.filename[:-4] if member.filename.endswith(".npy") else member.filename
                if key in "MCGK" and len(key) == 1:
                    with archive.open(member) as f:
                        version = np.lib.format.read_magic(f)
                        read = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                                else np.lib.format.read_array_header_2_0)
                        headers[key] = read(f)
            missing = [k for k in "MCGK" if k not in headers]
            if missing:
                raise ParameterError("model.file", f"{str(path)!r} lacks array(s) {', '.join(missing)}; {allowed}")
            total = 0
            for key, (shape, _, dtype) in headers.items():
                if dtype.kind not in "fiu":
                    raise ParameterError("model.file", f"{str(path)!r}: array {key} has dtype {dtype} "
                                         f"({'complex: its imaginary part would be dropped' if dtype.kind == 'c' else 'not a real number'}); "
                                         f"{allowed}")
                total += int(np.prod(shape, dtype=object)) * 8
            if total > MAX_NPZ_BYTES:
                raise ParameterError("model.file", f"{str(path)!r}: arrays of {total:,} bytes unpacked as float64; "
                                     f"allowed: at most {MAX_NPZ_BYTES:,} bytes (2 GiB)")
        with np.load(path, allow_pickle=False) as data:
            return tuple(np.array(data[k], dtype=np.float64) for k in "MCGK")
    except ParameterError:
        raise
    except Exception as exc:  # noqa: BLE001 - zipfile, zlib and numpy fail in many ways on a garbled archive
        why = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        raise ParameterError("model.file", f"{str(path)!r} is not a readable .npz ({why[:160]}); {allowed}") from None


def _identity_dofs(dofs, key):
    return tuple(int(d) for d in dofs)


def _dof_list(value, n, key):
    if (not isinstance(value, list) or not value
            or not all(isinstance(d, int) and not isinstance(d, bool) and 0 <= d < n for d in value)):
        raise ParameterError(key, f"got {value!r}; allowed: a list of dof indices in 0 … {n - 1}")
    return value


__all__ = ["KINDS", "from_table"]


def _label(by: str, where) -> str:
    """``"node 12"`` or ``"dofs [0, 1]"``."""
    return f"node {where}" if by == "node" else f"dofs {list(where)}"
