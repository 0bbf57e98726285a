"""A progress bar over the candidates of a run, with the verified grasps per second."""

from __future__ import annotations

import sys
import time
from typing import Any

__all__ = ["Progress"]


class Progress:
    """Candidates solved so far as a tqdm bar (on stderr), grasps and grasps/s beside it.

    Parameters
    ----------
    total : int
        Candidates this run will solve.
    enabled : bool
        Show the bar; without tqdm installed (the ``dataset`` extra) there is none.
    """

    def __init__(self, total: int, enabled: bool) -> None:
        self.grasps = 0
        self.start = time.perf_counter()
        self._bar: Any = None
        if enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                return
            self._bar = tqdm(total=total, unit="cand", file=sys.stderr, dynamic_ncols=True)

    def update(self, candidates: int, grasps: int) -> None:
        """Count one finished chunk: its candidates and its verified grasps."""
        self.grasps += grasps
        if self._bar is not None:
            rate = self.grasps / max(time.perf_counter() - self.start, 1e-9)
            self._bar.set_postfix(grasps=self.grasps, grasps_per_s=f"{rate:.1f}", refresh=False)
            self._bar.update(candidates)

    def close(self) -> None:
        """Close the bar."""
        if self._bar is not None:
            self._bar.close()
