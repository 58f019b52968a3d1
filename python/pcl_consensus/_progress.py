# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""progress=True: a bar per stage (tqdm when installed, else one redrawn stderr line)."""

import sys
from typing import Any, Callable, Optional, Tuple


class _LinePrinter:
    """One redrawn line on stderr: [stage i/n] name done/total."""

    def __init__(self) -> None:
        self._open = False

    def __call__(self, event: Any) -> None:
        sys.stderr.write(
            "\r[%d/%d] %-12s %d/%d %s\033[K"
            % (event.stage_index + 1, event.stage_count, event.stage, event.done,
               event.total, event.detail)
        )
        sys.stderr.flush()
        self._open = True

    def close(self) -> None:
        if self._open:
            sys.stderr.write("\n")
            self._open = False


class _TqdmBars:
    """One tqdm bar per stage."""

    def __init__(self, tqdm: Any) -> None:
        self._tqdm = tqdm
        self._bar: Any = None
        self._stage: Optional[Tuple[int, str]] = None

    def __call__(self, event: Any) -> None:
        key = (event.stage_index, event.stage)
        if key != self._stage:
            self.close()
            self._stage = key
            self._bar = self._tqdm(
                total=event.total,
                desc="[%d/%d] %s" % (event.stage_index + 1, event.stage_count, event.stage),
                leave=False,
            )
        if self._bar.total != event.total:
            self._bar.total = event.total
        self._bar.n = event.done
        self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def resolve_progress(progress: Any) -> Tuple[Optional[Callable[[Any], Any]], Callable[[], None]]:
    """(callback for the library or None, what to call when the run ends)."""
    if progress is None or progress is False:
        return None, lambda: None
    if progress is True:
        try:
            from tqdm import tqdm  # optional
            printer: Any = _TqdmBars(tqdm)
        except ImportError:
            printer = _LinePrinter()
        return printer, printer.close
    if not callable(progress):
        raise TypeError("progress must be None, True or a callable taking a ProgressEvent")
    return progress, lambda: None
