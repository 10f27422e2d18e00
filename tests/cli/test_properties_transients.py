"""Property-based tests over random command lines for `branch`, `runup` and `basin` (Hypothesis).

The rules of ``test_properties.py`` for ``run`` and ``campbell``, for the
commands added after them: every outcome is a result (exit 0), a recorded
failure (exit 1: a failed branch or ramp, its report printed), or a usage
error (exit 2, one line ``Error: <field>: …`` naming one of the given options
and what it allows, nothing on stdout, before any work) — never a traceback.
Limits (``--max-points``, ``--lead-in``, the slice's size and range) and
output paths are among the options drawn. Runs are kept short.
"""

import importlib.util
from pathlib import Path

from hypothesis import Phase, event, given, settings, strategies as st

_spec = importlib.util.spec_from_file_location("cli_properties", Path(__file__).with_name("test_properties.py"))
_base = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_base)
SETTINGS, TMP, bad_numbers, call, command_line, floats, strict_json = (
    _base.SETTINGS, _base.TMP, _base.bad_numbers, _base.call, _base.command_line, _base.floats, _base.strict_json)

PLOT = (st.sampled_from(["f.png", "sub/f.svg"]).map(lambda n: str(TMP / n)),
        st.sampled_from(["f.txt", "x" * 300 + ".png", "afile/f.png"]).map(lambda n: str(TMP / n)), True)
(TMP / "afile").write_text("a file where a folder is expected")

BRANCH_OPTIONS = {
    "--speed": (floats(0.3, 3.0), bad_numbers("0", "-1"), False),
    "--e": (floats(0.0, 0.5), bad_numbers("-0.1", "1e7"), True),
    "--mu": (floats(0.0, 0.3), bad_numbers("-1"), True),
    "--to": (st.sampled_from(["9.5", "3.5", "1e1"]), st.sampled_from(["abc", "-3", "nan", "1e400"]), True),
    "--max-points": (st.sampled_from(["20", "2", "1e1", "30.0"]),
                     st.sampled_from(["1", "1e12", "x", "2.5", "10000000", "1" + "0" * 40]), True),
    "--x0": (st.sampled_from(["0,0,0,0", "0.1,0,0,0"]), st.sampled_from(["1,2", "1e7,0,0,0", "a,b,c,d"]), True),
    "--plot": PLOT,
}

RUNUP_OPTIONS = {
    "--from": (floats(2.0, 2.8), bad_numbers("0", "-2", "1e-9"), False),
    "--to": (floats(3.0, 3.4), bad_numbers("0", "-1"), False),
    "--rate": (st.sampled_from(["0.05", "0.1", "1e-1"]), bad_numbers("0", "-0.1", "1e-30"), False),
    "--lead-in": (st.sampled_from(["0", "3", "1e1"]), st.sampled_from(["-1", "1e12", "x", "2.5", "1e400"]), True),
    "--samples-per-period": (st.sampled_from(["16", "8"]), st.sampled_from(["0", "x", "1e7"]), True),
    "--max-steps": (st.sampled_from(["200000", "20", "1e5"]), st.sampled_from(["0", "abc", "1e20"]), True),
    "--plot": PLOT,
}

AXES = st.sampled_from(["phi_x:-1:1:2", "phi_x:0:3:2", "r0:0:2:2", "phi_y:-1:1:1e0"])
BAD_AXES = st.sampled_from(["phi_x:-1e9:1:2", "zz:0:1:2", "phi_x:0:1:1e9", "phi_x:0:1", "phi_x:a:1:2",
                            "phi_x:0:1:0", "phi_x:0:inf:2"])
BASIN_OPTIONS = {
    "--speed": (floats(0.5, 4.0), bad_numbers("0", "-1"), False),
    "--x": (AXES, BAD_AXES, False),
    "--y": (st.sampled_from(["dphi_y:-1:1:2", "dphi_y:0:1:1"]), BAD_AXES, False),
    "--periods": (st.sampled_from(["20", "1e1"]), st.sampled_from(["0", "x", "1e400"]), False),
    "--keep": (st.sampled_from(["5", "2"]), st.sampled_from(["0", "x"]), False),
    "--fix": (st.sampled_from(["dphi_x=0.1", "dphi_x=0"]), st.sampled_from(["dphi_x=1e9", "zz=1", "dphi_x"]), True),
    "--plot": PLOT,
}

FIELDS = {"--x": "x", "--y": "y", "--fix": {"fix", "dphi_x"}}


def fields_of(given):
    """The field names a usage error of these options may start with."""
    out = set()
    for flag in given:
        f = FIELDS.get(flag, flag[2:].replace("-", "_"))
        out |= f if isinstance(f, set) else {f}
    return out


def check(code, out, err, given, mode, argv):
    event(f"exit {code}")
    assert code in (0, 1, 2), (code, err)
    assert "Traceback" not in err, err
    if mode == "valid":
        assert code != 2, (argv, err)
    if mode == "one invalid":
        assert code == 2, (argv, out)
    if code == 2:  # one line naming one of the given options and what it allows, nothing on stdout
        assert out == "", out
        field = err.split(":", 2)[1].strip() if err.startswith("Error: ") else None
        assert field in fields_of(given), (field, given, err)
        assert "allowed" in err and err.count("\n") == 1, err
        return True
    return False


@SETTINGS
@given(data=st.data(), as_json=st.booleans())
def test_branch_answers_every_command_line(data, as_json):
    options, given, mode = command_line(data, BRANCH_OPTIONS)
    argv = ["branch", *options] + (["--json"] if as_json else [])
    code, out, err = call(argv)
    if check(code, out, err, given, mode, argv):
        return
    status = strict_json(out)["status"] if as_json else out.splitlines()[1].split()[1].rstrip(":")
    assert (status == "failed") == (code == 1), (status, code)


@SETTINGS
@given(data=st.data(), as_json=st.booleans())
def test_runup_answers_every_command_line(data, as_json):
    options, given, mode = command_line(data, RUNUP_OPTIONS)
    argv = ["runup", *options] + (["--json"] if as_json else [])
    code, out, err = call(argv)
    if check(code, out, err, given, mode, argv):
        return
    status = strict_json(out)["status"] if as_json else out.splitlines()[1].split(None, 1)[1]
    assert (status == "ok") == (code == 0), (status, code)


# each valid example maps a small slice: no shrinking (a failure is reported as drawn)
@settings(SETTINGS, max_examples=20, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(data=st.data())
def test_basin_answers_every_command_line(data):
    options, given, mode = command_line(data, BASIN_OPTIONS)
    argv = ["basin", *options, "--workers", "0", "--quiet", "--json"]
    code, out, err = call(argv)
    if check(code, out, err, given, mode, argv):
        return
    assert code == 0, err
    report = strict_json(out)
    assert sum(a["count"] for a in report["attractors"]) + report["failed"] == report["shape"][0] * report["shape"][1]
