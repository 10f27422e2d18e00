"""Parameter studies: study files, execution on local processes or Dask, and the Zarr store.

* :mod:`.spec` — study files (TOML), validated: :func:`load_study`, :func:`parse_study`;
* :mod:`.plan`, :mod:`.segment`, :mod:`.backends`, :mod:`.execute` — planning, computing, running a study: :func:`run_study`;
* :mod:`.store` — the results store: :func:`open_results`;
* :mod:`.progress` — the progress bar.
"""

from .spec import Study, load_study, parse_study

__all__ = ["Study", "load_study", "parse_study", "run_study", "open_results"]


def __getattr__(name):
    # imported on first use, so that reading a study file does not load xarray, Zarr and Dask
    if name == "run_study":
        from .execute import run_study

        return run_study
    if name == "open_results":
        from .store import open_results

        return open_results
    raise AttributeError(name)
