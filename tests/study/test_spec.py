"""Study files: the grid they name, the defaults they fill in, and what they refuse (by key)."""

import math

import numpy as np
import pytest

from rotorrub.model.parameters import ParameterError
from rotorrub.study.spec import example_study_path, load_study, parse_study

BASE = """
[parameters]
e = 0.353
[grid]
speed = { start = 5.0, stop = 7.0, num = 5 }
"""


def test_example_study_is_valid_and_is_the_fig5_sweep():
    study = load_study(example_study_path())
    assert study.dims == ("speed", "mu")
    assert study.shape == (141, 2)
    assert study.axis("speed").values[0] == 1.0 and math.isclose(study.axis("speed").values[-1], 8.0)
    assert study.initial.strategy == "continue-down" and study.initial.along == "speed"
    assert study.settings.periods == 1000 and study.settings.keep == 200
    assert study.fixed["e"] == 0.353 and "mu" not in study.fixed and "speed" not in study.fixed
    assert study.analysis.lyapunov and study.analysis.spectrum
    assert study.text.startswith("# Example study")


def test_ranges_and_lists_give_the_stated_values():
    study = load_study("""
[grid]
speed = { start = 1.0, stop = 2.0, step = 0.25 }
mu = [0.0, 0.05, 0.1]
e = { start = 0.5, stop = 0.3, num = 3 }
""")
    assert study.axis("speed").values == (1.0, 1.25, 1.5, 1.75, 2.0)
    assert study.axis("mu").values == (0.0, 0.05, 0.1)
    np.testing.assert_allclose(study.axis("e").values, [0.5, 0.4, 0.3])
    assert study.shape == (5, 3, 3) and study.size == 45
    # the defaults of MODEL.md §2 fill the fixed parameters
    assert study.fixed["beta"] == 1.32 and study.fixed["friction"] == "ramp"
    p = study.point_parameters((4, 2, 0))
    assert (p.speed, p.mu, p.e) == (2.0, 0.1, 0.5)


def test_a_step_range_includes_stop_despite_rounding():
    study = load_study("[grid]\nspeed = { start = 1.0, stop = 8.0, step = 0.05 }\n")
    assert study.shape == (141,)


def test_speed_may_be_fixed_and_friction_laws_swept():
    study = load_study("[parameters]\nspeed = 6.9\n[grid]\nfriction = ['ramp', 'tanh']\nmu = [0.1]\n")
    assert study.dims == ("friction", "mu") and study.fixed["speed"] == 6.9
    assert study.point_parameters((1, 0)).friction == "tanh"


def test_defaults_of_settings_analysis_and_initial_state():
    study = load_study(BASE)
    assert study.settings.periods == 1000 and study.settings.keep == 200
    assert study.initial.strategy == "rest" and study.initial.x0 == (0.0, 0.0, 0.0, 0.0)
    assert study.analysis.motion and study.analysis.spectrum and not study.analysis.lyapunov
    f = study.analysis.frequency
    assert f[0] == -10.0 and f[-1] == 10.0 and f.size == 1001 and f[500] == 0.0
    assert study.batch == 5  # the task axis is shorter than 16


def test_multi_start_options():
    study = load_study(BASE + "[initial]\nstrategy = 'multi-start'\nstarts = 5\nradius = 3.0\n")
    assert study.starts == 5 and study.initial.radius == 3.0 and study.initial.include_rest


def test_fingerprint_ignores_execution_and_description_only():
    a = load_study(BASE)
    b = load_study(BASE + "[execution]\nbatch = 2\n[study]\ndescription = 'other words'\n")
    c = load_study(BASE + "[settings]\nrtol = 1e-9\n")
    assert a.fingerprint() == b.fingerprint()
    assert a.fingerprint() != c.fingerprint()


def test_load_study_reads_a_path(tmp_path):
    path = tmp_path / "my-study.toml"
    path.write_text(BASE)
    study = load_study(path)
    assert study.name == "my-study" and study.shape == (5,)
    assert load_study(str(path)).text == BASE


@pytest.mark.parametrize(
    "text, key",
    [
        (BASE + "[grids]\n", "grids"),
        (BASE.replace("[grid]", "[grid]\nsped = [1.0]"), "grid.sped"),
        (BASE + "[settings]\nperiod = 100\n", "settings.period"),
        (BASE + "[settings]\nkeep = 2000\n", "settings.keep"),
        (BASE + "[settings]\nrtol = -1\n", "settings.rtol"),
        (BASE + "[initial]\nstrategy = 'upwards'\n", "initial.strategy"),
        (BASE + "[initial]\nstrategy = 'continue-up'\nalong = 'mu'\n", "initial.along"),
        (BASE + "[initial]\nstarts = 4\n", "initial.starts"),
        (BASE + "[initial]\nstrategy = 'multi-start'\nstarts = 0\n", "initial.starts"),
        (BASE + "[initial]\nx0 = [1, 2]\n", "initial.x0"),
        (BASE + "[analysis]\nfmax = -1.0\n", "analysis.fmax"),
        (BASE + "[analysis]\nlyapunov = 'yes'\n", "analysis.lyapunov"),
        (BASE + "[analysis]\nwaterfall = true\n", "analysis.waterfall"),
        (BASE + "[execution]\nbatch = 0\n", "execution.batch"),
        (BASE + "[execution]\nthreads = 2\n", "execution.threads"),
        (BASE + "[study]\nseed = -1\n", "study.seed"),
        (BASE.replace("e = 0.353", "zeta = -0.1"), "parameters.zeta"),
        (BASE.replace("e = 0.353", "colour = 1"), "parameters.colour"),
        (BASE.replace("e = 0.353", "speed = 3.0"), "parameters.speed"),
        ("[parameters]\ne = 0.3\n", "parameters.speed"),
        ("[grid]\nspeed = [0.0, 1.0]\n", "grid.speed"),
        ("[grid]\nspeed = [1.0, 1.0]\n", "grid.speed"),
        ("[grid]\nspeed = []\n", "grid.speed"),
        ("[grid]\nspeed = { start = 1.0, stop = 2.0 }\n", "grid.speed"),
        ("[grid]\nspeed = { start = 1.0, stop = 2.0, num = 3, step = 0.5 }\n", "grid.speed"),
        ("[grid]\nspeed = { start = 1.0, stop = 2.0, step = -0.5 }\n", "grid.speed.step"),
        ("[grid]\nspeed = { start = 1.0, stop = 2.0, num = 3, end = 4 }\n", "grid.speed.end"),
        ("[grid]\nspeed = 'fast'\n", "grid.speed"),
        ("[grid]\nspeed = [1.0]\nfriction = ['coulomb']\n", "grid.friction"),
        ("[grid]\nspeed = [1.0, 3.0, 2.0]\n[initial]\nstrategy = 'continue-up'\n", "grid.speed"),
        ("[grid]\nspeed = [1.0]\n[initial]\nstrategy = 'rest'\nalong = 'speed'\n", "initial.along"),
        ("this is not toml", "study"),
    ],
)
def test_unknown_keys_and_bad_values_are_refused_by_name(text, key):
    with pytest.raises(ParameterError) as err:
        load_study(text)
    assert err.value.field == key, str(err.value)
    assert "allowed" in str(err.value) or key == "study"


def test_the_message_lists_what_is_allowed():
    with pytest.raises(ParameterError, match="rest, continue-up, continue-down, multi-start"):
        load_study(BASE + "[initial]\nstrategy = 'upwards'\n")
    with pytest.raises(ParameterError, match="periods, keep, samples_per_period"):
        load_study(BASE + "[settings]\nperiod = 100\n")


def test_parse_study_takes_plain_tables():
    study = parse_study({"grid": {"speed": [3.0, 4.0]}, "settings": {"periods": 100, "keep": 20}})
    assert study.shape == (2,) and study.settings.keep == 20
