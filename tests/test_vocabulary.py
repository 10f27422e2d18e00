"""The project's codes (rotorrub.vocabulary) agree with what the kernels return and the store holds."""

import math

import numpy as np
import pytest

from rotorrub.vocabulary import Motion, Periodicity, PointStatus, SolverStatus, Verdict, finite_or_none


def test_solver_codes_are_the_integrators_return_values():
    from rotorrub.solver import integrator

    for member in SolverStatus:
        assert getattr(integrator, f"STATUS_{member.name}") == member.value
        assert integrator.STATUS_MESSAGES[member.value] == member.message
    assert SolverStatus.from_text("ok") is SolverStatus.OK
    assert SolverStatus.from_text(SolverStatus.MAX_STEPS.text) is SolverStatus.MAX_STEPS
    assert SolverStatus.from_text("failed: something else") is None


def test_the_store_declares_the_vocabularys_codes(study_toml):
    from rotorrub.study.spec import load_study
    from rotorrub.study.store import variables

    study = load_study(study_toml(grid={"speed": [3.0, 4.0]}))
    attrs = {v.name: v.attrs for v in variables(study)}
    assert attrs["status"]["flag_meanings"].split() == list(PointStatus.labels()) == ["pending", "ok", "failed"]
    assert attrs["status"]["flag_values"] == [int(s) for s in PointStatus]
    assert attrs["motion"]["flag_meanings"].split() == list(Motion.labels())
    assert attrs["motion"]["flag_values"] == [int(m) for m in Motion]


def test_motion_labels_decode_and_encode():
    from rotorrub.analysis.motion import MOTIONS

    assert MOTIONS == ("no_contact", "bouncing", "full_rub_forward", "full_rub_backward")
    assert [Motion.from_label(m) for m in MOTIONS] == [1, 2, 3, 4]
    assert Motion.from_label(None) is Motion.NOT_ANALYSED and Motion.from_label("spinning") is Motion.NOT_ANALYSED
    np.testing.assert_array_equal(Motion.decode(np.array([[0, 4], [1, 2]], dtype=np.int8)),
                                  np.array([["not_analysed", "full_rub_backward"], ["no_contact", "bouncing"]], object))


def test_periodicity_labels_round_trip():
    assert Periodicity.PERIODIC.label(3) == "period-3"
    assert Periodicity.parse("period-3") == (Periodicity.PERIODIC, 3)
    assert Periodicity.parse(Periodicity.QUASI_PERIODIC.label()) == (Periodicity.QUASI_PERIODIC, None)
    assert Periodicity.parse("") == (None, None)


def test_verdicts_keep_the_reason_apart():
    assert Verdict.AGREES.text() == "agrees" and Verdict.DIFFERS.text("no whirl") == "differs: no whirl"
    assert Verdict.AGREES.text("from a seeded start") == "agrees (from a seeded start)"
    assert Verdict.AGREES.agrees and Verdict.AGREES_FFT.agrees
    assert not Verdict.DIFFERS.agrees and not Verdict.AGREES_IN_PART.agrees


@pytest.mark.parametrize("value, expected", [(1.5, 1.5), (np.float32(2.0), 2.0), (3, 3.0), (None, None),
                                             (math.nan, None), (math.inf, None), (np.float64(-np.inf), None)])
def test_finite_or_none(value, expected):
    out = finite_or_none(value)
    assert out == expected and (out is None or type(out) is float)
