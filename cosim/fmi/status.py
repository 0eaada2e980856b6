"""FMI call outcomes -> typed errors: the one place that interprets an FMI status.

Both the per-call adapter (:class:`~cosim.fmi.slave.FmuSlave`) and the C stepper
(:class:`~cosim.fmi.stepper.FmuStepper`) hand every non-OK outcome to
:func:`check_status`, so a status, a termination request or an early return reads
the same whichever path made the call.
"""

from __future__ import annotations

import logging

from cosim.errors import FmiCallError, FmuEarlyReturn, FmuTerminated

log = logging.getLogger(__name__)

OK, WARNING = 0, 1
# out-flags of an FMI 3.0 doStep, as csrc/stepper.c reports them (bit mask)
TERMINATE = 1
EARLY_RETURN = 2


def check_status(fmu: str, function: str, time: float, status: int, flags: int = 0,
                 fmu_time: float = float("nan")) -> None:
    """Raise the typed error for one FMI call's outcome; log a Warning and return.

    Parameters
    ----------
    fmu : str
        Instance name of the FMU.
    function : str
        FMI function called, e.g. ``fmi2DoStep``.
    time : float
        Simulation time of the call in s (for doStep: the communication point it started from).
    status : int
        FMI status returned (0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal, 5 Pending).
    flags : int
        :data:`TERMINATE` and/or :data:`EARLY_RETURN` from an FMI 3.0 doStep.
    fmu_time : float
        The FMU's ``lastSuccessfulTime`` in s (FMI 3.0 doStep only).

    Raises
    ------
    FmiCallError
        Status Discard, Error, Fatal or Pending.
    FmuTerminated
        The FMU returned OK or Warning but asked to terminate the simulation.
    FmuEarlyReturn
        The FMU returned OK or Warning but ended the step early.
    """
    if status > WARNING:
        raise FmiCallError(fmu, function, time, status)
    if status == WARNING:
        log.warning("FMU '%s': %s returned Warning at t=%.9g s", fmu, function, time)
    if flags & TERMINATE:
        raise FmuTerminated(fmu, function, time, fmu_time)
    if flags & EARLY_RETURN:
        raise FmuEarlyReturn(fmu, function, time, fmu_time)
