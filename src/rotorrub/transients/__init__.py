"""Transients: basins of attraction and run-up / coast-down through the speed range (issue 11; docs/transients.md).

* :mod:`.slice` — the 2-D slice of initial states a basin map covers;
* :mod:`.early_stop` — one start integrated block by block, stopped once it has settled on a known attractor
  (a Poincaré capture test, and a closed-form certificate for the no-contact attractor);
* :mod:`.basins` — the basin map: reference attractors, labels in grid order, shares with Wilson intervals;
* :mod:`.execute` — its starts on local processes, in this process, or on a Dask cluster;
* :mod:`.basin_store` — its Zarr store, written row by row, resumable;
* :mod:`.runup` — a linear speed ramp from one speed to another: per-revolution speed, r envelope, motion;
* :mod:`.spectrogram` — short-time full spectra (+ forward, − backward) of a ramp against its speed;
* :mod:`.paper` — the basin maps and ramp pairs the reproduction adds at the Figs. 6/9 points.
"""
