"""``cosim report DIR`` and ``cosim reproduce``."""

from __future__ import annotations

import json
import signal
import sys
from pathlib import Path
from typing import Any

import click

from cosim.cli.options import execution_options, force_option


@click.command()
@click.argument("directory", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Print what was written as JSON.")
def report(directory: Path, as_json: bool) -> None:
    """Re-render report.md from the results in DIRECTORY (or every result folder below it)."""
    from cosim.errors import ConfigError
    from cosim.report import render_all

    reports = render_all(directory)
    if not reports:
        raise ConfigError(f"{directory}: no pipeline result folder (runs.parquet + pipeline.json) at or below it")
    info = [{"pipeline": r.pipeline, "report": str(r.path), "figures": len(r.figures), "problems": r.problems,
             "scorecard": r.tally} for r in reports]
    if as_json:
        click.echo(json.dumps(info))
        return
    for r, i in zip(reports, info):
        t = i["scorecard"]
        score = f", {t['held']}/{t['total']} claims hold" if t["total"] else ""
        click.echo(f"{r.path} ({len(r.figures)} figure(s){score})")
        for p in r.problems:
            click.echo(f"  warning: {p}", err=True)


@click.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("reports"),
              show_default=True, help="Results and reports go to OUT/<pipeline>/, the index to OUT/README.md.")
@click.option("--pipelines", "folder", type=click.Path(exists=True, file_okay=False, path_type=Path),
              default=Path("pipelines"), show_default=True, help="Folder of shipped pipeline files.")
@execution_options
@click.option("--only", multiple=True, metavar="NAME", help="Only this pipeline (file stem or name; repeatable).")
@click.option("--jobs", type=click.IntRange(min=1), default=None, metavar="N",
              help="Pipelines run at a time, each in a process of its own, the longest first (by their reports "
                   "in OUT); with --executor local and no --workers, each has cores / N workers (at least 1). "
                   "The results are the same. 1: one after another [default: 2 with --executor local, one per "
                   "core with serial, 1 with dask].")
@force_option
@click.option("--json", "as_json", is_flag=True, help="Print the index as JSON.")
@click.pass_context
def reproduce(ctx: click.Context, out: Path, folder: Path, executor: str, workers: int | None,
              scheduler: str | None, scheduler_timeout: float, only: tuple[str, ...], jobs: int | None, force: bool,
              as_json: bool) -> None:
    """Run every shipped pipeline, write each report and OUT/README.md indexing them.

    Exit code 3 if any run failed (or a pipeline could not run), 0 otherwise. The results,
    reports and index are the same whatever --jobs.
    """
    from cosim.errors import ConfigError
    from cosim.pipeline.executors import make_executor
    from cosim.report import reproduce as run_all, shipped_pipelines

    files = shipped_pipelines(folder, list(only) or None)
    if not files:
        raise ConfigError(f"no pipeline files in {folder}" + (f" matching {', '.join(only)}" if only else ""))
    jobs = _jobs(jobs, executor)
    runner = make_executor(executor, _workers(workers, executor, min(jobs, len(files))), scheduler,
                           scheduler_timeout=scheduler_timeout)
    options: dict[str, Any] = {"verbose": bool(ctx.obj and ctx.obj.get("verbose"))}

    def done(path: Path, entry: dict[str, Any]) -> None:
        if as_json:
            return
        t = entry["tally"]
        state = f"error: {entry['error']}" if entry["error"] else \
            f"{entry['runs']} run(s), {entry['failed']} failed"
        score = f", {t['held']}/{t['total']} claims hold" if t["total"] else ""
        click.echo(f"{path.name}: {state}{score}", err=True)

    from cosim.cli.running import Terminated, _on_sigterm

    signal.signal(signal.SIGTERM, _on_sigterm)  # SIGTERM unwinds like Ctrl-C: the worker tree ends
    try:
        result = run_all(files, out, executor=runner, force=force, on_pipeline=done, run_options=options,
                         jobs=jobs)
    except KeyboardInterrupt as exc:
        what = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        click.echo(f"{what}: finished runs are stored; rerun the same command to complete the rest", err=True)
        sys.exit(143 if isinstance(exc, Terminated) else 130)
    if as_json:
        click.echo(json.dumps([{k: v for k, v in e.items() if k != "claims"} for e in result.entries]))
    else:
        click.echo(str(result.index))
    sys.exit(result.exit_code)


def _workers(workers: int | None, executor: str, jobs: int) -> int | None:
    """Local workers of each pipeline: ``--workers``, else the cores shared among the ``jobs``
    pipelines running at a time (at least 1). Two pipelines of a worker per core each put
    four workers on two cores: the committed reports took 122 s that way against 116 s with
    one worker each (the same results; a pipeline's set-up, tail and report overlap the
    other's runs either way)."""
    import os

    if workers is not None or executor != "local" or jobs < 2:
        return workers
    return max(1, (os.cpu_count() or 1) // jobs)


def _jobs(jobs: int | None, executor: str) -> int:
    """Pipelines at a time: ``--jobs``, else 2 with the local executor (two keep the cores
    busy while one sets up, ends or renders), one per
    core with serial (a pipeline uses one core), 1 with dask (the cluster spreads the runs)."""
    import os

    from cosim.errors import ConfigError

    if executor == "dask":
        if jobs not in (None, 1):
            raise ConfigError("--jobs applies to --executor local and serial; with dask, the cluster "
                              "runs one pipeline's runs at a time")
        return 1
    if jobs is not None:
        return jobs
    return 2 if executor == "local" else max(1, os.cpu_count() or 1)
