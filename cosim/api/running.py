"""``cosim.run`` and ``cosim.load``: a pipeline run or a stored result folder as :class:`Results`."""

from __future__ import annotations

import json
import shutil
import tempfile
import weakref
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cosim.api.results import Results
from cosim.errors import ConfigError
from cosim.pipeline import run_pipeline
from cosim.pipeline.executors import make_executor
from cosim.pipeline.loader import validate
from cosim.pipeline.model import PipelineSpec
from cosim.results import ResultFolder, ResultsMissing, is_result_dir

PipelineLike = str | Path | PipelineSpec | Mapping[str, Any]


def run(pipeline: PipelineLike, out: str | Path | None = None,
        set: Mapping[str, Any] | Sequence[str] | None = None,  # noqa: A002 - the CLI's --set
        variants: Sequence[str] | None = None, workers: int | None = None,
        executor: str = "local", force: bool = False) -> Results:
    """Run a pipeline (what ``cosim run`` does) and return its results.

    Parameters
    ----------
    pipeline : str, Path, PipelineSpec or mapping
        A pipeline YAML file, or a pipeline already loaded (a :class:`PipelineSpec`,
        or a mapping in the YAML's form); relative FMU paths of a loaded pipeline
        resolve against the working folder.
    out : str or Path, optional
        Result root; results go to ``out/<pipeline name>/``. None: a temporary folder,
        deleted when the returned :class:`Results` is garbage collected (pass ``out`` to
        keep them, or to reuse stored runs across calls).
    set : mapping or sequence of str, optional
        Overrides, as ``--set``: ``{"ctrl.K": [[1.0, 2.0]], "experiment.stop": 2.0}``
        or ``["experiment.stop=2"]``.
    variants : sequence of str, optional
        Run only these variants (``base`` for a pipeline without variants).
    workers : int, optional
        Worker processes of the ``local`` executor (default one per core).
    executor : str
        ``local`` (worker processes), ``serial`` (this process) or ``dask``.
    force : bool
        Recompute runs that are already stored.

    Returns
    -------
    Results
        Failed runs do not raise: they are rows with ``status == "failed"`` in
        ``Results.runs`` (``Results.summary.failed`` lists them).

    Raises
    ------
    ConfigError
        The pipeline, an override or an option is invalid (nothing was run).
    """
    sets = _set_strings(set)
    runner = make_executor(executor, workers)
    spec: str | Path | PipelineSpec
    if isinstance(pipeline, Mapping):
        spec = validate(dict(pipeline), {}, "pipeline")
    elif isinstance(pipeline, (str, Path, PipelineSpec)):
        spec = pipeline
    else:
        raise ConfigError(f"pipeline must be a file path, a PipelineSpec or a mapping, not {type(pipeline).__name__}")
    temporary = out is None
    root = Path(tempfile.mkdtemp(prefix="cosim-")) if out is None else Path(out)
    try:
        summary = run_pipeline(spec, root, sets, force=force, executor=runner,
                               variants=list(variants) if variants is not None else None)
        results = Results(ResultFolder(summary.out_dir), summary)
    except BaseException:
        if temporary:
            shutil.rmtree(root, ignore_errors=True)
        raise
    if temporary:
        weakref.finalize(results, shutil.rmtree, root, ignore_errors=True)
    return results


def load(result_dir: str | Path) -> Results:
    """The results stored in a result folder (what ``cosim report`` reads).

    Parameters
    ----------
    result_dir : str or Path
        A pipeline's result folder (``out/<pipeline>/``), or the ``out`` folder above
        it when that holds exactly one.

    Raises
    ------
    ResultsMissing (a ConfigError)
        Not a result folder (or several below it: name one).
    """
    root = Path(result_dir)
    if root.is_dir() and not is_result_dir(root):
        below = sorted(p for p in root.iterdir() if p.is_dir() and is_result_dir(p))
        if len(below) == 1:
            root = below[0]
        elif below:
            raise ResultsMissing(f"{root}: holds {len(below)} result folders ({', '.join(p.name for p in below)}); "
                                 "load one of them")
    return Results(ResultFolder(root))


def _set_strings(overrides: Mapping[str, Any] | Sequence[str] | None) -> list[str]:
    """``--set`` strings; a mapping's values are written as JSON, which YAML 1.2 reads back exactly."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        raise ConfigError(f"set must be a mapping or a list of 'path=value' strings, not the string '{overrides}'",
                          key="set")
    if isinstance(overrides, Mapping):
        return [f"{key}={json.dumps(value, default=_plain)}" for key, value in overrides.items()]
    return [str(s) for s in overrides]


def _plain(value: Any) -> Any:
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return value.tolist()
    raise ConfigError(f"set: value {value!r} of type {type(value).__name__} cannot be written as YAML",
                      key="set")
