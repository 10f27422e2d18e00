"""`rotorrub map` as a user calls it: a real subprocess, its exit code and output; the range parser."""

import json
import subprocess
import sys

import pytest

from rotorrub.cli.map import parse_range
from rotorrub.model.parameters import ParameterError


def rotorrub(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def test_parse_range():
    assert parse_range("1:2:0.25", "speed") == [1.0, 1.25, 1.5, 1.75, 2.0]
    assert parse_range(" 0:0.3:0.1 ", "mu") == [0.0, 0.1, 0.2, 0.3]
    assert parse_range("0:1:0.3", "e") == [0.0, 0.3, 0.6, 0.9]
    for bad in ("1:2", "2:1:0.1", "1:2:0", "a:b:c", "1:8:0.5 rpm", "1:1e9:1e-3"):
        with pytest.raises(ParameterError, match="^speed: "):
            parse_range(bad, "speed")


def test_map_json_and_plot(tmp_path):
    png = tmp_path / "map.png"
    out = rotorrub("map", "--vary", "speed", "--and", "mu", "--speed", "1:8:0.25", "--mu", "0:0.3:0.15",
                   "--e", "0.353", "--json", "--plot", str(png))
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout)
    assert r["first"] == "speed" and r["second"] == "mu" and len(r["speed"]) == 29 and r["mu"] == [0.0, 0.15, 0.3]
    assert sum(r["counts"].values()) == 29 * 3
    regions, names = r["region"], r["regions"]
    speeds = r["speed"]
    # μ0 = 0 (docs/continuation.md §5.1 and model.md §4): synchronous full rub stable from contact (0.9190) to the
    # fold (1.6322) and alone there below the upper contact 1.3742; no contact alone above the fold (no backward whirl)
    for i, om in enumerate(speeds):
        name = names[regions[0][i]]
        if om < 1.3742:
            assert name == "full_forward_rub", (om, name)
        elif om > 1.6322:
            assert name == "no_contact", (om, name)
    # with friction the backward whirl coexists with the no-contact whirl from its grazing (≈ 1.48) up to 8
    assert all(names[regions[1][i]] == "coexistence" for i, om in enumerate(speeds) if om >= 2.0)
    kinds = {(c["kind"], c["solution"]) for c in r["curves"]}
    assert {("contact", "synchronous whirl"), ("fold", "synchronous whirl"), ("grazing", "backward whirl")} <= kinds
    assert any(s["type"] == "grazing_fold" for s in r["special"])
    # the rows' own grazing points lie on the continued grazing curve (its crossings of the row)
    grazing = next(c for c in r["curves"] if c["kind"] == "grazing")
    for q in (q for q in r["row_points"] if q["type"] == "grazing" and q["solution"] == "backward whirl"):
        pts = grazing["points"]
        near = [p["speed"] for p in pts if abs(p["mu"] - q["mu"]) < 1e-12]
        assert any(abs(s - q["speed"]) < 1e-5 for s in near), q
    assert r["timing"]["cpu_s"] > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_map_summary_without_curves():
    out = rotorrub("map", "--and", "e", "--speed", "1:3:0.5", "--e", "0.1:0.5:0.2", "--mu", "0", "--no-curves")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("map              speed 1..3 (5) x e 0.1..0.5 (3)")
    assert "curve " not in out.stdout and "time " in out.stdout


@pytest.mark.parametrize(
    "args, field",
    [
        (["--and", "mu", "--speed", "1:8:0.5"], "mu"),
        (["--and", "mu", "--speed", "1:8", "--mu", "0:0.3:0.1"], "speed"),
        (["--and", "mu", "--speed", "1:8:0.5 rpm", "--mu", "0:0.3:0.1"], "speed"),
        (["--and", "friction", "--speed", "1:8:0.5"], "and"),
        (["--and", "g", "--speed", "1:8:0.5", "--g", "0:0.1:0.05"], "and"),
        (["--vary", "mu", "--and", "mu", "--mu", "0:0.3:0.1"], "and"),
        (["--and", "mu", "--speed", "1:8:0.5", "--mu", "0:0.3:0.1", "--e", "abc"], "e"),
        (["--and", "mu", "--speed", "1:8:0.5", "--mu", "0:0.3:0.1", "--plot", "map.txt"], "plot"),
    ],
)
def test_bad_input_is_a_usage_error(args, field):
    out = rotorrub("map", *args)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert out.stderr.startswith(f"Error: {field}: "), out.stderr
    assert "Traceback" not in out.stderr


def test_the_library_call_returns_data():
    from rotorrub import RotorParameters
    from rotorrub.transients.motion_map import REGIONS, motion_map

    mm = motion_map(RotorParameters(speed=1.0, e=0.353, mu=0.0), "speed", [1.0, 1.2, 1.8], "mu", [0.0, 0.01],
                    curves=False)
    ds = mm.to_dataset()
    assert ds["region"].dims == ("mu", "speed") and ds["region"].attrs["flag_meanings"].split() == list(REGIONS)
    # Ω = 1.2 < 1.3742 (upper contact) at μ0 = 0: only the synchronous full rub; 1.8 > fold 1.6322: no contact
    assert mm.classes_at(0, 1) == {"full_rub_forward"} and mm.classes_at(0, 2) == {"no_contact"}
    with pytest.raises(ParameterError, match="^speed: "):
        motion_map(RotorParameters(speed=1.0), "speed", [2.0, 1.0], "mu", [0.0, 0.1])
