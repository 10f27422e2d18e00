"""What verifying a store costs (``rotorrub info``, ``open_results``, ``--resume`` run it): median of 3.

Builds a store of the paper's layout (keep = 200 Poincaré points, a 1001-bin
spectrum, motion and peaks) over a grid of ``--points`` points, fills every
chunk with synthetic values through the writer (no simulation), and times
:func:`rotorrub.study.integrity.verify` against a plain read of every array
(``xarray.open_zarr(...).load()``), in the same run.

    .venv/bin/python benchmarks/bench_verify.py [--points 10000]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np


def build(path: Path, points: int):
    from rotorrub.study.spec import parse_study
    from rotorrub.study.store import ResultStore, _dims, _trailing_sizes, variables

    mus = 5
    study = parse_study({"parameters": {"e": 0.353}, "grid": {"speed": {"start": 1.0, "stop": 8.0, "num": points // mus},
                                                             "mu": {"start": 0.0, "stop": 0.2, "num": mus}},
                         "settings": {"periods": 1000, "keep": 200}})
    rng = np.random.default_rng(0)
    sizes = _trailing_sizes(study)
    with ResultStore.open(path, study) as store:
        ld, batch = study.line_dim, study.batch
        for j in range(mus):
            for a in range(0, study.shape[ld], batch):
                b = min(a + batch, study.shape[ld])
                slab = (slice(a, b), j) if ld == 0 else (j, slice(a, b))
                data = {}
                for var in variables(study):
                    if var.name == "done":
                        continue
                    shape = (b - a,) + tuple(sizes[d] for d in _dims(study, var)[len(study.dims):])
                    if var.dtype is str:
                        data[var.name] = np.full(shape, "", dtype=object)
                    else:
                        data[var.name] = rng.random(shape).astype(var.dtype) if np.dtype(var.dtype).kind == "f" \
                            else np.ones(shape, dtype=var.dtype)
                store.write(slab, data)
    return study


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=10_000)
    args = parser.parse_args()
    import xarray as xr

    from rotorrub.study.integrity import verify

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.zarr"
        t0 = time.perf_counter()
        study = build(path, args.points)
        t_build = time.perf_counter() - t0
        size = sum(f.stat().st_size for f in path.rglob("*") if f.is_file())
        verify(path)  # the skeleton of this layout is built once per process
        tv, tr = [], []
        for _ in range(3):
            t0 = time.perf_counter()
            report = verify(path)
            tv.append(time.perf_counter() - t0)
            assert report.ok
            t0 = time.perf_counter()
            with xr.open_zarr(path) as ds:
                ds.load()
            tr.append(time.perf_counter() - t0)
        v, r = statistics.median(tv), statistics.median(tr)
        print(f"{study.size} points, {size / 1e6:.0f} MB on disk (built in {t_build:.1f} s)")
        print(f"verify: {v:.2f} s (median of 3), plain read of every array: {r:.2f} s, ratio {v / r:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
