# Paper 000, Example 2: the same loop (trigger relative_csch) under each input nonlinearity.
name: et-nussbaum-example2-actuators
extends: shared/et-nussbaum-example2-system.yaml
description: >
  Sweep of the actuator model of the Example 2 plant over none (0), saturation (1, |u| <= 2 and |u| <= 5),
  dead-zone (2, the spec's form), backlash (3, slope 1, gaps 0.2) and backlash-like hysteresis
  (4, Su et al. 2000: a = 1, c = 3.1635, B1 = 0.345), with the paper's trigger rule.
  20 noise seeds per actuator (fewer than the 100 of et-nussbaum-example2.yaml, to stay in the
  run-time budget: 120 runs, about 1.2 min wall with 2 workers (2.0 min for 100 of them at load average 3) on 2 cores). The parameters of every nonlinearity are ours
  (PLACEHOLDER): the paper names the four kinds but its values were lost.
system:
  components:
    plant:
      fmu: StochasticMassSpringDamper
      parameters: {sat_max: 2.0, bl_m: 1.0, bl_br: 0.2, bl_bl: 0.2, hy_a: 1.0, hy_c: 3.1635, hy_b1: 0.345}
sweep:
  zip:   # saturation at two levels: |u| <= 2 (tight) and |u| <= 5
    system.components.plant.parameters.actuator: [0, 1, 1, 2, 3, 4]
    system.components.plant.parameters.sat_max: [2.0, 2.0, 5.0, 2.0, 2.0, 2.0]
seeds: 20
metrics:
  - {name: rms_z1, kind: rms, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 5.0}}
  - {name: max_abs_z1_late, kind: max_abs, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 5.0}}
  - {name: settling_z1_01, kind: settling_time, signal: "ctrl.z[0]", reference: 0.0, options: {band: 0.1, reference_scale: 1.0}}
  - {name: triggers, kind: trigger_count, options: {component: trig}}
  - {name: saving_vs_periodic, kind: communication_saving, options: {component: trig, period: 0.01}}
  - {name: iet_min, kind: iet_min, options: {component: trig}}
  - {name: max_abs_u_minus_v, kind: max_abs, signal: "plant.u[0]", reference: "plant.v_applied[0]"}
  - {name: max_abs_x2, kind: max_abs, signal: "plant.x[1]"}
  - {name: max_abs_N2, kind: max_abs, signal: "ctrl.N[1]"}
report:
  title: "Paper 000, Example 2: input nonlinearities (none, saturation, dead-zone, backlash, hysteresis)"
  intro: >
    The Example 2 loop of et-nussbaum-example2.yaml with the paper's trigger rule, swept over
    the plant's actuator model (0 none, 1 saturation, 2 dead-zone, 3 backlash, 4 hysteresis), 20 noise
    seeds each (saturation at two levels). The paper states that its controller covers all four nonlinearities through
    u = phi1(v, t) v + phi2(v, t); it shows only one. All nonlinearity parameters and all gains are OURS
    (PLACEHOLDER).
  figures:
    - {kind: input, name: u-v-per-actuator, signals: ["plant.u[0]", "plant.v_applied[0]"], runs: first, t_to: 6.0,
        title: "u(v(t)) and v(t) per actuator model", caption: "First seed of each sweep point, first 6 s."}
    - {kind: ensemble, name: z1-per-actuator, signals: ["ctrl.z[0]"], spread: quantile,
        title: "Tracking error z1 per actuator model", caption: "Ensemble mean with the 5-95 % band."}
  tables:
    - {title: "Per actuator model (mean ± std over 20 seeds)", by: [system.components.plant.parameters.actuator, system.components.plant.parameters.sat_max],
        metrics: [rms_z1, max_abs_z1_late, settling_z1_01, triggers, saving_vs_periodic, iet_min, max_abs_u_minus_v, max_abs_x2, max_abs_N2]}
  notes:
    - "A failed run is one whose Nussbaum argument xi_2 wound up past the first lobe of exp_cos (overflow) while the actuator saturated: a saturation level below what tracking y_d = sin t needs breaks the assumption phi1 >= phi1_min > 0 of the paper's input model u = phi1 v + phi2."
  scorecard:
    - {name: "tracking under every nonlinearity (worst sweep point's mean RMS of z1 after 5 s)", paper: "covered by the design",
        measured: "max(rms_z1)", test: "< 0.1", note: "max over the runs that finished, all sweep points; threshold ours"}
    - {name: "no Zeno under every nonlinearity", paper: "bounded away from 0", measured: "min_gap(events, component=trig)", test: "> 1e-4", unit: s}
    - {name: "all runs finished", claim: info, paper: "-", measured: "count(runs, status=failed)", test: "< 1",
        note: "a failed run is a run whose signals overflowed (Nussbaum argument past the first lobe of exp_cos)"}
