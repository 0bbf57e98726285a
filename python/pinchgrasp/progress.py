"""Progress bars on stderr (tqdm) for long work: batch solves, datasets.

One bar class serves both kinds of caller: the ``progress(done, total)`` callbacks of
:func:`pinchgrasp.solve_batch` (:meth:`ProgressBar.__call__`) and a run that counts
finished pieces and a rate beside them (:meth:`ProgressBar.advance`).
"""

from __future__ import annotations

import sys
import time
from typing import Any

__all__ = ["ProgressBar"]


class ProgressBar:
    """A tqdm bar on stderr, created on first use; silent when disabled.

    Parameters
    ----------
    description : str
        The bar's label.
    enabled : bool
        Show the bar.
    unit : str
        What is counted (``"problem"``, ``"cand"``).
    total : int, optional
        The count at the end, when known before the first callback.
    leave : bool
        Keep the finished bar on the terminal (a run's summary) or remove it.
    """

    def __init__(
        self,
        description: str,
        enabled: bool = True,
        unit: str = "problem",
        total: int | None = None,
        leave: bool = False,
    ) -> None:
        self._description = description
        self._enabled = enabled
        self._unit = unit
        self._total = total
        self._leave = leave
        self._start = time.perf_counter()
        self._bar: Any = None

    def _open(self, total: int | None) -> Any:
        if self._bar is None and self._enabled:
            from tqdm import tqdm

            self._bar = tqdm(
                total=total,
                desc=self._description,
                file=sys.stderr,
                unit=self._unit,
                leave=self._leave,
                dynamic_ncols=True,
            )
        return self._bar

    def __call__(self, done: int, total: int) -> None:
        """Move the bar to `done` of `total` (a ``solve_batch`` progress callback)."""
        bar = self._open(total)
        if bar is not None:
            bar.update(done - bar.n)

    def advance(self, count: int, **rates: float) -> None:
        """Advance by `count`; each of `rates` (a running total) is shown per second beside it.

        ``advance(64, grasps=120)`` shows ``grasps=120, grasps/s=...``.
        """
        bar = self._open(self._total)
        if bar is None:
            return
        elapsed = max(time.perf_counter() - self._start, 1e-9)
        postfix: dict[str, Any] = {}
        for name, value in rates.items():
            postfix[name] = int(value)
            postfix[f"{name}/s"] = f"{value / elapsed:.1f}"
        bar.set_postfix(postfix, refresh=False)
        bar.update(count)

    def close(self) -> None:
        """Remove the bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
