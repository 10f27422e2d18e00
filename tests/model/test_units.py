"""Units at the front door (docs/units.md): pint quantities → DimensionalRotor → RotorParameters.

Conversions against hand-computed closed forms; the machine path against the
float path (the same floats, so the same results to the last bit); wrong
dimensions are refused with the field and the expected dimension named
(exit code 2 on the command line).
"""

import json
import math
import subprocess
import sys

import pytest

from rotorrub.model.dimensional import DimensionalRotor, to_dimensional, to_nondimensional
from rotorrub.model.machine import load_machine, machine_parameters, parse_machine, physical_summary, speed_ratio
from rotorrub.model.parameters import ParameterError
from rotorrub.model.units import ANGULAR_STIFFNESS, LENGTH, SPEED, to_si
from rotorrub.study.spec import load_study

# SI base units only, so pint's conversion is exact (factor 1) and the float path is the same numbers
MACHINE_SI = {
    "m": "25 kg", "Jt": "0.308 kg*m^2", "Jp": "0.616 kg*m^2", "a": "0.4 m", "b": "0.5 m",
    "c": "0.0002 m", "e": "7.904e-05 m", "k_phi": "172000 N*m/rad", "k_s": "908000 N/m",
    "D": "17.2 N*m*s/rad", "c_hc": "2.0e5 N*s/m^2",
}
FLOATS = dict(m=25.0, Jt=0.308, Jp=0.616, a=0.4, b=0.5, c=0.0002, e=7.904e-05, k_phi=172000.0, k_s=908000.0,
              D=17.2, c_hc=2.0e5)


def machine_toml(table: dict) -> str:
    return "[machine]\n" + "".join(f'{k} = "{v}"\n' for k, v in table.items())


def rotorrub(*args, timeout=180):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize(
    "text, dimension, expected",
    [
        ("0.2 mm", LENGTH, 2e-4),
        ("19 mm", LENGTH, 0.019),
        ("80 um", LENGTH, 8e-5),
        ("80 µm", LENGTH, 8e-5),
        ("3000 rpm", SPEED, 3000 * 2 * math.pi / 60),
        ("690 rad/s", SPEED, 690.0),
        ("2 rev/s", SPEED, 4 * math.pi),
        ("100 N*m/deg", ANGULAR_STIFFNESS, 100 * 180 / math.pi),
        ("2e4 N*m", ANGULAR_STIFFNESS, 2e4),  # rad is dimensionless
        (0, LENGTH, 0.0),
    ],
)
def test_quantities_convert_to_si(text, dimension, expected):
    assert to_si(text, "x", dimension) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize(
    "value, dimension, expect",
    [
        ("3 kg", LENGTH, r"machine\.c: got '3 kg' \(dimension \[mass\]\); expected dimension \[length\]"),
        ("25", LENGTH, r"machine\.c: got '25' \(no unit\); expected dimension \[length\]"),
        (25.0, LENGTH, r"machine\.c: got 25\.0 without a unit"),
        ("0.2 parsecs per fortnight", LENGTH, r"machine\.c: got .* \(dimension"),
        ("two mm", LENGTH, r"machine\.c: got 'two mm', not a quantity"),
        ("50 Hz", SPEED, r"machine\.c: got '50 Hz': a frequency without an angle is ambiguous"),
        ("nan mm", LENGTH, r"machine\.c: got 'nan mm', not finite; allowed: a length"),
    ],
)
def test_bad_quantities_name_the_field_and_the_dimension(value, dimension, expect):
    with pytest.raises(ParameterError, match=expect):
        to_si(value, "machine.c", dimension)


def test_the_nondimensional_set_is_the_closed_form():
    """MODEL.md §1–2 and docs/units.md, written out by hand, contact damping included."""
    rotor = parse_machine({**MACHINE_SI, "c_s": "40 N*s/m", "contact_radius": "19 mm", "g": "9.81 m/s^2"})
    js = 0.308 + 0.4**2 * 25
    wn = math.sqrt(172000 / js)
    cstar = 0.0002 * 0.4 / 0.5
    p = machine_parameters(rotor, speed="3000 rpm", mu=0.2)
    expected = dict(
        speed=100 * math.pi / wn, m=25 * 0.16 / js, Jp=0.616 / js, beta=908000 * 0.25 / 172000, e=7.904e-05 / cstar,
        zeta=17.2 / (2 * js * wn), g=9.81 / (cstar * wn**2), R=0.019 / 0.0002,
        zeta_s=40 * 0.25 / (2 * js * wn), zeta_hc=2e5 * 0.25 * 0.0002 / (2 * js * wn), mu=0.2,
    )
    for key, value in expected.items():
        assert getattr(p, key) == pytest.approx(value, rel=1e-14), key
    # and back: the scales recover every dimensional quantity, the damping included
    back = to_dimensional(p, a=0.4, b=0.5, c=0.0002, k_phi=172000, Js=js)
    for key in ("m", "Jt", "Jp", "e", "k_s", "D", "speed", "g", "contact_radius", "c_s", "c_hc"):
        assert getattr(back, key) == pytest.approx(getattr(rotor, key) if key != "speed" else 100 * math.pi,
                                                   rel=1e-12), key


def test_the_machine_path_is_the_float_path_to_the_last_bit():
    """Quantities in SI base units give exactly the floats of DimensionalRotor, hence the same parameters."""
    rotor = parse_machine(MACHINE_SI)
    assert rotor == DimensionalRotor(**FLOATS)
    by_machine = machine_parameters(rotor, speed="690 rad/s")
    by_floats = to_nondimensional(DimensionalRotor(**FLOATS, speed=690.0))
    assert by_machine.pack().tobytes() == by_floats.pack().tobytes()


def test_machine_table_errors_name_the_key():
    with pytest.raises(ParameterError, match=r"machine\.k_s: required; expected a stiffness"):
        parse_machine({k: v for k, v in MACHINE_SI.items() if k != "k_s"})
    with pytest.raises(ParameterError, match=r"machine\.k_z: unknown key; allowed: m, Jt"):
        parse_machine({**MACHINE_SI, "k_z": "1 N/m"})
    with pytest.raises(ParameterError, match=r"machine\.c: got '3 kg'.*expected dimension \[length\]"):
        parse_machine({**MACHINE_SI, "c": "3 kg"})
    with pytest.raises(ParameterError, match=r"machine\.m: got -25\.0; allowed: a finite number > 0"):
        parse_machine({**MACHINE_SI, "m": "-25 kg"})
    with pytest.raises(ParameterError, match=r"^e: fixed by the machine"):
        machine_parameters(parse_machine(MACHINE_SI), speed="3000 rpm", e=0.3)


def test_study_with_a_machine_is_the_nondimensional_study():
    """A [machine] study with the speed grid in rpm is the same study as its nondimensional twin."""
    rotor = DimensionalRotor(**FLOATS)
    wn = rotor.natural_frequency
    p = to_nondimensional(rotor, speed=1.0, mu=0.1)
    rpm = 2 * math.pi / 60
    start, stop, step = (to_si(f"{v} rpm", "x", SPEED) / wn for v in (4000, 6000, 500))
    assert start == pytest.approx(4000 * rpm / wn, rel=1e-15)
    machine_study = machine_toml(MACHINE_SI) + (
        '[parameters]\nmu = 0.1\n[grid]\nspeed = { start = "4000 rpm", stop = "6000 rpm", step = "500 rpm" }\n'
    )
    fixed = "".join(f"{k} = {getattr(p, k)!r}\n" for k in ("m", "Jp", "beta", "e", "zeta", "g", "zeta_hc"))
    plain_study = f"[parameters]\nmu = 0.1\n{fixed}[grid]\nspeed = {{ start = {start!r}, stop = {stop!r}, step = {step!r} }}\n"
    a = load_study((machine_study))
    b = load_study((plain_study))
    assert a.fingerprint() == b.fingerprint()
    assert a.axis("speed").values == b.axis("speed").values and a.axis("speed").size == 5
    for i in range(5):
        assert a.point_parameters((i,)).pack().tobytes() == b.point_parameters((i,)).pack().tobytes()
    with pytest.raises(ParameterError, match=r"parameters\.e: fixed by the \[machine\] table"):
        load_study((machine_study.replace("mu = 0.1", "mu = 0.1\ne = 0.3")))
    with pytest.raises(ParameterError, match=r"grid\.speed\.step: got '5 kg'"):
        load_study((machine_study.replace('"500 rpm"', '"5 kg"')))


def test_physical_summary_closed_forms():
    rotor = parse_machine(MACHINE_SI)
    wn = rotor.natural_frequency
    report = {"params": {"speed": 4.0}, "r_min": 2.0, "r_max": 3.0, "peaks": [{"frequency": -1.2}]}
    si = physical_summary(report, rotor)
    assert si["speed_rpm"] == pytest.approx(4.0 * wn * 60 / (2 * math.pi), rel=1e-14)
    assert si["speed_hz"] == pytest.approx(4.0 * wn / (2 * math.pi), rel=1e-14)
    assert si["r_max_um"] == pytest.approx(3.0 * 200.0, rel=1e-14)  # r̂ c at the stator, c = 200 µm
    assert si["elastic_contact_force_max_N"] == pytest.approx(908000 * 0.0002 * 2.0, rel=1e-14)
    assert si["peaks_hz"][0] == pytest.approx(-1.2 * wn / (2 * math.pi), rel=1e-14)


def test_cli_machine_run_equals_the_nondimensional_run(tmp_path):
    """`run --machine` in SI gives the report of the nondimensional run to the last bit (JSON floats are repr)."""
    path = tmp_path / "machine.toml"
    path.write_text(machine_toml(MACHINE_SI))
    common = ["--mu", "0.1", "--periods", "120", "--keep", "20", "--json"]
    by_machine = rotorrub("run", "--machine", str(path), "--speed", "690 rad/s", *common)
    assert by_machine.returncode == 0, by_machine.stderr
    p = to_nondimensional(DimensionalRotor(**FLOATS, speed=690.0))
    flags = {"m": p.m, "Jp": p.Jp, "beta": p.beta, "e": p.e, "zeta": p.zeta, "g": p.g, "zeta-hc": p.zeta_hc}
    plain = rotorrub("run", "--speed", repr(p.speed), *[x for k, v in flags.items() for x in (f"--{k}", repr(v))],
                     *common)
    assert plain.returncode == 0, plain.stderr
    a, b = json.loads(by_machine.stdout), json.loads(plain.stdout)
    si = a.pop("si")
    for report in (a, b):
        report["stats"].pop("elapsed_s")
        report.pop("kernels")  # the time to load the compiled kernels
    assert a == b
    assert a["params"]["zeta_hc"] > 0 and si["speed_rpm"] == pytest.approx(690 * 60 / (2 * math.pi), rel=1e-14)


@pytest.mark.parametrize(
    "table, args, expect",
    [
        ({**MACHINE_SI, "c": "3 kg"}, ["--speed", "3000 rpm"], "machine.c: got '3 kg' (dimension [mass]); expected dimension [length]"),
        (MACHINE_SI, ["--speed", "3000 kg"], "speed: got '3000 kg' (dimension [mass]); expected dimension 1 / [time]"),
        (MACHINE_SI, ["--speed", "50 Hz"], "speed: got '50 Hz': a frequency without an angle"),
        (MACHINE_SI, ["--speed", "3000 rpm", "--beta", "2"], "beta: fixed by the machine"),
        (MACHINE_SI, ["--speed", "3000 rpm", "--units", "cgs"], "units: got 'cgs'; allowed: nd, si"),
    ],
)
def test_cli_bad_machine_input_is_exit_2(tmp_path, table, args, expect):
    path = tmp_path / "machine.toml"
    path.write_text(machine_toml(table))
    out = rotorrub("run", "--machine", str(path), *args)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert expect in out.stderr and "Traceback" not in out.stderr and out.stdout == ""


def test_cli_units_si_needs_a_machine():
    out = rotorrub("run", "--speed", "3", "--units", "si")
    assert out.returncode == 2 and "units: si needs --machine" in out.stderr


def test_cli_units_si_summary(tmp_path):
    path = tmp_path / "machine.toml"
    path.write_text(machine_toml(MACHINE_SI))
    out = rotorrub("run", "--machine", str(path), "--speed", "3000 rpm", "--periods", "60", "--keep", "20",
                   "--units", "si")
    assert out.returncode == 0, out.stderr
    assert "speed (SI)    3000.0 rpm  50.000 Hz" in out.stdout
    assert "µm at the stator (clearance 200.00 µm)" in out.stdout


def test_speed_ratio_uses_the_natural_frequency(tmp_path):
    path = tmp_path / "machine.toml"
    path.write_text(machine_toml(MACHINE_SI))
    rotor = load_machine(path)
    assert speed_ratio(rotor, "3000 rpm") == pytest.approx(100 * math.pi / rotor.natural_frequency, rel=1e-15)


def test_machine_sweep_stores_physical_coordinates_and_plots_in_si(tmp_path):
    """A [machine] study's store carries speed in rpm/Hz and the SI scales; `plot --units si` draws in rpm and µm."""
    from rotorrub.model.machine import physical_dataset
    from rotorrub.study.sweep import run_study

    table = {**{k: v for k, v in MACHINE_SI.items() if k != "c_hc"}, "c_s": "40 N*s/m"}
    text = machine_toml(table) + (
        '[parameters]\nmu = 0.1\n[grid]\nspeed = ["3000 rpm", "6000 rpm"]\nzeta_hc = [0.0, 0.2]\n'
        "[settings]\nperiods = 30\nkeep = 10\n[analysis]\nspectrum = true\n"
    )
    (tmp_path / "s.toml").write_text(text)
    ds = run_study(tmp_path / "s.toml", tmp_path / "s.zarr", workers=0, progress=False).load()
    rotor = parse_machine(table)
    wn = rotor.natural_frequency
    assert ds["speed_rpm"].attrs["units"] == "rpm"
    assert ds["speed_rpm"].values == pytest.approx([3000.0, 6000.0], rel=1e-14)
    assert ds["speed"].values == pytest.approx([100 * math.pi / wn, 200 * math.pi / wn], rel=1e-15)
    assert ds["scales"].attrs["stator_displacement_m"] == 0.0002
    # the contact damping is a model parameter like the others: fixed in the attributes, or swept
    assert ds.attrs["parameters"]["zeta_s"] == pytest.approx(40 * 0.25 / (2 * rotor.Js * wn), rel=1e-15)
    assert list(ds["zeta_hc"].values) == [0.0, 0.2]
    si = physical_dataset(ds)
    assert si["speed"].attrs["units"] == "rpm" and si["r_max"].attrs["units"] == "µm"
    assert float(si["r_max"].max()) == pytest.approx(float(ds["r_max"].max()) * 200.0, rel=1e-14)
    assert si["frequency"].attrs["units"] == "Hz"
    png = tmp_path / "bif.png"
    out = rotorrub("plot", str(tmp_path / "s.zarr"), "--kind", "bifurcation", "--units", "si", "--select",
                   "zeta_hc=0.2", "--out", str(png))
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_units_si_needs_a_machine_study(tmp_path):
    from rotorrub.study.sweep import run_study

    run_study("[parameters]\nspeed = 3.0\n[settings]\nperiods = 5\nkeep = 2\n", tmp_path / "p.zarr", workers=0,
              progress=False)
    out = rotorrub("plot", str(tmp_path / "p.zarr"), "--kind", "bifurcation", "--units", "si", "--out",
                   str(tmp_path / "x.png"))
    assert out.returncode == 2 and "units: si needs a study with a [machine] table" in out.stderr


def test_cli_branch_with_a_machine_is_the_nondimensional_branch(tmp_path):
    """`branch --machine` (speed and --to as quantities) continues the same branch as the nondimensional call."""
    path = tmp_path / "machine.toml"
    table = {k: v for k, v in MACHINE_SI.items() if k != "c_hc"}
    path.write_text(machine_toml(table))
    rotor = DimensionalRotor(**{k: v for k, v in FLOATS.items() if k != "c_hc"})
    by_machine = rotorrub("branch", "--machine", str(path), "--speed", "1000 rpm", "--to", "2000 rpm", "--mu", "0.1",
                          "--max-points", "20", "--json")
    assert by_machine.returncode == 0, by_machine.stderr
    p = to_nondimensional(rotor, speed=speed_ratio(rotor, "1000 rpm"))
    flags = {"m": p.m, "Jp": p.Jp, "beta": p.beta, "e": p.e, "zeta": p.zeta, "g": p.g}
    plain = rotorrub("branch", "--speed", repr(p.speed), "--to", repr(speed_ratio(rotor, "2000 rpm")), "--mu", "0.1",
                     "--max-points", "20", "--json", *[x for k, v in flags.items() for x in (f"--{k}", repr(v))])
    assert plain.returncode == 0, plain.stderr
    a, b = json.loads(by_machine.stdout), json.loads(plain.stdout)
    for d in (a, b):
        d.pop("elapsed_s", None)
    si = a.pop("si")  # with a machine the JSON adds the SI values beside the nondimensional ones
    assert [q["speed_rpm"] for q in si["points"]] == pytest.approx(
        [pt["speed"] * rotor.natural_frequency * 60 / (2 * math.pi) for pt in b["points"]], rel=1e-12)
    assert a == b
    out = rotorrub("branch", "--machine", str(path), "--speed", "1000 rpm", "--to", "2 kg")
    assert out.returncode == 2 and "to: got '2 kg' (dimension [mass])" in out.stderr


# ---------------------------------------------------------------- the bounded parser (issue 24)


@pytest.mark.parametrize("text", [
    "9.08e5 N/m", "1e9 N/m^1.5", "1e9 N/m**1.5", "0.308 kg*m^2", "5e-4 kg*m", "0.3277605 kg*m", "50 rpm/s",
    "6.9 rad/s", "5 rad/s^2", "1 m/s²", "2 N m", "17.2 N*m*s/rad", "2e5 N*s/m^2", "80 µm", "-3000 rpm",
    "0.2 parsecs per fortnight", "3 m**(1/2)", "1e-3 s**-2", "2 * 10**6 N/m", "(1 + 2) mm", "1e300 m", "0 rpm",
])
def test_every_valid_form_reads_as_pint_reads_it(text):
    """The walk gives pint's own evaluation of the same text (its unbounded parser, the reference here)."""
    from rotorrub.model.units import quantity, registry

    got, want = quantity(text, "x"), registry().Quantity(text)
    assert got.dimensionality == want.dimensionality
    assert got.to_base_units().magnitude == pytest.approx(want.to_base_units().magnitude, rel=1e-15)


@pytest.mark.parametrize("text, why", [
    ("10**10**10 rpm", "an exponent that is not a number"),
    ("10^10^10 rpm", "an exponent that is not a number"),
    ("2**1000 rpm", "exponent 1000"),
    ("m**11", "exponent 11"),
    ("(m**2)**3", "a power of a power"),
    ("1e300**2 m", "a power beyond 1e+300"),
    ("1e301 m", "a number beyond 1e+300"),
    ("1e400 m", "a number beyond 1e+300"),
    ("m**m", "an exponent that is not a number"),
    ("1/0 m", "a division by zero"),
    ("__import__('os').system('true') kg", "call is not allowed"),
    ("[1, 2] m", "not a quantity pint can read"),
    ("m.real", "attribute is not allowed"),
    ("m[0]", "subscript is not allowed"),
    ("3 // 2 m", "floordiv is not allowed"),
    ("1 " + "* 1 " * 100 + "m", "longer than 200 characters"),
])
def test_a_quantity_beyond_the_bounds_is_refused_at_once(text, why):
    import time

    from rotorrub.model.units import quantity

    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match=r"^speed: got .*" + __import__("re").escape(why)):
        quantity(text, "speed")
    assert time.perf_counter() - t0 < 0.1


def test_a_non_finite_quantity_is_still_named_not_finite():
    with pytest.raises(ParameterError, match=r"got 'inf rpm', not finite"):
        to_si("inf rpm", "speed", SPEED)
    with pytest.raises(ParameterError, match=r"got '1e300 mm / 1e-300', not finite"):
        to_si("1e300 mm / 1e-300", "c", LENGTH)
