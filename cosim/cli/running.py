"""``cosim run``: execute a pipeline, print progress and the summary."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click


def run_command(pipeline: Path, out: Path, sets: list[str], executor: str, workers: int | None,
                scheduler: str | None, force: bool, as_json: bool, report: bool, verbose: bool) -> int:
    """Run the pipeline; return the exit code (0 ok, 3 some runs failed)."""
    from cosim.pipeline import run_pipeline

    summary = run_pipeline(pipeline, out, sets, force=force, verbose=verbose)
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
                   f"{info['skipped']} already stored, {info['failed']} failed -> {info['out']}")
        for f in info["failures"]:
            click.echo(f"  failed {f['run_id']} ({f['variant']}): {f['error']}", err=True)
    return summary.exit_code
