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
    from cosim.cli.progress import RunProgress
    from cosim.pipeline import run_pipeline
    from cosim.pipeline.executors import make_executor

    state: dict[str, Any] = {}
    signal.signal(signal.SIGTERM, _on_sigterm)  # the CLI process ends after this command

    try:
        from cosim.pipeline.ensemble import EnsembleOptions

        runner = make_executor(executor, workers, scheduler,
                               EnsembleOptions(enabled=ensemble[0], size=ensemble[1]), run_timeout,
                               scheduler_timeout=scheduler_timeout)
        if report and hasattr(runner, "imports_while_running"):  # matplotlib, pandas: about 1 s
            runner.imports_while_running = ("cosim.report",)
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
        return 143 if isinstance(exc, Terminated) else 130
    except CosimError as exc:
        if verbose:
            traceback.print_exc()
        click.echo(f"error: {exc}", err=True)
        return exc.exit_code
    except Exception as exc:  # a bug: one line, the traceback with --verbose
        if verbose:
            traceback.print_exc()
        click.echo(f"error: {type(exc).__name__}: {exc} (--verbose for the traceback)", err=True)
        return 1
    if report:
        try:
            from cosim.report import write_report
        except ImportError:
            write_report = None
        if write_report is not None:
            write_report(summary.out_dir)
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
