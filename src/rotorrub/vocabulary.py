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
"""

from __future__ import annotations

from enum import Enum, IntEnum


class SolverStatus(IntEnum):
    """How :func:`rotorrub.solver.integrator.integrate` ended; ``message`` says what to change."""

    OK = 0
    NONFINITE = 1
    STEP_UNDERFLOW = 2
    MAX_STEPS = 3

    @property
    def message(self) -> str:
        return _SOLVER_MESSAGES[self]


_SOLVER_MESSAGES = {
    SolverStatus.OK: "ok",
    SolverStatus.NONFINITE: "non-finite state (the solution blew up; check the parameters)",
    SolverStatus.STEP_UNDERFLOW: "step size underflow (the problem is too stiff or discontinuous for these tolerances; "
    "try looser rtol/atol)",
    SolverStatus.MAX_STEPS: "step budget exceeded (try increasing max_steps or loosening rtol/atol)",
}


class PointStatus(IntEnum):
    """A grid point in a results store: not computed yet, computed, or failed with a recorded reason."""

    PENDING = 0
    OK = 1
    FAILED = 2

    @property
    def label(self) -> str:
        return self.name.lower()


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


_MOTION_BY_LABEL = {m.name.lower(): m for m in Motion}


class Periodicity(str, Enum):
    """The kind of a Poincaré sequence; a periodic one is written ``period-N`` with its period ``N``."""

    PERIODIC = "period"
    QUASI_PERIODIC = "quasi-periodic"
    CHAOTIC = "chaotic"

    def label(self, period: int | None = None) -> str:
        return f"period-{period}" if self is Periodicity.PERIODIC else self.value

    @classmethod
    def parse(cls, label: str | None) -> tuple["Periodicity | None", int | None]:
        """``("period-3")`` → ``(PERIODIC, 3)``; ``"quasi-periodic"`` → ``(QUASI_PERIODIC, None)``; empty → ``(None, None)``."""
        if not label:
            return None, None
        if label.startswith("period-"):
            return cls.PERIODIC, int(label.split("-", 1)[1])
        return cls(label), None


class Verdict(str, Enum):
    """How a claim of the paper compares with ours; a ``DIFFERS`` verdict carries its reason beside it."""

    AGREES = "agrees"
    AGREES_FFT = "agrees within FFT resolution"
    DIFFERS = "differs"

    @property
    def agrees(self) -> bool:
        return self is not Verdict.DIFFERS


__all__ = ["SolverStatus", "PointStatus", "Motion", "Periodicity", "Verdict"]
