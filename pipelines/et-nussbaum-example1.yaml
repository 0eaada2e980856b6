# Paper 000, Example 1: event-triggered adaptive neural finite-time tracking with Nussbaum
# gains (a second-order non-strict feedback stochastic plant), Monte Carlo over 100 noise seeds per trigger rule.
name: et-nussbaum-example1
extends: shared/et-nussbaum-example1-system.yaml
description: >
  Paper 000 (J. Low Freq. Noise, Vib. Active Control 2023), Example 1: a second-order non-strict feedback stochastic plant
  with unknown time-varying control directions and a dead-zone input, tracking y_d = sin t
  under controller.nussbaum_dsc (DSC + compensation signals + RBF networks with one adaptive
  law + Nussbaum gains) and four rules for sending the control to the actuator:
  relative_csch (the paper's rule, located in continuous time), periodic (every H = 0.01 s),
  fixed_threshold (send-on-delta) and relative_threshold (Xing et al. 2017).
  100 noise seeds per rule. Horizon 20 s (PLACEHOLDER of the spec); the plant integrates
  Euler-Maruyama with dt = 1e-3 s (spec) inside a communication step H = 0.01 s, which the
  controller's continuous states (integrated by the master with the plant state held) allow;
  trigger instants are bisected to 1e-5 s inside the step. Measured cost on 2 cores: about
  2.8 to 3.2 min wall with 2 workers (7.4 min while the machine was shared at load average 6) for all runs.
variants:
  relative_csch:
    description: "paper's rule: |varpi - v| >= mu0 |v| + mu1 csch(1 + z1^2 + z2^2), mu0 = 0.2, mu1 = 1"
  periodic:
    description: "time-triggered baseline: v = varpi at every step H = 0.01 s"
    components:
      trig: {block: trigger.periodic, parameters: {period: 0.01}}
    remove_connections: [ctrl.z -> trig.z]
  fixed_threshold:
    description: "fixed threshold (send-on-delta): |varpi - v| >= 0.85 = mu1 csch(1)"
    components:
      trig: {block: trigger.send_on_delta, parameters: {delta: 0.85}}
    remove_connections: [ctrl.z -> trig.z]
  relative_threshold:
    description: "Xing et al. 2017: |varpi - v| >= 0.2 |v| + 0.85 (the csch term frozen at z = 0)"
    components:
      trig: {block: trigger.relative_threshold, parameters: {delta: 0.2, m: 0.85}}
    remove_connections: [ctrl.z -> trig.z]
seeds: 100
metrics:
  - {name: rms_z1, kind: rms, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 5.0}}
  - {name: max_abs_z1_late, kind: max_abs, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 5.0}}
  - {name: rms_z1_after_10s, kind: rms, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 10.0}}
  - {name: settling_z1_02, kind: settling_time, signal: "ctrl.z[0]", reference: 0.0, options: {band: 0.2, reference_scale: 1.0}}
  - {name: settling_z1_01, kind: settling_time, signal: "ctrl.z[0]", reference: 0.0, options: {band: 0.1, reference_scale: 1.0}}
  - {name: iae_z1, kind: iae, signal: "ctrl.z[0]", reference: 0.0}
  - {name: ise_z1_late, kind: effort_energy, signal: "ctrl.z[0]", options: {t_from: 5.0}}
  - {name: triggers, kind: trigger_count, options: {component: trig}}
  - {name: saving_vs_periodic, kind: communication_saving, options: {component: trig, period: 0.01}}
  - {name: iet_min, kind: iet_min, options: {component: trig}}
  - {name: iet_mean, kind: iet_mean, options: {component: trig}}
  - {name: max_abs_xi2, kind: max_abs, signal: "ctrl.xi[1]"}
  - {name: max_abs_N2, kind: max_abs, signal: "ctrl.N[1]"}
  - {name: max_abs_x2, kind: max_abs, signal: "plant.x[1]"}
  - {name: max_theta, kind: max_abs, signal: "ctrl.theta[0]"}
  - {name: max_abs_u_minus_v, kind: max_abs, signal: "plant.u[0]", reference: "plant.v_applied[0]"}
  - {name: effort_v, kind: effort_energy, signal: "plant.v_applied[0]"}
report:
  title: "Paper 000, Example 1: event-triggered adaptive neural finite-time tracking with Nussbaum gains"
  intro: >
    Reproduction of Example 1 of "Event-triggered adaptive neural finite-time tracking control
    for non-strict feedback stochastic nonlinear systems with unknown time-varying control
    directions and input nonlinearities" following ../shared/papers/spec-000-et-nussbaum.md.
    Most formulas of the paper were lost in extraction: the controller, the trigger rule and
    the compensation signals are the spec's RECONSTRUCTED forms, each a named option
    (ctrl.nussbaum, ctrl.control_form, ctrl.smoothing, ctrl.compensation, trig.z0, plant.actuator).
    The drift f1, f2 and diffusion g1, g2 and the dead-zone are the spec's PLACEHOLDERs (the paper's were lost). All design gains (k, c, a, gamma, kappa, l, filter_tau, beta, lam,
    sigma, mu0, mu1, iota, o, the RBF layout) are OURS (PLACEHOLDER): the paper lists them but
    the values were lost. The paper reports one sample path; claims "in probability" are shown
    here over 100 noise seeds per trigger rule (ensemble mean and 5-95 % band).
  figures:
    - {kind: response, name: fig2-x1-yd, signals: ["plant.x[0]"], reference: "ref.y[0]", variants: [relative_csch], runs: mean,
        title: "x1 and y_d (paper Figure 2)", caption: "Ensemble mean of x1 with the 5-95 % band over the noise seeds; y_d = sin t."}
    - {kind: ensemble, name: fig3-z1, signals: ["ctrl.z[0]"], spread: quantile,
        title: "Tracking error z1 (paper Figure 3)", caption: "Ensemble mean of z1 = x1 - y_d with the 5-95 % band, per trigger rule."}
    - {kind: xy, name: fig4b-u-against-v, signals: ["plant.v_applied[0]", "plant.u[0]"], variants: [relative_csch],
        title: "u(v) against v (input nonlinearity)", caption: "First seed; the actuator characteristic traced by the applied input."}
    - {kind: input, name: fig4-u-v, signals: ["plant.u[0]", "plant.v_applied[0]"], variants: [relative_csch], runs: first,
        title: "u(v(t)) and v(t) (paper Figure 4)", caption: "Actuator output u(v) (dead-zone) and the event-triggered input v, first seed."}
    - {kind: input, name: fig5-varpi-v, signals: ["ctrl.varpi[0]", "plant.v_applied[0]"], variants: [relative_csch], runs: first, t_to: 6.0,
        title: "varpi(t) and v(t) (paper Figure 5)", caption: "Time-triggered control varpi and the held input v (first seed, first 6 s): v is piecewise constant."}
    - {kind: ensemble, name: fig6-xi2-N2, signals: ["ctrl.xi[1]", "ctrl.N[1]"], variants: [relative_csch], spread: minmax,
        title: "xi2 and N(xi2) (paper Figure 6)", caption: "Nussbaum argument and gain of the last stage, mean and min-max over seeds."}
    - {kind: ensemble, name: fig7-x2, signals: ["plant.x[1]"], variants: [relative_csch], spread: quantile,
        title: "State x2 (paper Figure 7)", caption: "Ensemble mean of x2 with the 5-95 % band."}
    - {kind: ensemble, name: fig8-theta, signals: ["ctrl.theta[0]"], variants: [relative_csch], spread: minmax,
        title: "Adaptive parameter theta-hat (paper Figure 8)", caption: "Mean and min-max over seeds."}
    - {kind: inter_event, name: fig9-inter-event, component: trig, variants: [relative_csch], runs: first,
        title: "Inter-event times t_(k+1) - t_k (paper Figure 9)", caption: "Located trigger instants of the first seed; the minimum is marked."}
    - {kind: histogram, name: settling-z1, metric: settling_z1_01, bins: 20,
        title: "z1 settling time into |z1| <= 0.1", caption: "Distribution over seeds (neighbourhood radius 0.1 is ours; 0 = never left it)."}
    - {kind: histogram, name: iet-min, metric: iet_min, bins: 20, variants: [relative_csch, fixed_threshold, relative_threshold],
        title: "Minimum inter-event time per run", caption: "Zeno check: every run's smallest located inter-event time."}
    - {kind: transmissions, name: transmissions, period: 0.01, component: trig, runs: mean,
        title: "Cumulative transmissions", caption: "Mean over seeds against periodic sending every 0.01 s."}
  tables:
    - {title: "Tracking, communication and boundedness per trigger rule (mean ± std over seeds)",
        metrics: [rms_z1, ise_z1_late, rms_z1_after_10s, max_abs_z1_late, settling_z1_02, settling_z1_01, iae_z1, triggers, saving_vs_periodic, iet_min, iet_mean, max_abs_xi2, max_abs_N2, max_abs_x2, max_theta, max_abs_u_minus_v, effort_v]}
  scorecard:
    - {name: "x1 tracks y_d (RMS of z1 after 5 s)", paper: "small (Figure 2)", measured: "mean(rms_z1, variant=relative_csch)", test: "< 0.1", note: "threshold 0.1 (10 % of the reference amplitude) is ours"}
    - {name: "mean-square error of z1 after 5 s, E[(1/15) int_5^20 z1^2 dt]", paper: "-", measured: "mean(ise_z1_late, variant=relative_csch) / 15", test: "< 0.01", note: "ise_z1_late = int_5^20 z1^2 dt per run; threshold ours"}
    - {name: "z1 enters |z1| <= 0.2 for good before t = 10 s (slowest seed)", claim: by_construction, reason: "z1(0) = 0 and |z1| never reaches 0.2, so the band is never left: vacuous", paper: "finite time (Figure 3)", measured: "max(settling_z1_02, variant=relative_csch)", test: "< 10", nan_fails: true, unit: s, note: "settling time = last exit from the band (nan fails); the band radius is ours"}
    - {name: "z1 enters |z1| <= 0.1 for good before t = 10 s (slowest seed)", paper: "finite time (Figure 3)", measured: "max(settling_z1_01, variant=relative_csch)", test: "< 10", nan_fails: true, unit: s, note: "a tighter band than the residual set our PLACEHOLDER gains reach: the miss is a periodic lag set by k1, see pipelines/et-nussbaum-example1-k1-sweep.yaml for the k1 from which it holds"}
    - {name: "radius of the residual set: max |z1| after 5 s, 95 % quantile over seeds", paper: "small residual set", measured: "q95(max_abs_z1_late, variant=relative_csch)", test: "info"}
    - {name: "second moment of z1 after 10 s bounded (95 % quantile over seeds of the RMS)", paper: "bounded in probability", measured: "q95(rms_z1_after_10s, variant=relative_csch)", test: "< 0.15"}
    - {name: "u(v) differs from v through the nonlinearity", claim: by_construction, reason: "a property of the actuator nonlinearity (dead-zone/hysteresis) itself, not of the controller", paper: "Figure 4", measured: "mean(max_abs_u_minus_v, variant=relative_csch)", test: "> 0.1"}
    - {name: "v is piecewise constant against varpi: fewer transmissions than periodic", paper: "Figure 5", measured: "mean(triggers, variant=relative_csch) < mean(triggers, variant=periodic)", test: "true"}
    - {name: "communication saving against periodic sending (H = 0.01 s)", paper: "saving claimed, no number", measured: "mean(saving_vs_periodic, variant=relative_csch)", test: "> 0.5"}
    - {name: "xi2 bounded", claim: by_construction, reason: "xi2 starts at 0 and barely moves (N(0) = 1 and h < 0 already give the right direction): a bound on a value that does not move", paper: "Figure 6", measured: "peak(ctrl.xi[1], variant=relative_csch)", test: "< 1"}
    - {name: "N(xi2) bounded", claim: by_construction, reason: "N(xi2) stays near N(0) = 1 as xi2 barely moves: a bound on a value that does not move", paper: "Figure 6", measured: "peak(ctrl.N[1], variant=relative_csch)", test: "< 10"}
    - {name: "x2 bounded", paper: "Figure 7", measured: "peak(plant.x[1], variant=relative_csch)", test: "< 5"}
    - {name: "theta-hat bounded", claim: by_construction, reason: "theta-hat barely moves over 20 s: a finite-horizon bound on a slowly moving value", paper: "Figure 8", measured: "peak(ctrl.theta[0], variant=relative_csch)", test: "< 10"}
    - {name: "no Zeno: minimum located inter-event time over the whole ensemble", paper: "bounded away from 0 (Figure 9)", measured: "min_gap(events, component=trig, variant=relative_csch)", test: "> 1e-4", unit: s, note: "1e-4 s = 10 x the event location tolerance"}
    - {name: "all runs finished", claim: info, paper: "-", measured: "count(runs, status=failed)", test: "< 1"}
  notes:
    - "PLACEHOLDER (ours): every controller and trigger gain, the horizon 20 s, the RBF layout, f1 = 0.1 x1 x2^2, f2 = x1 x2 - 0.5 x2, g1 = 0.1 x1 cos x2, g2 = 0.2 x1 x2, the dead-zone (1 - 0.3 sin v)(v - 0.5) / (0.8 - 0.2 cos v)(v + 0.5) with break points 0.5."
    - "RECONSTRUCTED (spec), each a named option: the compensation signals (ctrl.compensation), the quartic-Lyapunov adaptive law, the virtual controls with N(xi_i), the Nussbaum function (ctrl.nussbaum: exp_cos, the default, or sq_cos), the placement of N(xi_n) in varpi (ctrl.control_form), the tanh smoothing of sig^(4 beta - 3) (ctrl.smoothing), the trigger rule with csch (trig.mu0, trig.mu1, trig.shift, trig.z0)."
    - "control_form: the spec writes varpi = -(1+mu0)[alpha_n tanh(v_n^3 alpha_n / o) + iota tanh(v_n^3 iota / o)] with alpha_n = N(xi_n) abar_n. x tanh(v^3 x / o) has the sign of v whatever the sign of x, so that form drops the Nussbaum sign and cannot handle h_n < 0 (both examples have h_2 < 0). The default nussbaum_gain puts N(xi_n) outside: varpi = N(xi_n) (1+mu0)[abar_n tanh(v_n^3 abar_n / o) + iota tanh(v_n^3 iota / o)], dxi_n/dt = gamma_n v_n^3 times the bracket; spec_literal keeps the spec's text."
    - "With exp_cos, N(0) = 1 already has the sign that h_1, h_2 < 0 need, so xi_2 hardly moves and N(xi_2) stays close to 1: the Nussbaum mechanism is not exercised by these examples with this choice. The sq_cos variant of pipelines/et-nussbaum-example1-options.yaml (N(0) = 0) shows xi_2 and N(xi_2) adapting."
    - "The noise enters each state through its own Wiener process (diagonal diffusion of the shared plant runtime); the spec's g_i(x)^T d omega with one common omega is not distinguishable in these examples."
    - "The actuator memory (backlash, hysteresis) is committed once per communication step: v is held over a step, and both models are rate independent, so this is exact (tests/studies/et_nussbaum/test_actuators.py)."
    - "The actuator sweep (none, saturation, dead-zone, backlash, hysteresis) is pipelines/et-nussbaum-example1-actuators.yaml with fewer seeds."
