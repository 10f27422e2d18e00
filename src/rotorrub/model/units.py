"""Physical quantities at the front door (docs/units.md), with pint.

A value given as a string with units (``"25 kg"``, ``"2.5e6 N/m"``, ``"0.2 mm"``,
``"3000 rpm"``) is parsed once, checked against the dimension its field
expects, and turned into a plain float in SI units (kg, m, s, rad). Nothing
downstream sees pint: the kernels get the nondimensional record of
:mod:`rotorrub.model.parameters`, the outputs convert back with
:func:`to_unit` for display.

Angles are dimensionless in pint (rad = 1), so ``"2e4 N*m"`` and
``"2e4 N*m/rad"`` are the same angular stiffness, and ``"100 N*m/deg"``
converts by 180/π. A spin speed must name its angle (``rpm``, ``rad/s``,
``rev/s``, ``deg/s``): ``"50 Hz"`` or ``"50 1/s"`` is refused, because
pint reads Hz as 1/s (= 1 rad/s), not as one revolution a second.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from .parameters import ParameterError, _shown


@lru_cache(maxsize=1)
def registry():
    """The one pint :class:`~pint.UnitRegistry` of rotorrub (``rev`` = one revolution)."""
    import pint

    ureg = pint.UnitRegistry()
    ureg.define("rev = revolution")
    return ureg


@dataclass(frozen=True)
class Dimension:
    """What a field measures: its SI unit (the float it is converted to) and an example."""

    name: str  # in words: "a length"
    si: str  # the SI unit the value is converted to, as pint spells it
    example: str

    def allowed(self) -> str:
        return f"{self.name} [{self.si}], e.g. {self.example!r}"


LENGTH = Dimension("a length", "m", "0.2 mm")
MASS = Dimension("a mass", "kg", "25 kg")
INERTIA = Dimension("a moment of inertia", "kg*m**2", "0.1 kg*m^2")
ANGULAR_STIFFNESS = Dimension("an angular stiffness", "N*m/rad", "2e4 N*m/rad")
STIFFNESS = Dimension("a stiffness", "N/m", "2.5e6 N/m")
ANGULAR_DAMPING = Dimension("an angular damping", "N*m*s/rad", "5 N*m*s/rad")
DAMPING = Dimension("a damping coefficient", "N*s/m", "40 N*s/m")
HC_DAMPING = Dimension("a Hunt-Crossley damping (per unit penetration)", "N*s/m**2", "2e5 N*s/m^2")
ACCELERATION = Dimension("an acceleration", "m/s**2", "9.81 m/s^2")
SPEED = Dimension("a spin speed", "rad/s", "3000 rpm")


#: the longest quantity text read (a number, a unit and a few operators fit many times over)
MAX_TEXT = 200
#: the largest |exponent| of a power (``m^1.5``, ``s**-2``); a power of a power is refused
MAX_EXPONENT = 10
#: the largest |magnitude| of a number or of a power's result, checked before the power is evaluated
MAX_MAGNITUDE = 1e300


class _Refused(Exception):
    """Why a quantity text is not read (the walk of :func:`quantity`)."""


def quantity(text: str, field: str):
    """``text`` as a pint Quantity; a ParameterError naming ``field`` if it is not a bounded quantity.

    The text is read by a walk of its syntax tree (after pint's own
    preprocessing: ``^`` is ``**``, ``"2 N m"`` is ``2*N*m``), never by
    evaluating it: numbers, unit names, ``+ - * /`` and powers whose exponent
    is a number literal with ``|exponent| <= MAX_EXPONENT`` (no power of a
    power: ``"10**10**10 rpm"`` is refused at once), every number and power
    within ``MAX_MAGNITUDE`` before it is computed, at most ``MAX_TEXT``
    characters. ``nan`` and ``inf`` read as themselves (the caller refuses a
    value that is not finite).
    """
    allowed = (f"allowed: a number and a unit, e.g. '25 kg' (numbers, units, + - * / and powers with "
               f"|exponent| <= {MAX_EXPONENT})")
    if not isinstance(text, str):
        raise ParameterError(field, f"got {_shown(text)}, not a quantity; {allowed}")
    if len(text) > MAX_TEXT:
        raise ParameterError(field, f"got {_shown(text)}, longer than {MAX_TEXT} characters; {allowed}")
    try:
        q = _evaluate(_parse(text))
    except _Refused as exc:
        raise ParameterError(field, f"got {_shown(text)}, {exc}; {allowed}") from None
    except Exception as exc:  # noqa: BLE001 - pint fails in many ways (UndefinedUnitError, DimensionalityError ...)
        why = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        raise ParameterError(field, f"got {_shown(text)}, not a quantity pint can read ({why[:120]}); "
                                    f"{allowed}") from None
    if not isinstance(q, registry().Quantity):  # a bare number
        q = registry().Quantity(q)
    return q


def _parse(text: str):
    import ast

    from pint.util import string_preprocessor

    try:
        return ast.parse(_with_products(string_preprocessor(text).strip()), mode="eval").body
    except (SyntaxError, ValueError, MemoryError, RecursionError):
        raise _Refused("not a quantity pint can read") from None


def _with_products(text: str) -> str:
    """``text`` with the implicit products made explicit (``"2 N m"`` → ``"2 * N * m"``): pint < 0.26's
    preprocessor inserted them, 0.26 leaves them to its own tokenizer. Tokens only, nothing evaluated."""
    import io
    import tokenize

    try:
        tokens = [t for t in tokenize.generate_tokens(io.StringIO(text).readline)
                  if t.type not in (tokenize.NEWLINE, tokenize.NL, tokenize.ENDMARKER, tokenize.INDENT,
                                    tokenize.DEDENT)]
    except (tokenize.TokenError, IndentationError, SyntaxError):
        raise _Refused("not a quantity pint can read") from None
    out: list[str] = []
    prev = None
    for tok in tokens:
        if (prev is not None and _ends_operand(prev) and _starts_operand(tok)
                and not (prev.type == tokenize.NAME and tok.string == "(")):  # a call stays a call (refused)
            out.append("*")
        out.append(tok.string)
        prev = tok
    return " ".join(out)


def _ends_operand(tok) -> bool:
    import tokenize

    return tok.type in (tokenize.NUMBER, tokenize.NAME) or (tok.type == tokenize.OP and tok.string == ")")


def _starts_operand(tok) -> bool:
    import tokenize

    return tok.type in (tokenize.NUMBER, tokenize.NAME) or (tok.type == tokenize.OP and tok.string == "(")


def _evaluate(node):
    """The value of an allowed syntax tree (:func:`quantity`): a float or a pint Quantity."""
    import ast

    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return _bounded(node.value)
    if isinstance(node, ast.Name):
        if node.id in ("nan", "inf"):
            return float(node.id)
        return registry().Quantity(1, registry().Unit(node.id))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
        value = _evaluate(node.operand)
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
        exponent = _exponent(node.right)
        if any(isinstance(n, ast.BinOp) and isinstance(n.op, ast.Pow) for n in ast.walk(node.left)):
            raise _Refused("a power of a power")
        base = _evaluate(node.left)
        magnitude = abs(float(getattr(base, "magnitude", base)))
        if magnitude != 0.0 and math.isfinite(magnitude) and abs(exponent * math.log10(magnitude)) > 300:
            raise _Refused(f"a power beyond {MAX_MAGNITUDE:g}")
        if magnitude == 0.0 and exponent < 0:
            raise _Refused("zero to a negative power")
        return base**exponent
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div)):
        left, right = _evaluate(node.left), _evaluate(node.right)
        if isinstance(node.op, ast.Div) and float(getattr(right, "magnitude", right)) == 0.0:
            raise _Refused("a division by zero")
        op = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
              ast.Div: lambda a, b: a / b}[type(node.op)]
        return op(left, right)
    what = type(node.op if isinstance(node, (ast.BinOp, ast.UnaryOp)) else node).__name__
    raise _Refused(f"{what.lower()} is not allowed in a quantity")


def _exponent(node) -> float:
    """A power's exponent: a number literal (signed), or a ratio of two, with ``|value| <= MAX_EXPONENT``."""
    import ast

    sign = 1.0
    while isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
        sign = -sign if isinstance(node.op, ast.USub) else sign
        node = node.operand
    if (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div)
            and all(isinstance(n, ast.Constant) and type(n.value) in (int, float) for n in (node.left, node.right))
            and node.right.value != 0):
        value = float(node.left.value) / float(node.right.value)
    elif isinstance(node, ast.Constant) and type(node.value) in (int, float):
        value = float(node.value)
    else:
        raise _Refused("an exponent that is not a number")
    if not (math.isfinite(value) and abs(value) <= MAX_EXPONENT):
        raise _Refused(f"exponent {value:g}")
    return sign * value


def _bounded(value: int | float) -> float:
    try:
        v = float(value)
    except OverflowError:
        raise _Refused(f"a number beyond {MAX_MAGNITUDE:g}") from None
    if abs(v) > MAX_MAGNITUDE:  # a literal past float's range reads as inf
        raise _Refused(f"a number beyond {MAX_MAGNITUDE:g}")
    return v


def to_si(value, field: str, dimension: Dimension) -> float:
    """The float of ``value`` in ``dimension.si``; a ParameterError naming the field and the dimension.

    ``value`` is a string with units. A bare number is accepted only if it is 0
    (unambiguous in any unit); anything else needs its unit.
    """
    if isinstance(value, bool):
        raise ParameterError(field, f"got {value!r}; allowed: {dimension.allowed()}")
    if isinstance(value, (int, float)):
        if value == 0:
            return 0.0
        raise ParameterError(field, f"got {value!r} without a unit; allowed: {dimension.allowed()}")
    if not isinstance(value, str):
        raise ParameterError(field, f"got {value!r}; allowed: {dimension.allowed()}")
    q = quantity(value, field)
    target = registry().Unit(dimension.si)
    if q.dimensionality != target.dimensionality:
        got = "no unit" if q.dimensionless else f"dimension {q.dimensionality}"
        raise ParameterError(
            field, f"got {value!r} ({got}); expected dimension {target.dimensionality}: "
            f"allowed: {dimension.allowed()}",
        )
    if dimension is SPEED and "radian" not in dict(q.to_base_units().unit_items()):
        raise ParameterError(
            field, f"got {value!r}: a frequency without an angle is ambiguous for a spin speed "
            f"(pint reads Hz as rad/s); allowed: {dimension.allowed()}, or 'rev/s'",
        )
    v = float(q.to(target).magnitude)
    if not math.isfinite(v):
        raise ParameterError(field, f"got {value!r}, not finite; allowed: {dimension.allowed()}")
    return v


def to_unit(value_si: float, si: str, unit: str) -> float:
    """Convert an SI float (in unit ``si``) to ``unit`` for display (``"rpm"``, ``"um"``, ``"Hz"``...)."""
    return float(registry().Quantity(value_si, si).to(unit).magnitude)
