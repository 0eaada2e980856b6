"""A progress bar per pipeline on stderr: runs done, failed, ETA. Quiet off a terminal."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Any, TextIO

if TYPE_CHECKING:
    from rich.progress import Progress


class RunProgress:
    """Context manager fed by ``start(summary, todo)`` and ``advance(outcome)``.

    Draws nothing when ``stream`` (default stderr) is not a terminal, so logs and
    pipes stay clean.
    """

    def __init__(self, stream: TextIO | None = None, enabled: bool | None = None) -> None:
        stream = stream if stream is not None else sys.stderr
        self.enabled = stream.isatty() if enabled is None else enabled
        self._progress: Progress | None = None
        self._task: Any = None
        self._failed = 0
        if self.enabled:
            # imported only for a terminal: rich takes about 0.2 s, a piped or logged run draws nothing
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                                       TimeRemainingColumn)

            self._progress = Progress(
                TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                TextColumn("[red]{task.fields[failed]} failed"), TimeElapsedColumn(),
                TextColumn("ETA"), TimeRemainingColumn(),
                console=Console(file=stream), transient=False)

    def __enter__(self) -> "RunProgress":
        if self._progress is not None:
            self._progress.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._progress is not None:
            self._progress.stop()

    def start(self, summary: Any, todo: int) -> None:
        if self._progress is not None:
            self._task = self._progress.add_task(summary.name, total=todo, failed=0)

    def advance(self, outcome: Any) -> None:
        if self._progress is None or self._task is None:
            return
        if not outcome.record.ok:
            self._failed += 1
        self._progress.update(self._task, advance=1, failed=self._failed)
