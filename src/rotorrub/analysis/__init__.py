"""Analyses of a trajectory, and the pipeline that computes one operating point.

* :mod:`.spectrum` — full (signed) spectra and their peaks;
* :mod:`.motion` — the motion and periodicity classes;
* :mod:`.lyapunov` — Lyapunov spectra by the variational equations;
* :mod:`.campbell` — Campbell diagrams and the zero-mean-slip backward-whirl predictor;
* :mod:`.pipeline` — :func:`compute_point`, the one function that computes a
  point (run + requested analyses), and :func:`analyse`: what one point reports.
"""

from .pipeline import PointAnalyses, PointResult, analyse, compute_point

__all__ = ["PointAnalyses", "PointResult", "analyse", "compute_point", "lyapunov_spectrum"]


def __getattr__(name):
    # imported on first use: the Lyapunov kernels need not load for an ordinary analysis
    if name == "lyapunov_spectrum":
        from .lyapunov import lyapunov_spectrum

        return lyapunov_spectrum
    raise AttributeError(name)
