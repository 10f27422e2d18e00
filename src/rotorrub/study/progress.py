"""Progress of a sweep: points done, failures and ETA on a terminal, silence elsewhere.

:class:`Progress` wraps :mod:`tqdm` (on standard error). It draws only when
``enabled`` and standard error is a terminal, so logs of batch jobs and the
output of ``--quiet`` stay clean. A resumed sweep starts at the points already
stored; the ETA is estimated from this session's rate.
"""

from __future__ import annotations

import sys
from typing import IO


class Progress:
    """A progress bar over the points of a study.

    ``total`` grid points, ``initial`` already done, ``failed`` failures among
    them. :meth:`update` adds finished points and their failures.
    """

    def __init__(self, total: int, initial: int = 0, failed: int = 0, enabled: bool = True,
                 desc: str = "points", stream: IO | None = None):
        self.total = int(total)
        self.done = int(initial)
        self.failed = int(failed)
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(enabled) and bool(isatty and isatty())
        self._bar = None
        if self.enabled:
            from tqdm.auto import tqdm

            self._bar = tqdm(
                total=self.total,
                initial=self.done,
                desc=desc,
                unit="pt",
                file=self.stream,
                dynamic_ncols=True,
                smoothing=0.05,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} points "
                           "[{elapsed}<{remaining}, {rate_fmt}{postfix}]",
            )
            self._bar.set_postfix_str(f"failed={self.failed}", refresh=False)

    def update(self, points: int, failed: int = 0) -> None:
        self.done += int(points)
        self.failed += int(failed)
        if self._bar is not None:
            if failed:
                self._bar.set_postfix_str(f"failed={self.failed}", refresh=False)
            self._bar.update(int(points))

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


__all__ = ["Progress"]
