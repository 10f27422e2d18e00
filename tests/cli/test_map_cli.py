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
        (["--and", "mu", "--speed", "1:100000:1", "--mu", "0:0.1:0.000001"], "speed"),  # 1e5 x 1e5: refused at once
        (["--and", "e", "--speed", "1:2000:1", "--e", "0:1:0.0005"], "e"),  # 2000 x 2001 cells: too many
        (["--and", "mu", "--speed", "1:8:0.5", "--mu", "0:0.3:0.1", "--workers", "-1"], "workers"),
        (["--and", "mu", "--speed", "1:8:0.5", "--mu", "0:0.3:0.1", "--workers", "two"], "workers"),
        (["--and", "mu", "--speed", "1:8:0.5", "--mu", "0:0.3:0.1", "--resume"], "resume"),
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


def test_map_store_from_the_command_line(tmp_path):
    """`map --out` writes a store; `info` and `plot --kind motion-map` read it; a second run needs --resume."""
    store, png = tmp_path / "map.zarr", tmp_path / "map.png"
    args = ("map", "--and", "e", "--speed", "1:2:0.25", "--e", "0.1:0.5:0.2", "--mu", "0", "--workers", "2")
    out = rotorrub(*args, "--out", str(store), "--json")
    assert out.returncode == 0, out.stderr
    first = json.loads(out.stdout)
    assert first["store"] == str(store) and first["timing"]["workers"] == 2 and first["timing"]["rows_computed"] == 3
    info = rotorrub("info", str(store))
    assert info.returncode == 0, info.stderr
    assert "(map store" in info.stdout and "rows   3/3 done — complete" in info.stdout
    assert "curve  contact of synchronous whirl" in info.stdout and "model  sha256 " in info.stdout
    again = rotorrub(*args, "--out", str(store))
    assert again.returncode == 2 and again.stderr.startswith("Error: out: ") and "--resume" in again.stderr
    resumed = rotorrub(*args, "--out", str(store), "--resume", "--json")
    assert resumed.returncode == 0, resumed.stderr
    second = json.loads(resumed.stdout)
    assert second["timing"]["rows_computed"] == 0
    assert second["region"] == first["region"] and second["curves"] == first["curves"]
    drawn = rotorrub("plot", str(store), "--kind", "motion-map", "--out", str(png))
    assert drawn.returncode == 0, drawn.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


MAP_STUDY = """title = "synchronous whirl, speed x e"
[map]
vary = "speed"
and = "e"
speed = "1:2:0.25"
e = "0.1:0.5:0.2"
mu = 0.0
"""


def test_map_study_file_by_sweep_and_by_map(tmp_path):
    """A [map] study run by `rotorrub sweep` gives the store `rotorrub map --out` gives for the same options."""
    study = tmp_path / "map.toml"
    study.write_text(MAP_STUDY)
    out = rotorrub("sweep", str(study), "--out", str(tmp_path / "a.zarr"), "--quiet")
    assert out.returncode == 0, out.stderr
    by_map = rotorrub("map", str(study), "--out", str(tmp_path / "b.zarr"), "--json", "--workers", "0")
    assert by_map.returncode == 0, by_map.stderr
    by_options = rotorrub("map", "--and", "e", "--speed", "1:2:0.25", "--e", "0.1:0.5:0.2", "--mu", "0",
                          "--out", str(tmp_path / "c.zarr"), "--json")
    assert json.loads(by_map.stdout)["region"] == json.loads(by_options.stdout)["region"]
    info = json.loads(rotorrub("info", str(tmp_path / "a.zarr"), "--json").stdout)
    assert info["kind"] == "map" and info["complete"]
    import xarray as xr

    from rotorrub.store.zarr_io import quiet_zarr

    with quiet_zarr():
        a, b, c = (xr.open_zarr(tmp_path / f"{n}.zarr", consolidated=False) for n in "abc")
    assert a.equals(b) and b.equals(c) and a.attrs["request"] == b.attrs["request"] == c.attrs["request"]


@pytest.mark.parametrize(
    "text, field",
    [
        (MAP_STUDY.replace('and = "e"', 'and = "friction"'), "map.and"),
        (MAP_STUDY.replace('speed = "1:2:0.25"', 'speed = "2:1:0.25"'), "map.speed"),
        (MAP_STUDY.replace('speed = "1:2:0.25"', 'speed = 1.5'), "map.speed"),
        (MAP_STUDY.replace("mu = 0.0", "mu = -1"), "map.mu"),
        (MAP_STUDY.replace("mu = 0.0", "colour = 1"), "map.colour"),
        (MAP_STUDY + "curves = 1\n", "map.curves"),
        (MAP_STUDY + "[grid]\nspeed = 1\n", "grid"),
        ("[map\n", "study"),
    ],
)
def test_bad_map_study_is_a_usage_error(tmp_path, text, field):
    study = tmp_path / "bad.toml"
    study.write_text(text)
    out = rotorrub("map", str(study))
    assert out.returncode == 2 and out.stderr.startswith(f"Error: {field}: "), out.stderr
    assert "Traceback" not in out.stderr


def test_machine_axes_in_rpm_and_um(tmp_path):
    """--machine: the speed axis in rpm, the e axis in µm, made nondimensional by the machine and drawn in them.

    examples/machine.toml gives ωn ≈ 199.8 rad/s = 1908 rpm and ê = 0.494 for its e = 79.04 µm (its comments).
    """
    png = tmp_path / "m.png"
    out = rotorrub("map", "--machine", "examples/machine.toml", "--speed", "1000:3000:1000 rpm", "--and", "e",
                   "--e", "39.52:79.04:39.52 um", "--mu", "0", "--no-curves", "--workers", "0", "--json",
                   "--plot", str(png))
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout)
    assert r["speed"] == pytest.approx([1000 / 1908, 2000 / 1908, 3000 / 1908], rel=1e-3)
    assert r["e"] == pytest.approx([0.247, 0.494], abs=1e-9)
    assert r["scales"]["speed"]["unit"] == "rpm" and r["scales"]["speed"]["factor"] == pytest.approx(1908, rel=1e-3)
    assert r["scales"]["e"] == {"unit": "um", "factor": pytest.approx(160.0)}
    assert png.read_bytes()[:4] == b"\x89PNG"
    text = rotorrub("map", "--machine", "examples/machine.toml", "--speed", "1000:3000:1000 rpm", "--and", "e",
                    "--e", "39.52:79.04:39.52 um", "--mu", "0", "--no-curves", "--workers", "0")
    assert "in units         speed 1000..3000 rpm" in text.stdout and "in units         e 39.52..79.04 um" in text.stdout


@pytest.mark.parametrize(
    "args, field",
    [
        (["--speed", "1000:3000:1000", "--and", "mu", "--mu", "0:0.2:0.1"], "speed"),  # no unit
        (["--speed", "1000:3000:1000 rpm", "--and", "m", "--m", "0.5:1:0.5"], "m"),  # fixed by the machine
        (["--speed", "1000:3000:1000 rpm", "--and", "mu", "--mu", "0:0.2:0.1 um"], "mu"),  # mu has no unit
        (["--speed", "1000:3000:1000 kg", "--and", "mu", "--mu", "0:0.2:0.1"], "speed"),  # not a speed
    ],
)
def test_bad_machine_axes(args, field):
    out = rotorrub("map", "--machine", "examples/machine.toml", *args)
    assert out.returncode == 2 and out.stderr.startswith(f"Error: {field}: "), out.stderr
    assert "Traceback" not in out.stderr
