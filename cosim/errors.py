"""The exception hierarchy of cosim.

Every error a user can cause derives from :class:`CosimError`; the CLI maps the
class to an exit code (``exit_code``) and prints ``str(error)`` on one line.
"""

from __future__ import annotations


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


class SystemDefinitionError(ConfigError):
    """A system that cannot be simulated: unknown port, size mismatch, algebraic loop, ..."""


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


class SimulationError(CosimError):
    """A run failed while simulating (block raised, non-finite signal, ...)."""
