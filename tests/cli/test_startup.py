"""`rotorrub --help` / `--version` load nothing heavy: the package imports what a command needs when it runs.

Not a timing test (benchmarks/bench_cli.py measures the start-up); this checks the
cause of a slow start: which modules a fresh interpreter has loaded after the CLI
answered.
"""

import json
import subprocess
import sys

import pytest

from rotorrub.cli.group import cli

HEAVY = ("numba", "scipy", "xarray", "zarr", "dask", "matplotlib", "plotly", "numpy")

PROBE = """
import json, sys
from rotorrub.cli import main
try:
    main({argv!r})
except SystemExit as exc:
    code = exc.code
print(json.dumps({{"code": code, "loaded": [m for m in {heavy!r} if m in sys.modules]}}), file=sys.stderr)
"""


def _loaded_after(argv):
    proc = subprocess.run([sys.executable, "-c", PROBE.format(argv=argv, heavy=HEAVY)],
                          capture_output=True, text=True, timeout=60)
    report = json.loads(proc.stderr.strip().splitlines()[-1])
    return proc, report


def _commands():
    import rotorrub.cli  # noqa: F401  (registers every command on the group)

    return sorted(cli.commands)


@pytest.mark.parametrize("argv", [["--version"], ["--help"], *([name, "--help"] for name in _commands())])
def test_help_and_version_load_no_heavy_module(argv):
    proc, report = _loaded_after(argv)
    assert report["code"] == 0
    assert report["loaded"] == [], f"{' '.join(argv)} loaded {report['loaded']}"
    assert proc.stdout.strip()


def test_a_bad_option_is_refused_before_anything_heavy_loads():
    proc, report = _loaded_after(["run", "--speed", "-2"])
    assert report["code"] == 2 and "speed" in proc.stderr
    assert not {"numba", "scipy", "xarray", "zarr", "dask", "matplotlib"} & set(report["loaded"])


def test_the_lazy_package_keeps_its_public_names():
    code = ("import rotorrub, sys; assert 'numba' not in sys.modules; "
            "from rotorrub import simulate, Response, RotorParameters, SimulationSettings, ParameterError; "
            "import rotorrub.solver.simulate as m; "
            "assert rotorrub.simulate is m.simulate and rotorrub.Response is m.Response; "
            "assert set(rotorrub.__all__) <= set(dir(rotorrub)); "
            "print(rotorrub.__version__)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    import rotorrub

    assert proc.stdout.strip() == rotorrub.__version__
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        rotorrub.nonexistent  # noqa: B018
