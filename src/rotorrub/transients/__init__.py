"""Transients: basins of attraction and run-up / coast-down through the speed range (issue 11).

* :mod:`.early_stop` — one start integrated block by block, stopped once it has settled on a known attractor;
* :mod:`.basins` — an initial-state grid over a 2-D slice of the state space, labelled by attractor, with shares;
* :mod:`.runup` — a linear speed ramp from one speed to another: per-revolution speed, r envelope, motion;
* :mod:`.spectrogram` — short-time full spectra (+ forward, − backward) of a ramp against its speed.
"""
