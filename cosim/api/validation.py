"""Keyword arguments of the Python API validated by the pipeline's own models."""

from __future__ import annotations

from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from cosim.errors import ConfigError, ConfigErrors

M = TypeVar("M", bound=BaseModel)


def validated(model: type[M], data: dict[str, Any], where: str) -> M:
    """``model`` validated from ``data``; every problem in one :class:`ConfigErrors`.

    Each problem names its key path below ``where`` (e.g. ``figure.signals``), as the
    loader does for a pipeline file (there is no file position for keyword arguments).
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        errors = []
        for err in exc.errors():
            loc = ".".join(str(p) for p in err["loc"] if not _is_tag(p))
            msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
            errors.append(ConfigError(msg, key=f"{where}.{loc}" if loc else where))
        raise ConfigErrors(errors) from None


def _is_tag(part: Any) -> bool:
    # pydantic puts union tags and validator names into the location
    return isinstance(part, str) and (part in ("fmu", "block") or "(" in part)
