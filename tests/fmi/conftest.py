"""Fixtures for the FMU layer tests: real FMUs built from fmus/ (no mocks)."""

from __future__ import annotations

import shutil
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import numpy as np
import pytest

from cosim.fmi import FmuSlave, build_fmu
from cosim.fmi.locations import fmus_dir

sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture(scope="session")
def msd2() -> Path:
    """The FMI 2.0 MassSpringDamper FMU."""
    return build_fmu("MassSpringDamper")


@pytest.fixture(scope="session")
def msd3() -> Path:
    """The FMI 3.0 MassSpringDamper3 FMU."""
    return build_fmu("MassSpringDamper3")


@pytest.fixture
def plant_sandbox(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A private copy of fmus/ and an empty cache (env COSIM_FMUS / COSIM_CACHE)."""
    src = tmp_path / "fmus"
    shutil.copytree(fmus_dir(), src)
    monkeypatch.setenv("COSIM_FMUS", str(src))
    monkeypatch.setenv("COSIM_CACHE", str(tmp_path / "cache"))
    return src


class Run:
    """Drive an FmuSlave through a list of communication steps."""

    def __init__(self, path: Path, params: dict | None = None, name: str = "plant") -> None:
        self.slave = FmuSlave(path, name, params)
        self.u = np.zeros(len(self.slave.input_names))
        self.y = np.zeros(len(self.slave.output_names))
        self.slave.bind(self.u, self.y)
        self.t = 0.0
        self.slave.setup(0.0)

    def steps(self, hs: Sequence[float], control: Callable[[np.ndarray], float] | None = None) -> np.ndarray:
        """Take the steps ``hs`` (s); returns outputs after each, shape (len(hs), n_out)."""
        out = np.empty((len(hs), self.y.size))
        for n, h in enumerate(hs):
            if control is not None:
                self.u[0] = control(self.y)
            self.slave.set_inputs()
            self.slave.do_step(self.t, h)
            self.t += h
            self.slave.get_outputs()
            out[n] = self.y
        return out

    def close(self) -> None:
        self.slave.terminate()


@pytest.fixture
def run() -> Iterator[Callable[..., Run]]:
    """Factory ``run(path, params)`` -> :class:`Run`, terminated at teardown."""
    made: list[Run] = []

    def factory(path: Path, params: dict | None = None, name: str = "plant") -> Run:
        r = Run(path, params, name)
        made.append(r)
        return r

    yield factory
    for r in made:
        r.close()
