"""Logger callbacks that route FMU log messages to Python ``logging``."""

from __future__ import annotations

import logging
from ctypes import byref
from typing import Any

from fmpy import calloc, free
from fmpy.fmi2 import (
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

log = logging.getLogger("cosim.fmi.fmu")
_LEVEL = {0: logging.DEBUG, 1: logging.WARNING, 2: logging.WARNING, 3: logging.ERROR, 4: logging.CRITICAL}


def _text(raw: Any) -> str:
    if isinstance(raw, bytes):
        return raw.decode("utf-8", "replace")
    return "" if raw is None else str(raw)


def fmi2_callbacks(instance_name: str) -> fmi2CallbackFunctions:
    """FMI 2.0 callback struct with a logger for ``instance_name``.

    FMPy's logger proxy formats the variadic message in C before Python sees it.
    The caller must keep the returned struct alive while the instance exists.
    """

    def logger(env: Any, name: Any, status: int, category: Any, message: Any) -> None:
        log.log(_LEVEL.get(status, logging.ERROR), "FMU '%s' [%s]: %s", instance_name,
                _text(category), _text(message))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    from fmpy.logging import addLoggerProxy

    addLoggerProxy(byref(callbacks))
    return callbacks


def fmi3_log_callback(instance_name: str) -> Any:
    """A Python function usable as FMPy's FMI 3.0 ``logMessage`` callback."""

    def log_message(env: Any, status: int, category: Any, message: Any) -> None:
        log.log(_LEVEL.get(status, logging.ERROR), "FMU '%s' [%s]: %s", instance_name,
                _text(category), _text(message))

    return log_message


_SHARED2: dict[str, fmi2CallbackFunctions] = {}
_SHARED3: dict[str, Any] = {}
_NAMES: list[str] = []  # componentEnvironment k - 1 of a shared FMI 2.0 struct names _NAMES[k - 1]
_TARGET: Any = None


def _log_target(env: Any, name: Any, status: int, category: Any, message: Any) -> None:
    k = int(env or 0)
    instance = _NAMES[k - 1] if 0 < k <= len(_NAMES) else _text(name)
    log.log(_LEVEL.get(status, logging.ERROR), "FMU '%s' [%s]: %s", instance, _text(category), _text(message))


def shared_fmi2_callbacks(instance_name: str) -> fmi2CallbackFunctions:
    """The process's one FMI 2.0 callback struct for ``instance_name``, shared by every
    instance of that name and kept alive for the process.

    Its logger is the C stepper's ``cosim_fmi2_logger`` (which formats the variadic message
    and calls one Python function), not FMPy's proxy: that keeps one Python logger per
    process in a global that every new struct overwrites. The environment names the instance.
    """
    cb = _SHARED2.get(instance_name)
    if cb is not None:
        return cb
    global _TARGET
    from ctypes import CFUNCTYPE, c_char_p, c_int, c_void_p, cast

    from .stepper import _library

    lib = _library()
    if _TARGET is None:
        _TARGET = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p)(_log_target)
        lib.cosim_set_log_target(_TARGET)
    _NAMES.append(instance_name)
    cb = fmi2CallbackFunctions()
    cb.logger = cast(lib.cosim_fmi2_logger, fmi2CallbackLoggerTYPE)
    # libc's own functions: the FMU's allocations (its FMU states too) make no Python call
    cb.allocateMemory = cast(calloc, fmi2CallbackAllocateMemoryTYPE)
    cb.freeMemory = cast(free, fmi2CallbackFreeMemoryTYPE)
    cb.componentEnvironment = len(_NAMES)
    _SHARED2[instance_name] = cb
    return cb


def shared_fmi3_log_callback(instance_name: str) -> Any:
    """The process's one FMI 3.0 ``logMessage`` C callback for ``instance_name`` (kept alive)."""
    cb = _SHARED3.get(instance_name)
    if cb is None:
        from fmpy.fmi3 import fmi3LogMessageCallback

        cb = _SHARED3[instance_name] = fmi3LogMessageCallback(fmi3_log_callback(instance_name))
    return cb
