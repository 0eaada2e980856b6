"""Which FMI interface of an FMU cosim runs, and the slave that runs it.

Co-Simulation when the FMU has it (the FMU's own solver, the fast C stepper),
Model Exchange when that is all it has or when the component asks for it
(``interface: model_exchange``); anything else (FMI 1.0, FMI 3.0 Scheduled
Execution only) is refused with one line naming what the FMU offers.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from cosim.errors import ConfigError

from .description import SUPPORTED, offered
from .model_exchange import ModelExchangeSlave
from .slave import FmuSlave, _model_description, extracted

Interface = Literal["co_simulation", "model_exchange"]
INTERFACES: tuple[str, ...] = ("co_simulation", "model_exchange")


def choose_interface(path: Path | str, instance_name: str, requested: str | None = None,
                     validate: bool = True) -> Interface:
    """The interface to run ``path`` with.

    Parameters
    ----------
    path : Path or str
        The ``.fmu`` file.
    instance_name : str
        Component name, for messages (the ConfigError's key is ``<name>.interface``).
    requested : {"co_simulation", "model_exchange"}, optional
        What the component asked for; None: Co-Simulation if offered, else Model Exchange.

    Raises
    ------
    ConfigError
        The FMU offers neither interface cosim runs, or not the one requested.
    """
    md = _model_description(extracted(path), instance_name, validate)
    version = str(md.fmiVersion)
    has = {"co_simulation": md.coSimulation is not None, "model_exchange": md.modelExchange is not None}
    if not (version.startswith("2.") or version.startswith("3.")) or not any(has.values()):
        raise ConfigError(f"FMU '{instance_name}' offers {offered(md)}; {SUPPORTED}")
    if requested is None:
        return "co_simulation" if has["co_simulation"] else "model_exchange"
    if requested not in INTERFACES:
        raise ConfigError(f"unknown interface '{requested}' (one of {', '.join(INTERFACES)})",
                          key=f"{instance_name}.interface")
    if not has[requested]:
        raise ConfigError(f"interface: {requested}, but FMU '{instance_name}' ({Path(path).name}) offers "
                          f"{offered(md)}", key=f"{instance_name}.interface")
    return requested  # type: ignore[return-value]


def open_slave(path: Path | str, instance_name: str, parameters: Mapping[str, Any] | None = None,
               tolerance: float | None = None, validate: bool = True,
               interface: str | None = None) -> FmuSlave | ModelExchangeSlave:
    """Load ``path`` as the slave of the interface :func:`choose_interface` picks."""
    kind = choose_interface(path, instance_name, interface, validate)
    cls = ModelExchangeSlave if kind == "model_exchange" else FmuSlave
    return cls(path, instance_name, parameters, tolerance=tolerance, validate=validate)
