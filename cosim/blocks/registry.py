"""Find blocks by name (``trigger.beets``) or by import path (``pkg.mod:Class``)."""

from __future__ import annotations

import importlib
import pkgutil

from cosim.blocks.base import Block, BlockInfo
from cosim.errors import ConfigError

_REGISTRY: dict[str, type[Block]] = {}
_BROKEN: dict[str, str] = {}
_LOADED = False


def register(cls: type[Block]) -> type[Block]:
    """Class decorator: make ``cls`` findable under ``cls.kind``."""
    if not cls.kind:
        raise TypeError(f"{cls.__name__} has no 'kind'")
    other = _REGISTRY.get(cls.kind)
    if other is not None and other is not cls:
        raise TypeError(f"block kind {cls.kind!r} registered twice ({other.__name__}, {cls.__name__})")
    _REGISTRY[cls.kind] = cls
    return cls


def _load_builtin() -> None:
    """Import every module of the ``cosim.blocks`` package and its sub-packages once (they register)."""
    global _LOADED
    if _LOADED:
        return
    _LOADED = True
    import cosim.blocks as pkg

    for mod in sorted(pkgutil.walk_packages(pkg.__path__, prefix="cosim.blocks."), key=lambda m: m.name):
        if mod.name not in {"cosim.blocks.base", "cosim.blocks.registry"}:
            try:
                importlib.import_module(mod.name)
            except Exception as exc:  # one broken module must not hide every other block
                _BROKEN[mod.name] = f"{type(exc).__name__}: {exc}"


def block_class(kind: str, key: str | None = None) -> type[Block]:
    """The block class registered as ``kind``, or imported from ``package.module:Class``.

    Raises
    ------
    ConfigError
        Unknown name (the message lists the known ones) or failed import.
    """
    if ":" in kind:
        module, _, attr = kind.partition(":")
        try:
            cls = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as exc:
            raise ConfigError(f"cannot import block '{kind}': {exc}", key=key) from None
        if not (isinstance(cls, type) and issubclass(cls, Block)):
            raise ConfigError(f"'{kind}' is not a cosim Block subclass", key=key)
        return cls
    _load_builtin()
    try:
        return _REGISTRY[kind]
    except KeyError:
        broken = "".join(f"; module {m} failed to import ({e})" for m, e in sorted(_BROKEN.items()))
        raise ConfigError(
            f"unknown block '{kind}'; known blocks: {', '.join(sorted(_REGISTRY))}{broken}", key=key
        ) from None


def all_blocks() -> list[BlockInfo]:
    """Every registered block, sorted by name."""
    _load_builtin()
    return [BlockInfo(k, c, c.describe(), c.params) for k, c in sorted(_REGISTRY.items())]
