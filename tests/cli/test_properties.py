"""Property-based tests over random command lines for `run` and `campbell` (Hypothesis).

Whatever the arguments — valid values, values out of range, text that is not a
number, integral floats, huge exponents — every outcome is one of:

* a result: exit code 0 and the output (strict JSON for ``--json``: no NaN or Infinity);
* a recorded failure: exit code 1 (``run``) with the status ``failed: <reason>`` in the report;
* a usage error: exit code 2, one line ``Error: <field>: …`` naming one of the given options
  and what it allows, nothing on stdout;

and never a traceback. Runs are kept short (``--periods`` ≤ 20, a step budget
≤ 200 000), so every example finishes in well under a second.
"""

import contextlib
import io
import json
import re
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, event, given, settings, strategies as st

from rotorrub.cli import main
from rotorrub.cli.run import _MODEL_FLAGS as MODEL_FLAGS  # the command line's flag → field names
from rotorrub.model.parameters import MODEL_FIELDS

SETTINGS = settings(max_examples=40, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])

NOT_NUMBERS = ["abc", "", "nan", "inf", "-inf", "1e400", "0x10", "1,2", " ", "--"]


def floats(low, high):
    return st.floats(min_value=low, max_value=high, allow_nan=False).map(lambda v: f"{v:.6g}")


def bad_numbers(*extra):
    return st.sampled_from([*NOT_NUMBERS, *extra])


# The model options' valid and invalid values come from the metadata the library validates with
# (MODEL_FIELDS: the bounds); CAPS keep the valid runs short and physical.
CAPS = {"speed": 8.0, "e": 1.0, "mu": 0.3, "zeta": 0.1, "beta": 3.0, "m": 2.0, "Jp": 0.5, "g": 0.5, "R": 2.0,
        "v_min": 0.1, "speed_rate": 0.0}  # a speed ramp is a run-up, not an operating point


def model_option(name):
    spec = MODEL_FIELDS[name]
    low = 0.0 if spec.low is None else spec.low
    low = low + 0.5 if spec.low_open and name == "speed" else low + 1e-3 if spec.low_open else low
    cap = CAPS.get(name, 0.1)  # a field added later: small values
    high = cap if spec.high is None else min(spec.high, cap)
    bad = []
    if spec.low is not None:
        bad += [f"{spec.low - 1:g}", f"{spec.low - 1e-9:.12g}"] + ([f"{spec.low:g}"] if spec.low_open else [])
    if spec.high is not None:
        bad += [f"{spec.high * 1.01 + 1e-9:.12g}", "1e300"]
    return floats(low, high), bad_numbers(*bad), spec.default is not None


RUN_OPTIONS = {
    **{f"--{flag}": model_option(name) for flag, name in MODEL_FLAGS.items()},
    "--friction": (st.sampled_from(["ramp", "tanh"]), st.sampled_from(["viscous", "", "RAMP"]), True),
    "--periods": (st.sampled_from(["20", "10", "1e1"]), st.sampled_from(["0", "-3", "2.5", "1e400", "abc", "1" + "0" * 40]), False),
    "--keep": (st.sampled_from(["5", "1", "2e0", "10"]), st.sampled_from(["30", "0", "x", "1.5"]), True),
    "--samples-per-period": (st.sampled_from(["16", "4", "8", "1e1"]), st.sampled_from(["0", "2e6", "0.5", "1e7"]), True),
    "--rtol": (st.sampled_from(["1e-6", "1e-9", "1e-4"]), st.sampled_from(["0", "2", "abc", "-1e-8"]), True),
    "--atol": (st.sampled_from(["1e-8", "1e-12"]), st.sampled_from(["0", "nan", "-1"]), True),
    "--max-steps": (st.sampled_from(["200000", "50", "1e5"]), st.sampled_from(["abc", "0", "1e20", "2.5"]), False),
    "--x0": (st.sampled_from(["0,0,0,0", "0.5,0,0,0", "0,0,0.2,-0.1"]),
             st.sampled_from(["1,2", "1e307,0,0,0", "a,b,c,d", "0,0,0,nan"]), True),
}

# flag → the field name a usage error must start with
FIELDS = {flag: flag[2:].replace("-", "_") for flag in RUN_OPTIONS}
FIELDS.update({"--speeds": "speeds", "--radius": "radius", "--plot": "plot"})


def command_line(data, options):
    """Options drawn all valid, with exactly one invalid, or each at random."""
    mode = data.draw(st.sampled_from(["valid", "one invalid", "any"]), label="mode")
    bad = data.draw(st.sampled_from(sorted(options)), label="invalid option") if mode == "one invalid" else None
    argv, given_flags = [], []
    for flag, (valid, invalid, is_optional) in options.items():
        if flag != bad and is_optional and not data.draw(st.booleans(), label=f"give {flag}"):
            continue
        if flag == bad:
            value = data.draw(invalid, label=flag)
        elif mode == "any":
            value = data.draw(st.one_of(valid, invalid), label=flag)
        else:
            value = data.draw(valid, label=flag)
        given_flags.append(flag)
        argv += [flag, value]
    return argv, given_flags, mode


TMP = Path(tempfile.mkdtemp(prefix="rotorrub-properties-"))


def call(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(argv)
        except SystemExit as exc:
            code = exc.code
        else:
            code = 0
    return code, out.getvalue(), err.getvalue()


def strict_json(text):
    def refuse(name):
        raise AssertionError(f"{name} in the JSON output")

    return json.loads(text, parse_constant=refuse)


def check_usage_error(code, out, err, given):
    assert "Traceback" not in err
    assert out == "", out
    match = re.match(r"Error: ([A-Za-z_0-9]+): ", err)
    assert match, err
    assert match.group(1) in {FIELDS[flag] for flag in given}, (match.group(1), given, err)
    assert "allowed" in err, err
    assert err.count("\n") == 1, err


@SETTINGS
@given(data=st.data(), as_json=st.booleans(), lyapunov=st.booleans())
def test_run_answers_every_command_line(data, as_json, lyapunov):
    options, given_flags, mode = command_line(data, RUN_OPTIONS)
    argv = ["run", *options]
    if as_json:
        argv.append("--json")
    if lyapunov:
        argv.append("--lyapunov")
    code, out, err = call(argv)
    event(f"exit {code}")
    assert code in (0, 1, 2), (code, err)
    if mode == "valid":
        assert code != 2, err
    if mode == "one invalid":
        assert code == 2, (argv, out)
    if code == 2:
        check_usage_error(code, out, err, given_flags)
        return
    assert "Traceback" not in err
    if as_json:
        report = strict_json(out)
        status = report["status"]
    else:
        status = re.search(r"^status +(.*)$", out, re.M).group(1)
    if code == 0:
        assert status == "ok", out
        if as_json:
            assert len(report["poincare"]) == report["settings"]["keep"]
            assert report["motion"] in ("no_contact", "bouncing", "full_rub_forward", "full_rub_backward")
    else:
        assert re.match(r"failed: \S", status), status  # a recorded failure with its reason


GOOD_SPEEDS = st.one_of(
    st.builds(lambda a, b, step: f"{a}:{b}:{step}", st.sampled_from(["0", "1", "2.5"]),
              st.sampled_from(["8", "3", "1e3"]), st.sampled_from(["0.5", "1", "0.25", "10"])),
    st.lists(floats(0.0, 1000.0), min_size=1, max_size=4).map(",".join),
)
BAD_SPEEDS = st.one_of(
    st.builds(lambda a, b, step: f"{a}:{b}:{step}", st.sampled_from(["-1", "abc", "1e300", "1"]),
              st.sampled_from(["1001", "nan", "0.5"]), st.sampled_from(["0", "-1", "inf"])),
    st.lists(bad_numbers("-1", "1001", "1e300"), min_size=1, max_size=3).map(",".join),
    st.sampled_from(["1:2", "1:2:3:4", "", ",", "4,,6"]),
)

CAMPBELL_OPTIONS = {
    "--speeds": (GOOD_SPEEDS, BAD_SPEEDS, True),
    **{f"--{name}": model_option(name) for name in ("Jp", "beta", "R", "zeta", "mu")},
    "--radius": (st.sampled_from(["1", "1.5", "6", "1e6"]), st.sampled_from(["0.5", "1e300", "abc", "nan"]), True),
    "--plot": (st.sampled_from(["c.png", "c.svg", "sub/dir/c.png"]).map(lambda n: str(TMP / n)),
               st.sampled_from(["c.txt", "cfile", "c.png.bak", "x" * 300 + ".png"]).map(lambda n: str(TMP / n)), True),
}
FIELDS.update({flag: flag[2:] for flag in CAMPBELL_OPTIONS if flag not in FIELDS})


@SETTINGS
@given(data=st.data(), as_json=st.booleans(), rolling=st.booleans())
def test_campbell_answers_every_command_line(data, as_json, rolling):
    options, given_flags, mode = command_line(data, CAMPBELL_OPTIONS)
    argv = ["campbell", *options]
    if as_json:
        argv.append("--json")
    if rolling:
        argv.append("--rolling")
    code, out, err = call(argv)
    event(f"exit {code}")
    assert code in (0, 2), (code, err)
    assert code == {"valid": 0, "one invalid": 2}.get(mode, code), (argv, err)
    if code == 2:
        check_usage_error(code, out, err, given_flags)
        return
    assert "Traceback" not in err and err == ""
    if as_json:
        result = strict_json(out)
        assert len(result["linear"]["forward"]) == len(result["speeds"])
        assert all(v >= 0 for v in result["speeds"])
    else:
        assert out.splitlines()[0].split()[0] == "speed"
    if "--plot" in given_flags:
        assert Path(options[options.index("--plot") + 1]).stat().st_size > 0
