"""Attractor shares of any model (rotorrub.transients.model_shares, docs/shares.md)."""

from pathlib import Path

import numpy as np
import pytest

from rotorrub.model.files import load_model
from rotorrub.model.parameters import ParameterError, RotorParameters, SimulationSettings
from rotorrub.transients.model_shares import model_shares
from rotorrub.transients.shares import attractor_shares
from rotorrub.vocabulary import Motion

# the overhung rotor written as matrices, term by term the built-in (states q = (X, Y) = (φy, −φx))
MATRICES = Path(__file__).resolve().parents[2] / "examples" / "overhung-as-matrices.toml"


@pytest.fixture(scope="module")
def matrices():
    return load_model(MATRICES).replace(speed=3.39)


@pytest.fixture(scope="module")
def shares(matrices):
    return model_shares(matrices, "speed", [3.39], n=24, disturbance="box:q1=-2:2,q2=-2:2", seed=5, workers=0)


def test_the_matrices_model_classifies_each_start_as_the_built_in_rotor_does(shares):
    """The same initial states through the model path and the built-in path (φx = −q2, φy = q1, and the
    velocities alike): the same motion class start by start at Ω = 3.39, ê = 0.353, μ = 0.1."""
    q = shares.draws
    built_in = np.stack([-q[:, 1], q[:, 0], -q[:, 3], q[:, 2]], axis=1)
    ref = attractor_shares(RotorParameters(speed=3.39, e=0.353, mu=0.1), "speed", [3.39], starts=built_in,
                           workers=0)
    motion = np.array([t["motion"] for t in shares.tracks])[shares.labels[0]]
    ref_motion = np.array([t["motion"] for t in ref.tracks])[ref.labels[0]]
    assert np.array_equal(motion, ref_motion)
    assert Motion.FULL_RUB_BACKWARD in set(motion) and Motion.NO_CONTACT in set(motion)


def test_model_shares_are_the_same_with_two_workers(matrices, shares):
    other = model_shares(matrices, "speed", [3.39], n=24, disturbance="box:q1=-2:2,q2=-2:2", seed=5, workers=2)
    assert np.array_equal(other.labels, shares.labels)
    assert [t["features"] for t in other.tracks] == [t["features"] for t in shares.tracks]
    assert other.to_dict()["params"]["name"] == "overhung-as-matrices"


@pytest.mark.parametrize("kwargs, field", [
    ({"along": "e"}, "along"), ({"disturbance": "box:phi_x=-1:1"}, "disturbance"), ({"n": 0}, "n"),
    ({"values": [np.nan]}, "values"),
])
def test_bad_arguments_name_the_field(matrices, kwargs, field):
    args = {"along": "speed", "values": [3.39], **kwargs}
    with pytest.raises(ParameterError, match=field):
        model_shares(matrices, settings=SimulationSettings(periods=10, keep=5), **args)
