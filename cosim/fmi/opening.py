"""Opening an FMU: extract, describe, check; the load-time part both slave kinds share.

Everything here is done once per FMU file (or extracted FMU) per process and kept: the
members of an ensemble are many instances of one FMU, and each used to pay the
extraction check (hashing, resolving the cache folder), the interface and the platform
check again.
"""

from __future__ import annotations

import logging
import os
import stat
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from fmpy import platform, supported_platforms

from cosim.errors import ConfigError, FmiCallError, FmuError

from .archive import extract_fmu
from .description import FmuInterface, read_interface
from .model_description import read_validated
from .parameters import check_parameters

log = logging.getLogger("cosim.fmi.slave")

Value = float | int | bool | str

_DESCRIPTIONS: dict[tuple[str, bool], tuple[Any, tuple[str, ...]]] = {}
_INTERFACES: dict[tuple[str, bool, str, str], FmuInterface] = {}  # read_interface per extracted FMU
_PLATFORM_OK: set[str] = set()  # extracted FMUs whose binary for this platform was found
_WARNED: set[str] = set()  # FMUs whose unported variables were named once already


_EXTRACTED: dict[tuple[str, int, int, str | None], Path] = {}


def extracted(path: Path | str, st: os.stat_result | None = None) -> Path:
    """:func:`~cosim.fmi.archive.extract_fmu` once per FMU file (and cache folder) per process.

    Keyed by the file's size and modification time (``st``: its ``os.stat``, if known), as
    the hash memo is, so a rebuilt FMU is extracted anew; hashing and resolving the cache
    folder cost about 1 ms a call.
    """
    try:
        st = st or os.stat(path)
    except OSError:
        return extract_fmu(path)  # it says why the file cannot be read
    key = (os.fspath(path), st.st_size, st.st_mtime_ns, os.environ.get("COSIM_CACHE"))
    unzip = _EXTRACTED.get(key)
    if unzip is None:
        unzip = _EXTRACTED[key] = extract_fmu(path)
    return unzip


def _model_description(unzip: Path, instance_name: str, validate: bool) -> Any:
    """FMPy's parsed model description, once per extracted FMU (the folder is named by its hash)."""
    key = (str(unzip), validate)
    if key not in _DESCRIPTIONS:
        _DESCRIPTIONS[key] = read_validated(unzip / "modelDescription.xml", validate, instance_name)
    return _DESCRIPTIONS[key][0]


def _check_platform(path: Path, unzip: Path, instance_name: str, model_name: str) -> None:
    # a missing binary is a configuration problem: say so at load time, naming what it has
    if str(unzip) in _PLATFORM_OK:
        return
    found = supported_platforms(str(unzip))
    if platform in found:
        _PLATFORM_OK.add(str(unzip))
    else:
        has = ", ".join(p for p in found if p != "c-code") or "none"
        raise ConfigError(f"FMU '{instance_name}' ({path.name}, {model_name}) has no binary for {platform}; "
                          f"its platforms: {has}" + (" (it ships sources)" if "c-code" in found else ""))



def open_interface(slave: Any, path: Path | str, instance_name: str, parameters: Mapping[str, Value] | None,
                   tolerance: float | None, validate: bool, kind: str) -> Any:
    """The load-time part both slave kinds share: extract, describe, check, set the common attributes.

    Sets on ``slave``: ``path``, ``instance_name``, ``interface`` (of ``kind``), the port
    names, types and value references, ``readouts``, ``units``, ``start_values``,
    capabilities, ``default_step`` and the checked ``parameters``. Returns FMPy's model
    description.
    """
    slave.path = path if isinstance(path, Path) else Path(path)
    slave.instance_name = instance_name
    try:
        st: os.stat_result | None = os.stat(slave.path)
    except OSError:
        st = None
    if st is None or not stat.S_ISREG(st.st_mode):
        raise FmuError(f"FMU '{instance_name}': file {slave.path} not found")
    slave._unzip = extracted(slave.path, st)
    md = _model_description(slave._unzip, instance_name, validate)
    key = (str(slave._unzip), validate, kind, instance_name)  # frozen: every instance of the FMU shares it
    itf = _INTERFACES.get(key)
    if itf is None:
        itf = _INTERFACES[key] = read_interface(md, instance_name, kind)
    slave.interface = itf
    _check_platform(slave.path, slave._unzip, instance_name, itf.model_name)
    if itf.unported and str(slave._unzip) not in _WARNED:
        _WARNED.add(str(slave._unzip))
        log.warning("FMU '%s' (%s): not ports (String, Binary, Clock variables and arrays whose size is "
                    "not known at load time are not), neither connected nor recorded: %s",
                    instance_name, itf.model_name, ", ".join(itf.unported))
    slave._own_tolerance = tolerance
    slave.model_name = itf.model_name
    slave.fmi_version = itf.fmi_version
    slave.input_names = list(itf.input_names)
    slave.output_names = list(itf.output_names)
    slave.input_types = list(itf.input_types)
    slave.output_types = list(itf.output_types)
    slave._input_refs = list(itf.input_refs)
    slave._output_refs = list(itf.output_refs)
    slave.readouts = []  # variables read with the outputs that are no outputs
    slave.units = dict(itf.units)
    slave.start_values = dict(itf.start_values)
    slave.can_rollback = itf.can_rollback
    slave.output_feedthrough = itf.output_feedthrough
    slave.default_step = itf.default_step
    slave.parameters = dict(parameters or {})
    check_parameters(itf, slave.parameters, instance_name)
    return md


def release_instance(slave: Any, state_handles: list[Any], terminate: Callable[[], Any],
                     free_instance: Callable[[], Any], unload: Callable[[], Any] | None = None) -> None:
    """End an FMU instance as the FMI state machine allows (both slave kinds).

    Before Error: free the saved states, ``terminate`` (a failed FMU may refuse) and
    ``free_instance``; after Error only ``free_instance`` (that frees the states too);
    after Fatal, or when never instantiated, make no FMI call at all, only ``unload``
    (the Model Exchange slave's own FMPy object; a Co-Simulation instance shares its
    process-wide library and passes None).
    """
    if slave._instantiated and slave._failed_status < 3:
        for handle in state_handles:
            try:
                slave.free_state(handle)
            except FmiCallError:
                pass
        try:
            terminate()
        except Exception as exc:  # a failed FMU may refuse; still free it
            log.debug("FMU '%s': terminate failed: %s", slave.instance_name, exc)
        free_instance()
    elif slave._instantiated and slave._failed_status == 3:
        free_instance()
    elif unload is not None:
        unload()
