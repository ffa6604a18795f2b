"""What the command line's commands share: the console, the progress bar, argument types.

Below both :mod:`fuzzynav.cli` and :mod:`fuzzynav.bench.command` (and any later command
module), so that none of them imports another; :mod:`fuzzynav.cli` re-exports the public
names.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any


def rich_console(quiet: bool = False) -> Any:
    """A rich console that prints text literally: no markup, no emoji codes, no highlighting.

    Names come from the user's files (a robot may be called ``[/]`` or ``:x:``), so no
    printed string is ever read as rich markup.
    """
    from rich.console import Console

    # soft_wrap: a long line (a path, say) is never broken at the terminal's width.
    return Console(quiet=quiet, highlight=False, markup=False, emoji=False, soft_wrap=True)


class ProgressBar:
    """A progress bar on stderr (only on a terminal) that appears once the work has
    taken more than ``delay`` seconds; called as ``bar(done, total)``.

    The columns after the bar are ``amount`` (a rich format of done/total) and the time
    remaining, or those that ``columns()`` returns (rich ``ProgressColumn`` objects).
    """

    def __init__(
        self,
        label: str,
        enabled: bool,
        *,
        delay: float = 0.0,
        amount: str = "",
        columns: Callable[[], list[Any]] | None = None,
    ) -> None:
        self.label = label
        self.enabled = enabled and sys.stderr.isatty()
        self.delay = delay
        self.amount = amount
        self.columns = columns
        self.start = time.perf_counter()
        self._progress: Any = None
        self._task: Any = None

    def __call__(self, done: float, total: float) -> None:
        if not self.enabled or total == 0:
            return
        if self._progress is None:
            if time.perf_counter() - self.start < self.delay:
                return
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            after = (
                self.columns()
                if self.columns is not None
                else [TextColumn(self.amount), TimeRemainingColumn()]
            )
            self._progress = Progress(
                TextColumn("{task.description}", markup=False),
                BarColumn(),
                *after,
                console=Console(stderr=True, markup=False, emoji=False),
                transient=True,
            )
            self._progress.start()
            self._task = self._progress.add_task(self.label, total=total)
        self._progress.update(self._task, completed=done)

    def close(self) -> None:
        if self._progress is not None:
            self._progress.stop()


def int_at_least(minimum: int) -> Callable[[str], int]:
    """An argparse ``type``: a whole number ``>= minimum`` (one usage-error line otherwise)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be at least {minimum}, got {value}")
        return value

    return parse


class Interrupt:
    """Ctrl-C as a request to stop, for the long commands (``bench``, ``tune``).

    While active (in the main thread only; elsewhere it does nothing), the first SIGINT
    sets ``flag``, which the command's loop polls to stop cleanly with what is finished
    kept; a second SIGINT raises :class:`KeyboardInterrupt`. The previous handler is put
    back on exit.
    """

    def __init__(self) -> None:
        self.flag = threading.Event()
        self._previous: Any = None
        self._installed = False

    def _handler(self, signum: int, frame: Any) -> None:
        if self.flag.is_set():
            raise KeyboardInterrupt
        self.flag.set()

    def __enter__(self) -> Interrupt:
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handler)
            self._installed = True
        return self

    def __exit__(self, *exc: object) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
