"""The process that writes ``cosim run``'s report, forked before the pipeline is loaded.

The report's modules (pandas, matplotlib: about a second to import) load in that process, on
the other core, while this one checks and executes the pipeline; once the results are
consolidated it is sent the result folder and renders report.md there (the same files as
:func:`cosim.report.write_report` in this process). It is forked once this process has
imported the pipeline package (inherited, not imported twice) and before it has started a
thread or loaded an FMU; it ignores Ctrl-C (this process decides) and dies with this
process. When it cannot render (it died, or rendering raised), :meth:`Reporter.write`
renders here instead, so that an error is raised where and as it always was.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
from multiprocessing.connection import Connection
from pathlib import Path

_DONE = b"done"


def _main(conn: Connection) -> None:
    """Import the report's modules, then render the folder sent (b"" or EOF: exit)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    from cosim.pipeline.executors.watchdog import die_with_parent

    die_with_parent()
    try:
        from cosim.report import write_report
    except Exception:  # noqa: BLE001 - the parent imports it itself and says why
        return
    try:
        folder = conn.recv_bytes()
    except (EOFError, OSError):
        return
    if not folder:
        return
    try:
        write_report(Path(os.fsdecode(folder)))
    except BaseException:  # noqa: BLE001 - the parent renders again, and raises it there
        return
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        conn.send_bytes(_DONE)
    except OSError:
        pass


class Reporter:
    """A forked process that imports the report's modules from :meth:`start` on and renders
    a report later.

    Only where ``fork`` is the start method to have (Linux); elsewhere, or not started,
    :meth:`write` renders in this process.
    """

    def __init__(self) -> None:
        self._conn: Connection | None = None
        self._process: mp.process.BaseProcess | None = None

    def start(self) -> None:
        """Fork the process (call before this process starts threads or loads an FMU)."""
        if self._process is not None or not sys.platform.startswith("linux"):
            return
        ctx = mp.get_context("fork")
        parent, child = ctx.Pipe(duplex=True)
        sys.stdout.flush()  # a forked child inherits unflushed output and would write it again
        sys.stderr.flush()
        self._process = ctx.Process(target=_main, args=(child,), daemon=True, name="cosim-report")
        self._process.start()
        child.close()
        self._conn = parent

    @property
    def imports_here(self) -> tuple[str, ...]:
        """What this process imports while the runs execute for the report: nothing when
        the report process renders it."""
        return () if self._process is not None else ("cosim.report",)

    def write(self, folder: Path) -> None:
        """Render the report of the result folder ``folder`` (report.md and its figures)."""
        if self._render(folder):
            return
        try:
            from cosim.report import write_report
        except ImportError:
            return
        write_report(folder)

    def _render(self, folder: Path) -> bool:
        conn, process = self._conn, self._process
        if conn is None or process is None:
            return False
        try:
            conn.send_bytes(os.fsencode(str(folder)))
            return conn.recv_bytes() == _DONE  # EOF: it died or could not render
        except (EOFError, OSError):
            return False
        finally:
            self.close()

    def close(self) -> None:
        """End the process (if it still waits, it has nothing to do)."""
        conn, process, self._conn, self._process = self._conn, self._process, None, None
        if conn is not None:
            conn.close()
        if process is not None:
            if process.is_alive():
                process.kill()
            process.join(2.0)
