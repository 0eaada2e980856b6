"""Read pipeline YAML (YAML 1.2 via ruamel.yaml) into a validated :class:`PipelineSpec`.

Every problem of a file is reported at once, each as ``file:line:column: key.path: message``.

Limits that keep a hostile or mistaken file from hanging the loader: a file is at most
:data:`MAX_FILE_BYTES` (5 MB, far above any real pipeline), and its YAML aliases may expand
the document to at most :data:`MAX_NODES` nodes (an "alias bomb" of 10 levels of 10
aliases would expand to 10^10).
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

from pydantic import ValidationError
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError

from cosim.errors import ConfigError, ConfigErrors
from cosim.pipeline.model import PipelineSpec
from cosim.pipeline.overrides import Overrides

Pos = tuple[str, int | None, int | None]

#: largest pipeline file read, bytes
MAX_FILE_BYTES = 5_000_000
#: most nodes a document may have once its aliases are expanded; a file within
#: MAX_FILE_BYTES has fewer without aliases (every node takes at least two characters)
MAX_NODES = 5_000_000


class _Budget:
    """Counts expanded nodes; an alias bomb exhausts it long before memory does."""

    def __init__(self, file: str, limit: int = MAX_NODES) -> None:
        self.file, self.left = file, limit

    def spend(self) -> None:
        self.left -= 1
        if self.left < 0:
            raise ConfigError(f"document expands to more than {MAX_NODES} nodes through YAML aliases "
                              f"(an alias bomb?); write the values out or use fewer aliases", file=self.file)


def _yaml() -> YAML:
    y = YAML(typ="rt")
    y.version = (1, 2)
    return y


def _plain(node: Any, budget: _Budget) -> Any:
    budget.spend()
    if isinstance(node, CommentedMap):
        return {str(k): _plain(v, budget) for k, v in node.items()}
    if isinstance(node, CommentedSeq):
        return [_plain(v, budget) for v in node]
    if hasattr(node, "__float__") and type(node).__name__ == "ScalarFloat":
        return float(node)
    if type(node).__name__ in ("ScalarInt",) or (isinstance(node, int) and not isinstance(node, bool)):
        return int(node)
    if isinstance(node, str):
        return str(node)
    return node


def _positions(node: Any, file: str, budget: _Budget, path: tuple = (),
               out: dict | None = None) -> dict[tuple, Pos]:
    """Map every key path of a ruamel tree to (file, line, column), 1-based."""
    out = {} if out is None else out
    budget.spend()
    if isinstance(node, CommentedMap):
        if not path:
            out[path] = (file, node.lc.line + 1, node.lc.col + 1)
        for k, v in node.items():
            try:
                ln, col = node.lc.key(k)
                out[path + (str(k),)] = (file, ln + 1, col + 1)
            except (KeyError, TypeError):
                out[path + (str(k),)] = out.get(path, (file, None, None))
            _positions(v, file, budget, path + (str(k),), out)
    elif isinstance(node, CommentedSeq):
        for i, v in enumerate(node):
            try:
                ln, col = node.lc.item(i)
                out[path + (i,)] = (file, ln + 1, col + 1)
            except (KeyError, TypeError, IndexError):
                out[path + (i,)] = out.get(path, (file, None, None))
            _positions(v, file, budget, path + (i,), out)
    return out


def read_yaml(path: Path) -> tuple[dict[str, Any], dict[tuple, Pos]]:
    """Plain data and key positions of one YAML file (ConfigError on syntax errors)."""
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ConfigError(f"file is {size / 1e6:.1f} MB; a pipeline file may be at most "
                              f"{MAX_FILE_BYTES / 1e6:.0f} MB", file=str(path))
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"cannot read pipeline: {exc.strerror}", file=str(path)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ConfigError(f"not UTF-8 text (byte 0x{raw[exc.start]:02x}); save the file as UTF-8",
                          file=str(path), line=line, column=column) from None
    try:
        tree = _yaml().load(text)
    except MarkedYAMLError as exc:
        mark = exc.problem_mark
        raise ConfigError(f"YAML syntax error: {exc.problem}", file=str(path),
                          line=mark.line + 1 if mark else None, column=mark.column + 1 if mark else None) from None
    if not isinstance(tree, CommentedMap):
        raise ConfigError("a pipeline file must be a mapping (name:, system:, experiment:, ...)", file=str(path))
    return _plain(tree, _Budget(str(path))), _positions(tree, str(path), _Budget(str(path)))


def _merge(base: Any, over: Any) -> Any:
    if isinstance(base, dict) and isinstance(over, dict):
        out = dict(base)
        for k, v in over.items():
            out[k] = _merge(base[k], v) if k in base else v
        return out
    return copy.deepcopy(over)


def _locate(pos: dict[tuple, Pos], loc: tuple, default: str) -> Pos:
    for n in range(len(loc), -1, -1):
        if loc[:n] in pos:
            return pos[loc[:n]]
    return (default, None, None)


def _key_path(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _clean_loc(loc: tuple) -> tuple:
    # pydantic adds the union tag ('fmu'/'block') and function names into loc; drop them
    return tuple(p for p in loc if p not in ("fmu", "block", "function-after[_equal_lengths(), list[any]]")
                 and not (isinstance(p, str) and ("[" in p and "]" in p and "(" in p)))


def _replaced(data: Any, path: tuple = ()) -> list[tuple]:
    """Key paths whose value (a list or scalar) replaces, not merges into, the base's."""
    if not isinstance(data, dict):
        return [path] if path else []
    return [p for k, v in data.items() for p in _replaced(v, path + (k,))]


def load_document(path: Path, _chain: tuple[Path, ...] = ()) -> tuple[dict[str, Any], dict[tuple, Pos]]:
    """The merged document (after ``extends``) and positions of every key.

    A position names the file that holds the key: an error in a base file points there.
    """
    data, pos = read_yaml(path)
    ext = data.get("extends")
    if ext:
        base_path = (path.parent / str(ext)).resolve()
        p = pos.get(("extends",), (str(path), None, None))
        where = {"file": p[0], "line": p[1], "column": p[2], "key": "extends"}
        if not base_path.is_file():
            raise ConfigError(f"file '{ext}' not found", **where)
        chain = (*_chain, path.resolve())
        if base_path in chain:
            cycle = " -> ".join(q.name for q in (*chain[chain.index(base_path):], base_path))
            raise ConfigError(f"extends cycle: {cycle}", **where)
        base, base_pos = load_document(base_path, chain)
        base.pop("name", None)
        base.pop("extends", None)
        # a list this file gives replaces the base's whole: forget the base's element positions
        for rp in _replaced(data):
            for k in [k for k in base_pos if len(k) > len(rp) and k[:len(rp)] == rp]:
                del base_pos[k]
        data = _merge(base, data)
        base_pos.update(pos)
        pos = base_pos
        # `variant: null` in the extending file drops a variant of the base
        if isinstance(data.get("variants"), dict):
            data["variants"] = {k: v for k, v in data["variants"].items() if v is not None}
    return data, pos


def validate(data: dict[str, Any], pos: dict[tuple, Pos], file: str) -> PipelineSpec:
    """Validate plain data; every problem reported at once with its position."""
    try:
        spec = PipelineSpec.model_validate(data)
    except ValidationError as exc:
        errors = []
        for err in exc.errors():
            loc = _clean_loc(tuple(err["loc"]))
            f, ln, col = _locate(pos, loc, file)
            msg = err["msg"]
            if err["type"] == "extra_forbidden":
                msg = "unknown key"
            elif err["type"] == "missing":
                msg = "required key missing"
            elif err["type"] == "value_error":
                msg = msg.removeprefix("Value error, ")
            errors.append(ConfigError(msg, file=f, line=ln, column=col, key=_key_path(loc)))
        raise ConfigErrors(errors) from None
    problems = []
    if spec.system is None:
        problems.append(ConfigError("required key missing (here or in the extended file)", file=file,
                                    line=1, column=1, key="system"))
    if spec.experiment is None:
        problems.append(ConfigError("required key missing (here or in the extended file)", file=file,
                                    line=1, column=1, key="experiment"))
    if spec.system is not None and spec.system.ssp is not None:
        # only a pipeline read from its file has the folder an SSP path is relative to
        problems.append(ConfigError("an SSP system is expanded when the pipeline file is read "
                                    "(cosim run FILE, cosim.run(path)); a pipeline held in memory names "
                                    "its components", file=file, key="system.ssp"))
    problems += _metric_problems(spec, pos, file)
    if problems:
        raise ConfigErrors(problems)
    return spec


def _metric_problems(spec: PipelineSpec, pos: dict[tuple, Pos], file: str) -> list[ConfigError]:
    """Metric entries the metrics layer rejects (unknown kind, bad options), with positions."""
    from cosim.metrics import MetricSpec

    out, names = [], set()
    for i, m in enumerate(spec.metrics):
        f, ln, col = _locate(pos, ("metrics", i), file)
        if m.name in names:
            out.append(ConfigError(f"metric name '{m.name}' used twice", file=f, line=ln, column=col,
                                   key=f"metrics[{i}].name"))
        names.add(m.name)
        try:
            MetricSpec(name=m.name, kind=m.kind, options=dict(m.options),
                       signal=tuple(m.signal) if isinstance(m.signal, list) else m.signal,
                       reference=tuple(m.reference) if isinstance(m.reference, list) else m.reference)
        except ConfigError as exc:
            out.append(ConfigError(exc.message.splitlines()[0], file=f, line=ln, column=col, key=f"metrics[{i}]"))
    return out


def load_pipeline(path: str | Path, overrides: Overrides | list[str] | None = None
                  ) -> tuple[PipelineSpec, dict[tuple, Pos]]:
    """Read, merge, apply ``--set`` overrides and validate a pipeline file.

    Parameters
    ----------
    path : str or Path
    overrides : Overrides or list of str
        Parsed overrides, or ``path=value`` strings (parsed here; the value is YAML 1.2,
        ``1e-3`` is a number).
    """
    path = Path(path)
    data, pos = load_document(path)
    system = data.get("system")
    if isinstance(system, dict) and "ssp" in system:
        # imported only for an SSP system (it reads XML with lxml: ~35 ms of every start-up);
        # it builds on this module's merge
        from cosim.pipeline.ssp import expand_ssp

        expand_ssp(data, pos)
    Overrides.parse(overrides).apply(data)
    return validate(data, pos, str(path)), pos


def apply_overrides(spec: PipelineSpec, overrides: Overrides | list[str] | None = None) -> PipelineSpec:
    """An already loaded pipeline with ``--set`` style overrides applied and validated again.

    What :func:`load_pipeline` does to the file's document, done to a pipeline held in
    memory (the Python API); without overrides ``spec`` itself is returned.
    """
    overrides = Overrides.parse(overrides)
    if not overrides:
        return spec
    data = spec.model_dump(mode="json", exclude_unset=True)
    overrides.apply(data)
    return validate(data, {}, spec.name)
