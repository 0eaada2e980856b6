"""``cosim run``: execute a pipeline, show progress, print the summary.

Exit codes: 0 ok, 1 runtime failure, 2 configuration error, 3 some runs failed,
130 interrupted (Ctrl-C), 143 terminated (SIGTERM). SIGTERM is handled like Ctrl-C:
the workers are stopped, finished runs are consolidated, one line says so.
"""

from __future__ import annotations

import json
import signal
import traceback
from pathlib import Path
from typing import Any

import click

from cosim.errors import CosimError


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it unwinds like Ctrl-C."""


def _on_sigterm(signum: int, frame: Any) -> None:
    raise Terminated()


def run_command(pipeline: Path, out: Path, sets: list[str], executor: str, workers: int | None,
                scheduler: str | None, force: bool, as_json: bool, report: bool, verbose: bool,
                max_runs: int = 100_000, ensemble: tuple[bool, int | None] = (True, None),
                run_timeout: float | None = None, scheduler_timeout: float = 10.0) -> int:
    """Run the pipeline; return the exit code (``max_runs``: see ``--max-runs``; ``ensemble``:
    whether runs of one structure are simulated together, and the cap on members per batch;
    ``run_timeout``: see ``--run-timeout``)."""
    from cosim.cli.reporter import Reporter

    # the report's modules (about a second) load in a process of their own (from _run on)
    reporter = Reporter() if report else None
    try:
        code, summary = _run(pipeline, out, sets, executor, workers, scheduler, force, verbose, max_runs,
                             ensemble, run_timeout, scheduler_timeout, reporter)
        if summary is None:
            return code
        if reporter is not None:
            reporter.write(summary.out_dir)
    finally:
        if reporter is not None:
            reporter.close()
    info = summary.summary()
    if as_json:
        click.echo(json.dumps(info))
    else:
        click.echo(f"{info['pipeline']}: {info['runs']} run(s), {info['ran']} ran, "
                   f"{info['skipped']} already stored, {info['failed']} failed "
                   f"in {info['wall_s']:.1f} s -> {info['out']}")
    for f in summary.failed:
        click.echo(f"  failed {f.run_id} ({f.variant}): {f.error}", err=True)
        if verbose and f.traceback:
            click.echo(f.traceback.rstrip(), err=True)
    return summary.exit_code


def _run(pipeline: Path, out: Path, sets: list[str], executor: str, workers: int | None,
         scheduler: str | None, force: bool, verbose: bool, max_runs: int, ensemble: tuple[bool, int | None],
         run_timeout: float | None, scheduler_timeout: float, reporter: Any) -> tuple[int, Any]:
    """Run the pipeline with progress: (exit code, summary), the summary None when it did not
    finish (interrupted, a configuration error...: the code says which, one line said why)."""
    from cosim.cli.progress import RunProgress
    from cosim.pipeline import run_pipeline
    from cosim.pipeline.executors import make_executor

    state: dict[str, Any] = {}
    signal.signal(signal.SIGTERM, _on_sigterm)  # the CLI process ends after this command

    if reporter is not None:  # forked with the pipeline package loaded, before any thread starts
        reporter.start()
    try:
        from cosim.pipeline.ensemble import EnsembleOptions

        runner = make_executor(executor, workers, scheduler,
                               EnsembleOptions(enabled=ensemble[0], size=ensemble[1]), run_timeout,
                               scheduler_timeout=scheduler_timeout)
        if reporter is not None and hasattr(runner, "imports_while_running"):
            runner.imports_while_running = reporter.imports_here
        with RunProgress() as progress:
            def on_start(summary: Any, todo: int) -> None:
                state["summary"] = summary
                progress.start(summary, todo)

            summary = run_pipeline(pipeline, out, sets, force=force, executor=runner,
                                   on_result=progress.advance, verbose=verbose, on_start=on_start,
                                   max_runs=max_runs)
    except KeyboardInterrupt as exc:
        s = state.get("summary")
        done = f"{s.ran} run(s) finished and stored, " if s is not None else ""
        what = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        click.echo(f"{what}: {done}rerun the same command to complete the rest", err=True)
        return (143 if isinstance(exc, Terminated) else 130), None
    except CosimError as exc:
        if verbose:
            traceback.print_exc()
        click.echo(f"error: {exc}", err=True)
        return exc.exit_code, None
    except Exception as exc:  # a bug: one line, the traceback with --verbose
        if verbose:
            traceback.print_exc()
        click.echo(f"error: {type(exc).__name__}: {exc} (--verbose for the traceback)", err=True)
        return 1, None
    return 0, summary
