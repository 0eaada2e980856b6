"""``cosim``: the command-line entry point.

Exit codes: 0 ok, 1 runtime failure, 2 usage or configuration error,
3 finished but some runs failed.
"""

from __future__ import annotations

import atexit
import json
import os
import sys
import threading
import traceback
from pathlib import Path
from typing import Any

import click

from cosim import __version__
from cosim.cli.options import ensemble_options, execution_options, force_option, max_runs_option
from cosim.errors import CosimError


class CosimGroup(click.Group):
    """Maps CosimError to a one-line message and its exit code (traceback with --verbose)."""

    def main(self, *args: Any, **kwargs: Any) -> Any:  # noqa: D102
        try:
            return super().main(*args, **kwargs)
        except SystemExit as exc:
            if _is_the_process():
                _exit_now(exc.code)  # returns only where the interpreter must finish itself
            raise

    def invoke(self, ctx: click.Context):  # noqa: D102
        try:
            return super().invoke(ctx)
        except CosimError as exc:
            if ctx.obj and ctx.obj.get("verbose"):
                traceback.print_exc()
            click.echo(f"error: {exc}", err=True)
            sys.exit(exc.exit_code)


def _is_the_process() -> bool:
    """Whether this command is the process (the ``cosim`` script, ``python -m cosim.cli.main``),
    not a call from other Python code (tests, ``CliRunner``) that goes on after it."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    return os.path.basename(sys.argv[0]) == "cosim" or getattr(spec, "name", None) == "cosim.cli.main"


def _exit_now(code: object) -> None:
    """End the process with ``code`` once its output is flushed and its ``atexit`` functions
    have run (multiprocessing's among them: no child is left), without the interpreter's
    teardown of every module (0.1-0.3 s with numpy, SciPy and pydantic loaded: a quarter of
    a one-run ``cosim run``). Returns, changing nothing, where that is not safe: another
    thread still runs, or the code is not an exit status."""
    if code is None:
        code = 0
    if not isinstance(code, int) or threading.active_count() > 1:
        return
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    except Exception:  # noqa: BLE001 - e.g. a closed pipe: the interpreter's own exit reports it
        return
    os._exit(code & 0xFF)


@click.group(cls=CosimGroup)
@click.version_option(__version__, prog_name="cosim")
@click.option("--verbose", is_flag=True, help="Show tracebacks.")
@click.pass_context
def main(ctx: click.Context, verbose: bool) -> None:
    """FMI co-simulation and experiment pipelines for control research."""
    ctx.ensure_object(dict)
    ctx.obj["verbose"] = verbose


@main.command()
@click.argument("pipeline", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--set", "sets", multiple=True, metavar="PATH=VALUE", help="Override a value (repeatable).")
@click.option("--json", "as_json", is_flag=True, help="Print the parsed pipeline summary as JSON.")
@max_runs_option
def check(pipeline: Path, sets: tuple[str, ...], as_json: bool, max_runs: int) -> None:
    """Validate PIPELINE without running it: every check `run` makes before the first step.

    Builds the FMUs, checks every value against the model descriptions, instantiates every
    distinct system of the runs and resolves the recorded, metric and figure signals.
    """
    from cosim.pipeline import check_pipeline

    info = check_pipeline(pipeline, list(sets), max_runs=max_runs)
    if as_json:
        click.echo(json.dumps(info))
    else:
        for line in info["unconnected"]:
            click.echo(line)
        click.echo(f"{pipeline}: ok ({info['pipeline']}: {info['runs']} run(s), "
                   f"variants {', '.join(info['variants'])})")


@main.command()
@click.argument("pipeline", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--out", type=click.Path(path_type=Path), default=Path("results"),
              show_default=True, help="Result root; results go to OUT/<pipeline name>/.")
@click.option("--set", "sets", multiple=True, metavar="PATH=VALUE", help="Override a value (repeatable).")
@execution_options
@ensemble_options
@force_option
@click.option("--json", "as_json", is_flag=True, help="Print a machine-readable summary on stdout.")
@click.option("--no-report", is_flag=True, help="Do not write report.md.")
@max_runs_option
@click.option("--run-timeout", type=float, default=None, metavar="S",
              help="Wall-clock limit of one run in s (0: none); a run over it is killed and failed. "
                   "experiment.timeout overrides it per run. [default: 600 with more than one run, "
                   "none for a single run]")
@click.option("--verbose", "verbose_here", is_flag=True, help="Show tracebacks (also `cosim --verbose run`).")
@click.pass_context
def run(ctx: click.Context, pipeline: Path, out: Path, sets: tuple[str, ...], executor: str,
        workers: int | None, scheduler: str | None, scheduler_timeout: float, no_ensemble: bool, ensemble_size: int | None,
        force: bool, as_json: bool, no_report: bool, max_runs: int, run_timeout: float | None,
        verbose_here: bool) -> None:
    """Run every run of PIPELINE that is not stored yet, then write the report."""
    from cosim.cli.running import run_command

    if verbose_here:
        ctx.obj["verbose"] = True
    code = run_command(pipeline, out, list(sets), executor, workers, scheduler, force, as_json,
                       not no_report, ctx.obj.get("verbose", False), max_runs=max_runs,
                       ensemble=(not no_ensemble, ensemble_size), run_timeout=run_timeout,
                       scheduler_timeout=scheduler_timeout)
    sys.exit(code)


@main.command()
@click.argument("name", required=False)
def blocks(name: str | None) -> None:
    """List the registered blocks, or show one block's ports and parameters."""
    from cosim.blocks import all_blocks, block_class

    if name is None:
        infos = all_blocks()
        width = max((len(i.kind) for i in infos), default=10)
        for info in infos:
            click.echo(f"{info.kind:<{width}}  {info.summary}")
        return
    cls = block_class(name)
    click.echo(f"{cls.kind}: {cls.describe()}")
    doc = (cls.__doc__ or "").strip().splitlines()[1:]
    if doc:
        click.echo("\n".join(doc).rstrip())
    try:  # ports depend on parameters: show those of the defaults when there are any
        example = cls("example")
    except Exception:  # noqa: BLE001 - a display nicety; required parameters are common
        example = None
    if example is not None:
        for title, ports in (("inputs", example.inputs), ("outputs", example.outputs)):
            text = ", ".join(f"{q.name}[{q.size}]" + (f" ({q.unit})" if q.unit else "") for q in ports)
            click.echo(f"{title} (with the default parameters): {text or 'none'}")
    click.echo("\nparameters:")
    for p in cls.params:
        default = "(required)" if p.required else repr(p.default.tolist() if hasattr(p.default, "tolist") else p.default)
        unit = f" [{p.unit}]" if p.unit else ""
        click.echo(f"  {p.name} ({p.kind}{unit}) = {default}  {p.doc}")


@main.command()
def schema() -> None:
    """Print the JSON Schema of pipeline files (for editor validation)."""
    from cosim.pipeline.model import PipelineSpec

    click.echo(json.dumps(PipelineSpec.model_json_schema(), indent=2))


def _register_subcommands() -> None:
    from cosim.cli.fmus import fmus
    from cosim.cli.report import report, reproduce

    for cmd in (fmus, report, reproduce):
        main.add_command(cmd)


_register_subcommands()

if __name__ == "__main__":  # pragma: no cover
    main()
