"""Our plants built as Model Exchange FMUs, run by FMPy with CVode, against their CS builds.

Every plant FMU offers Co-Simulation; the deterministic ones also declare Model
Exchange in the same .fmu (one binary, one modelDescription with both
elements).  FMPy is the importer: ``simulate_fmu(..., fmi_type=...)``.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from cosim.fmi import build_fmu, list_models, validate

def _log(env, name, status, category, message) -> None:
    """An explicit logger for every FMPy call that may log.

    FMPy's native logger proxy keeps one global pointer to the last Python logger
    registered; cosim's slaves register theirs, so once such a slave is gone an FMU
    logging through FMPy's default callbacks would call freed memory.  Passing a
    logger makes FMPy register a live one for the call."""


ME_PLANTS = ["AffineNonlinear2", "BouncingBall", "CartPendulum", "LagWithStop", "MassSpringDamper",
             "MassSpringDamper3", "ModeCounter", "ModeCounter3", "RobotArm"]
# noise on by default (SDEs), and ArrayLag3 (FMI 3.0 array ports), CS only
CS_ONLY = ["ArrayLag3", "NonStrictStochastic2", "StochasticMassSpringDamper"]
# Plants whose signals are continuous over the run (no state events), compared point by point.
SMOOTH = {"AffineNonlinear2": {}, "CartPendulum": {}, "LagWithStop": {"t_stop": 10.0},
          "MassSpringDamper": {"x0": 1.0, "F": 0.5}, "MassSpringDamper3": {"x0": 1.0, "F": 0.5},
          "RobotArm": {"u": 0.3}}
RTOL = 1e-10  # CVode relative tolerance for the comparisons


def test_every_plant_is_classified():
    assert sorted(ME_PLANTS + CS_ONLY) == list_models()


@pytest.mark.parametrize("model", ME_PLANTS + CS_ONLY)
def test_built_fmu_validates_and_declares_its_interfaces(model):
    path = build_fmu(model)
    assert validate_fmu(str(path)) == []
    assert validate(path) == []
    md = read_model_description(str(path))
    assert md.coSimulation is not None
    if model in CS_ONLY:
        assert md.modelExchange is None
        return
    me = md.modelExchange
    assert me is not None and me.modelIdentifier == md.coSimulation.modelIdentifier
    assert me.canGetAndSetFMUstate and me.canSerializeFMUstate
    states = [d.variable.derivative for d in md.derivatives]
    assert len(states) == md.numberOfContinuousStates >= 1
    assert all(s is not None and s.variability == "continuous" for s in states)
    assert md.numberOfEventIndicators == (1 if model in ("BouncingBall", "ModeCounter", "ModeCounter3") else 0)


@pytest.mark.parametrize("model", sorted(SMOOTH))
def test_model_exchange_build_equals_cosimulation_build(model):
    # CS integrates with RK4 at dt = 1e-3 (global error ~1e-12 on these plants); CVode at
    # rtol 1e-10 was measured within 5e-8 of it.  1e-6 relative to the signal's range leaves
    # a margin of 20 while a wrong derivative, state order or stale output is off by > 1e-3.
    path = str(build_fmu(model))
    start = SMOOTH[model]
    cs = simulate_fmu(path, logger=_log, fmi_type="CoSimulation", stop_time=3.0, output_interval=0.01, start_values=start)
    me = simulate_fmu(path, logger=_log, fmi_type="ModelExchange", stop_time=3.0, output_interval=0.01,
                      start_values=start, relative_tolerance=RTOL)
    assert len(cs) == len(me) == 301
    np.testing.assert_allclose(me["time"], cs["time"], rtol=0, atol=1e-12)
    moving = 0
    for name in cs.dtype.names[1:]:
        scale = 1.0 + float(np.ptp(cs[name]))
        np.testing.assert_allclose(me[name], cs[name], rtol=0, atol=1e-6 * scale, err_msg=name)
        moving += np.ptp(cs[name]) > 1e-3
    assert moving >= 1  # the comparison is between trajectories that move


def test_model_exchange_refuses_a_plant_whose_noise_is_on():
    path = str(build_fmu("MassSpringDamper"))
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        simulate_fmu(path, logger=_log, fmi_type="ModelExchange", stop_time=0.1, start_values={"sigma": 0.2})


def _bounce_times(g: float, e: float, h0: float, n: int) -> np.ndarray:
    """Analytic bounce times (s): t1 = sqrt(2 h0/g), then flights of 2 e^k v1 / g."""
    t1 = np.sqrt(2.0 * h0 / g)
    flights = 2.0 * e ** np.arange(1, n) * g * t1 / g
    return np.concatenate([[t1], t1 + np.cumsum(flights)])


@pytest.mark.parametrize("fmi_type, tol", [("CoSimulation", 1e-12), ("ModelExchange", 1e-6)])
def test_bouncing_ball_bounce_times_match_analytic(fmi_type, tol):
    # CS: RK4 is exact on free fall, and the FMU bisects the crossing to 1e-12 substeps
    # (1e-15 s); measured 1e-15 s.  ME: the event time is CVode's root (rtol 1e-8),
    # measured 7e-8 s.
    path = str(build_fmu("BouncingBall"))
    kw = {"relative_tolerance": 1e-8} if fmi_type == "ModelExchange" else {}
    r = simulate_fmu(path, logger=_log, fmi_type=fmi_type, stop_time=3.0, output_interval=0.01,
                     start_values={"e": 0.7, "h0": 1.5}, output=["h", "v", "t_bounce", "bounces"], **kw)
    times = np.unique(r["t_bounce"][r["t_bounce"] > 0])
    expected = _bounce_times(9.81, 0.7, 1.5, 20)
    expected = expected[expected < 3.0]
    assert len(times) == len(expected) >= 5
    np.testing.assert_allclose(times, expected, rtol=0, atol=tol)
    assert r["bounces"][-1] == len(expected)
    assert r["h"].min() >= -1e-9  # never through the floor
