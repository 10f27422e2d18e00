"""The project's codes, each defined once: what a run, a point, a motion and a claim can be.

Every code is an enum whose integer value is the one stored (in the kernels'
return values, in the Zarr store's ``flag_values``) and whose ``label`` is the
name written in JSON, figures and the report. Callers of the kernels, the
store, the plots and the report all use these; nothing else spells them.

* :class:`SolverStatus` — how an integration ended (the integrator's return code);
* :class:`PointStatus` — the state of a grid point in a store;
* :class:`Motion` — the motion class of a response (docs/model.md, "Motion classes");
* :class:`Periodicity` — the kind of its Poincaré sequence;
* :class:`Verdict` — how a claim of the paper compares with our result.

:func:`finite_or_none` is the one conversion of a number to its JSON form
(``None`` where it is not finite).
"""

from __future__ import annotations

import math
from enum import Enum, IntEnum
from typing import Any


def finite_or_none(value: Any) -> float | None:
    """``float(value)`` when it is a finite number, else ``None`` (JSON has no NaN or infinity)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


class SolverStatus(IntEnum):
    """How :func:`rotorrub.solver.integrator.integrate` ended; ``message`` says what to change."""

    OK = 0
    NONFINITE = 1
    STEP_UNDERFLOW = 2
    MAX_STEPS = 3

    @property
    def message(self) -> str:
        return _SOLVER_MESSAGES[self]

    @property
    def text(self) -> str:
        """The status as a run reports it: ``"ok"`` or ``"failed: <message>"``."""
        return "ok" if self is SolverStatus.OK else f"failed: {self.message}"

    @classmethod
    def from_text(cls, text: str) -> "SolverStatus | None":
        """The member whose :attr:`text` is ``text`` (a :class:`~rotorrub.solver.simulate.Response`'s
        ``status``); ``None`` for any other text."""
        return _SOLVER_BY_TEXT.get(text)


_SOLVER_MESSAGES = {
    SolverStatus.OK: "ok",
    SolverStatus.NONFINITE: "non-finite state (the solution blew up; check the parameters)",
    SolverStatus.STEP_UNDERFLOW: "step size underflow (the problem is too stiff or discontinuous for these tolerances; "
    "try looser rtol/atol)",
    SolverStatus.MAX_STEPS: "step budget exceeded (try increasing max_steps or loosening rtol/atol)",
}


_SOLVER_BY_TEXT = {m.text: m for m in SolverStatus}


class PointStatus(IntEnum):
    """A grid point in a results store: not computed yet, computed, or failed with a recorded reason."""

    PENDING = 0
    OK = 1
    FAILED = 2

    @property
    def label(self) -> str:
        return self.name.lower()

    @classmethod
    def labels(cls) -> tuple[str, ...]:
        """All labels in stored-value order (``flag_meanings``)."""
        return tuple(m.label for m in cls)


class Motion(IntEnum):
    """The motion class of a response; ``NOT_ANALYSED`` is the stored value of a point without one."""

    NOT_ANALYSED = 0
    NO_CONTACT = 1
    BOUNCING = 2
    FULL_RUB_FORWARD = 3
    FULL_RUB_BACKWARD = 4

    @property
    def label(self) -> str:
        return self.name.lower()

    @classmethod
    def from_label(cls, label: str | None) -> "Motion":
        """The member named ``label`` (``None`` or an unknown label: ``NOT_ANALYSED``)."""
        return _MOTION_BY_LABEL.get(label, cls.NOT_ANALYSED)

    @classmethod
    def labels(cls) -> tuple[str, ...]:
        """All labels in stored-value order (``flag_meanings``)."""
        return tuple(m.label for m in cls)

    @classmethod
    def decode(cls, codes):
        """Stored codes (any array shape) to an object array of their labels."""
        import numpy as np

        return np.asarray(cls.labels(), dtype=object)[np.asarray(codes, dtype=int)]


_MOTION_BY_LABEL = {m.name.lower(): m for m in Motion}


class Periodicity(str, Enum):
    """The kind of a Poincaré sequence; a periodic one is written ``period-N`` with its period ``N``.

    ``UNSETTLED``: the kept window is still drifting (a decaying free vibration, a slow
    approach to an attractor): no attractor can be named yet (docs/model.md §5,
    :func:`rotorrub.analysis.motion.drift_details`).
    """

    PERIODIC = "period"
    QUASI_PERIODIC = "quasi-periodic"
    CHAOTIC = "chaotic"
    UNSETTLED = "unsettled"

    @classmethod
    def labels(cls) -> tuple[str, ...]:
        """The non-periodic labels and the pattern of the periodic ones, as a store documents them."""
        return ("period-N", *(m.value for m in cls if m is not cls.PERIODIC))

    def label(self, period: int | None = None) -> str:
        return f"period-{period}" if self is Periodicity.PERIODIC else self.value

    @classmethod
    def parse(cls, label: str | None) -> tuple["Periodicity | None", int | None]:
        """``("period-3")`` → ``(PERIODIC, 3)``; ``"quasi-periodic"`` → ``(QUASI_PERIODIC, None)``;
        ``"unsettled"`` → ``(UNSETTLED, None)``; empty → ``(None, None)``."""
        if not label:
            return None, None
        if label.startswith("period-"):
            return cls.PERIODIC, int(label.split("-", 1)[1])
        return cls(label), None


class Verdict(str, Enum):
    """How a claim of the paper compares with ours; the reason is kept beside it, never inside.

    A claim row (:mod:`rotorrub.paper.claims`) has ``verdict`` (the value of a
    member) and ``reason``: why it differs, which part agrees
    (``AGREES_IN_PART``), or a qualification of an agreement (which start
    reached it). :meth:`text` writes the two for a reader.
    """

    AGREES = "agrees"
    AGREES_FFT = "agrees within FFT resolution"
    AGREES_IN_PART = "agrees in part"
    DIFFERS = "differs"

    @property
    def agrees(self) -> bool:
        """Whether the claim holds (fully, or within the FFT resolution)."""
        return self in (Verdict.AGREES, Verdict.AGREES_FFT)

    def text(self, reason: str = "") -> str:
        """``"agrees"``, ``"agrees (<reason>)"``, ``"differs: <reason>"``, ``"agrees in part (<reason>)"``."""
        if not reason:
            return self.value
        if self is Verdict.DIFFERS:
            return f"{self.value}: {reason}"
        return f"{self.value} ({reason})"


__all__ = ["SolverStatus", "PointStatus", "Motion", "Periodicity", "Verdict", "finite_or_none"]
