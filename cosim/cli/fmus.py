"""``cosim fmus``: build, list, inspect and validate FMUs."""

from __future__ import annotations

import json
from pathlib import Path

import click


@click.group("fmus")
def fmus() -> None:
    """Build, list, inspect and validate the plant FMUs."""


@fmus.command("build")
@click.argument("models", nargs=-1)
@click.option("--force", is_flag=True, help="Recompile even if the cache is up to date.")
def build(models: tuple[str, ...], force: bool) -> None:
    """Build MODELS (default: every plant under fmus/) and print the FMU paths."""
    from cosim.fmi import build_all, list_models

    names = list(models) or list_models()
    for model, path in zip(names, build_all(force=force, models=names)):
        click.echo(f"{model}\t{path}")


@fmus.command("list")
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
def list_(as_json: bool) -> None:
    """List the plants under fmus/."""
    from cosim.fmi import list_models

    models = list_models()
    click.echo(json.dumps(models) if as_json else "\n".join(models))


@fmus.command("info")
@click.argument("ref")
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
def info(ref: str, as_json: bool) -> None:
    """Show ports, units and capabilities of REF (a plant name or a .fmu path)."""
    from cosim.fmi import describe, fmu_hash, resolve_fmu

    path = resolve_fmu(ref, Path.cwd())
    desc = describe(path)
    face = desc.interface
    data = {
        "path": str(path), "hash": fmu_hash(path), "model_name": desc.model_name,
        "fmi_version": desc.fmi_version,
        "inputs": {n: face.units.get(n, "") for n in face.input_names},
        "outputs": {n: face.units.get(n, "") for n in face.output_names},
        "parameters": list(desc.parameters),
        "can_rollback": face.can_rollback, "output_feedthrough": face.output_feedthrough,
        "default_step": face.default_step, "default_tolerance": face.default_tolerance,
        "platforms": list(desc.platforms), "not_ports": list(face.unported),
    }
    columns = ("name", "type", "causality", "variability", "start", "min", "max", "unit", "port")
    variables = [{c: getattr(v, c) for c in columns} for v in desc.variables]
    if as_json:
        click.echo(json.dumps({**data, "variables": variables}))
        return
    for key, value in data.items():
        if isinstance(value, dict):
            value = ", ".join(f"{n} [{u}]" if u else n for n, u in value.items()) or "-"
        elif isinstance(value, list):
            value = ", ".join(value) or "-"
        click.echo(f"{key:<19}{value}")
    rows = [[str(r[c]) if r[c] not in (None, "") else "-" for c in columns] for r in variables]
    widths = [max(len(c), *(len(r[i]) for r in rows)) if rows else len(c) for i, c in enumerate(columns)]
    click.echo("")
    for row in [list(columns), *rows]:
        click.echo("  ".join(x.ljust(w) for x, w in zip(row, widths)).rstrip())


@fmus.command("validate")
@click.argument("refs", nargs=-1)
def validate(refs: tuple[str, ...]) -> None:
    """Validate REFS (default: every plant); exits 1 if any has problems."""
    from cosim.fmi import list_models, resolve_fmu
    from cosim.fmi import validate as validate_fmu

    failed = 0
    for ref in refs or tuple(list_models()):
        problems = validate_fmu(resolve_fmu(ref, Path.cwd()))
        click.echo(f"{ref}: {'ok' if not problems else f'{len(problems)} problem(s)'}")
        for problem in problems:
            click.echo(f"  {problem}")
        failed += bool(problems)
    if failed:
        raise click.ClickException(f"{failed} FMU(s) failed validation")
