"""The exception hierarchy of cosim.

Every error a user can cause derives from :class:`CosimError`; the CLI maps the
class to an exit code (``exit_code``) and prints ``str(error)`` on one line.
"""

from __future__ import annotations

from dataclasses import dataclass


class CosimError(Exception):
    """Root of all cosim errors. ``exit_code`` is what the CLI returns."""

    exit_code: int = 1


class ConfigError(CosimError, ValueError):
    """Bad configuration: a pipeline file, a ``--set`` override, block parameters.

    Parameters
    ----------
    message : str
        What is wrong, in one line.
    file, line, column : optional
        Where (1-based line and column), when known.
    key : str, optional
        Dotted key path inside the document, e.g. ``system.components.ctrl.parameters.K``.
    """

    exit_code = 2

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        key: str | None = None,
    ) -> None:
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.key = key
        super().__init__(self._format())

    def _format(self) -> str:
        where = ""
        if self.file is not None:
            where = self.file
            if self.line is not None:
                where += f":{self.line}"
                if self.column is not None:
                    where += f":{self.column}"
            where += ": "
        key = f"{self.key}: " if self.key else ""
        return f"{where}{key}{self.message}"


class ConfigErrors(ConfigError):
    """Several configuration problems of one file, reported together (one per line)."""

    def __init__(self, errors: list[ConfigError]) -> None:
        self.errors = list(errors)
        CosimError.__init__(self, "\n".join(str(e) for e in self.errors))
        self.message = str(self)
        self.file = errors[0].file if errors else None
        self.line = errors[0].line if errors else None
        self.column = errors[0].column if errors else None
        self.key = errors[0].key if errors else None


class OutputError(CosimError):
    """The result folder cannot be used (a file in its way, no permission): a usage error."""

    exit_code = 2


@dataclass(frozen=True)
class SystemProblem:
    """One problem of a system definition, with the place in the document it is about.

    Attributes
    ----------
    message : str
        What is wrong, in one line (without the connection text).
    path : tuple
        Key path inside the pipeline document, e.g. ``("system", "connections", 3)``
        or ``("system", "components", "ctrl")``.
    connection : str
        The connection text (``"a.y -> b.u"``) when the problem is about one, else ``""``.
    """

    message: str
    path: tuple[str | int, ...] = ("system", "connections")
    connection: str = ""

    def __str__(self) -> str:
        return f"{self.connection}: {self.message}" if self.connection else self.message


class SystemDefinitionError(ConfigError):
    """A system that cannot be simulated: unknown port, size mismatch, algebraic loop, ...

    Parameters
    ----------
    problems : list of SystemProblem
        Every problem found, in the order found.
    """

    def __init__(self, problems: list[SystemProblem]) -> None:
        self.problems = list(problems)
        text = [str(p) for p in self.problems]
        super().__init__(text[0] if len(text) == 1 else f"{len(text)} problems: " + "; ".join(text))

    def __reduce__(self) -> tuple:  # picklable to and from worker processes
        return (type(self), (self.problems,))


class FmuError(CosimError):
    """An FMU could not be built, loaded or validated."""


class FmiCallError(FmuError):
    """An FMI function returned a status above OK.

    Parameters
    ----------
    fmu : str
        Instance (component) name of the FMU.
    function : str
        FMI function name, e.g. ``fmi2DoStep``.
    time : float
        Simulation time in s at which the call was made.
    status : int
        The FMI status code (1 warning, 2 discard, 3 error, 4 fatal, 5 pending).
    """

    STATUS_NAMES = {1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}

    def __init__(self, fmu: str, function: str, time: float, status: int) -> None:
        self.fmu = fmu
        self.function = function
        self.time = time
        self.status = status
        name = self.STATUS_NAMES.get(status, str(status))
        super().__init__(
            f"FMU '{fmu}': {function} returned {name} (status {status}) at t={time:.9g} s"
        )


class FmuTerminated(FmuError):
    """An FMU asked to end the simulation (FMI 3.0 ``doStep`` with ``terminateSimulation``).

    Parameters
    ----------
    fmu : str
        Instance (component) name of the FMU.
    function : str
        The FMI function that made the request, e.g. ``fmi3DoStep``.
    time : float
        Last successful communication point in s: the start of the step that asked to stop.
    fmu_time : float
        The FMU's ``lastSuccessfulTime`` in s.
    """

    def __init__(self, fmu: str, function: str, time: float, fmu_time: float) -> None:
        self.fmu = fmu
        self.function = function
        self.time = time
        self.fmu_time = fmu_time
        super().__init__(f"FMU '{fmu}' asked to terminate the simulation at t={fmu_time:.9g} s "
                         f"({function} terminateSimulation, in the step from t={time:.9g} s)")

    def __reduce__(self) -> tuple:
        return (type(self), (self.fmu, self.function, self.time, self.fmu_time))


class FmuEarlyReturn(FmuError):
    """An FMU ended a step before its end (FMI 3.0 ``earlyReturn``), which a fixed grid cannot use.

    Parameters are those of :class:`FmuTerminated`; ``fmu_time`` is where the FMU stopped.
    """

    def __init__(self, fmu: str, function: str, time: float, fmu_time: float) -> None:
        self.fmu = fmu
        self.function = function
        self.time = time
        self.fmu_time = fmu_time
        super().__init__(f"FMU '{fmu}': {function} returned early at t={fmu_time:.9g} s in the step "
                         f"from t={time:.9g} s (the master steps on a fixed grid)")

    def __reduce__(self) -> tuple:
        return (type(self), (self.fmu, self.function, self.time, self.fmu_time))


class SimulationError(CosimError):
    """A run failed while simulating (block raised, non-finite signal, ...)."""
