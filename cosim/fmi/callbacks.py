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
