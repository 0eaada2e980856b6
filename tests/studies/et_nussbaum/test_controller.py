"""controller.nussbaum_dsc in the co-simulation against an independent solve_ivp of the closed loop."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cosim.blocks import block_class
from cosim.blocks.approximators.rbf import GaussianRBF
from cosim.fmi import build_fmu
from cosim.master.algorithm import Master
from cosim.master.experiment import Experiment
from cosim.system import FmuComponent, System

from .closed_loop_reference import GAINS, closed_loop, initial_state

X0 = (0.3, 0.0)
STOP = 3.0


def cosim_example1(kind: str, step: float):
    g = GAINS
    plant = FmuComponent("plant", build_fmu("NonStrictStochastic2"),
                         {"noise": 0.0, "actuator": 0, "x1_0": X0[0], "x2_0": X0[1], "dt": step})
    ctrl = block_class("controller.nussbaum_dsc")(
        "ctrl", n=2, k=list(g["k"]), c=list(g["c"]), a=list(g["a"]), gamma=list(g["gamma"]),
        kappa=list(g["kappa"]), l=list(g["l"]), filter_tau=[g["tau"]], beta=g["beta"], lam=g["lam"],
        sigma=g["sigma"], mu0=g["mu0"], iota=g["iota"], o=g["o"], eps_s=g["eps"], nussbaum=kind,
        rbf_width=g["width"])
    comps = {"plant": plant, "ref": block_class("sine")("ref", amplitude=[1.0], omega=1.0), "ctrl": ctrl,
             "trig": block_class("trigger.periodic")("trig", period=step)}
    system = System(comps, ["plant.x -> ctrl.x", "ref.y -> ctrl.yd", "ctrl.varpi -> trig.u", "trig.y -> plant.v"])
    exp = Experiment(start=0.0, stop=STOP, step=step, record=("plant.x", "ctrl.xi", "ctrl.theta"))
    return Master(system, exp).run()


def reference(kind: str, t_eval: np.ndarray) -> np.ndarray:
    sol = solve_ivp(closed_loop, (0.0, STOP), initial_state(X0, kind), args=(kind,), t_eval=t_eval,
                    method="LSODA", rtol=1e-9, atol=1e-11)
    assert sol.success
    return sol.y


@pytest.mark.parametrize("kind", ["exp_cos", "sq_cos"])
def test_converges_to_monolithic_closed_loop(kind):
    errors = []
    for step in (2e-3, 1e-3):
        res = cosim_example1(kind, step)
        frame = res.signals_frame("r")
        ref = reference(kind, frame.time.values)
        e_x = np.max(np.abs(frame[["plant.x[0]", "plant.x[1]"]].values - ref[:2].T))
        e_xi = np.max(np.abs(frame["ctrl.xi[1]"].values - ref[7]))
        errors.append((e_x, e_xi))
    (ex2, exi2), (ex1, exi1) = errors
    # the loop is closed through a zero-order hold of H: first-order convergence in H
    # (measured: exp_cos 0.035 -> 0.017, sq_cos 0.0084 -> 0.0042 in x)
    assert ex1 < 0.03 and exi1 < 0.06
    assert ex1 < 0.6 * ex2 and exi1 < 0.6 * exi2
    # the Nussbaum argument moved: the test exercises the adaptation, not a fixed gain
    assert np.max(np.abs(ref[7])) > 1e-3


def test_rbf_fast_path_matches_gaussian_rbf():
    ctrl = block_class("controller.nussbaum_dsc")("ctrl", n=3, rbf_nodes=7, rbf_low=-1.5, rbf_high=2.5, rbf_width=1.3)
    net = GaussianRBF.evenly(4, 7, -1.5, 2.5, 1.3)
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = rng.normal(size=3)
        v = float(rng.normal())
        s = net.regressor(np.append(x, v))
        assert ctrl._s2(x.tolist(), v) == pytest.approx(float(s @ s), rel=1e-12, abs=1e-300)


@pytest.mark.parametrize("pipeline", ["et-nussbaum-example1.yaml", "et-nussbaum-example2.yaml"])
def test_spec_literal_control_form_diverges(pipeline):
    """The spec's literal varpi = -(1+mu0)[alpha_n tanh(v^3 alpha_n/o) + ...] has the sign of -v_n
    whatever N(xi_n) is, so with h_n < 0 it pushes the wrong way; N(xi_n) outside tracks."""
    from pathlib import Path

    from cosim.errors import SimulationError
    from cosim.pipeline.build import build_experiment, build_system
    from cosim.pipeline.engine import prepare
    from cosim.pipeline.model import ExperimentSpec, SystemSpec

    path = Path(__file__).parents[3] / "pipelines" / pipeline

    def run(form: str):
        _, runs = prepare(path, [f"ctrl.control_form={form}", "experiment.stop=1.0", "seeds=1"])
        r = next(r for r in runs if r.variant == "periodic")
        system = build_system(SystemSpec.model_validate(r.system), Path(r.base_dir))
        return Master(system, build_experiment(ExperimentSpec.model_validate(r.experiment))).run()

    ok = run("nussbaum_gain").signals_frame("a")
    assert np.max(np.abs(ok["ctrl.z[0]"].to_numpy())) < 0.3
    with pytest.raises(SimulationError, match="OverflowError|non-finite"):
        run("spec_literal")
