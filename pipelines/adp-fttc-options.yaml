# Paper 002, Example 1: each ambiguity option of the spec flipped one at a time (zip sweep;
# entry 0 is the default; entries 1-7: ambiguity 1 oscillator, 3 trigger on eps, 4 extended estimate,
# 4 sign -1, 4 no mu term, 5 hold both, 6 finite difference). Shows how much each option moves the trigger count
# and the final critic weights. ctrl.chi_dot = observer needs an extra connection
# (obs.xhat -> ctrl.xhat) and is not in this sweep.
extends: shared/adp-fttc-base.yaml
name: adp-fttc-options
description: One-at-a-time sweep over the spec-002 ambiguity options (Example 1, BEETS with compensation).
sweep:
  zip:
    ref.family: [time_harmonic, linear, time_harmonic, time_harmonic, time_harmonic, time_harmonic, time_harmonic, time_harmonic]
    ref.family_params: [&th {amplitude: [0.1, 0.1], omega: 2.0, phase: [0.0, 1.5707963267948966]}, &osc {S: [[0.0, 2.0], [-2.0, 0.0]]}, *th, *th, *th, *th, *th, *th]
    ctrl.reference: [time_harmonic, linear, time_harmonic, time_harmonic, time_harmonic, time_harmonic, time_harmonic, time_harmonic]
    ctrl.reference_params: [*th, *osc, *th, *th, *th, *th, *th, *th]
    trig.select: [null, null, [0, 1], null, null, null, null, null]
    obs.error_signal: [observer_error, observer_error, observer_error, extended_estimate, observer_error, observer_error, observer_error, observer_error]
    obs.sign: [1.0, 1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0]
    obs.mu_term: [true, true, true, true, true, false, true, true]
    comp.hold: [mu, mu, mu, mu, mu, mu, both, mu]
    ctrl.chi_dot: [nominal, nominal, nominal, nominal, nominal, nominal, nominal, finite_difference]
metrics:
  - {name: transmissions, kind: trigger_count, options: {component: trig}}
  - {name: tracking_rms_e1, kind: rms, signal: "eps.y[0]"}
  - {name: fault_est_rms_after_onset, kind: rms, signal: "uf_err.y[0]", options: {t_from: 5.0}}
  - {name: W1_final, kind: steady_state_error, signal: "ctrl.W[0]", options: {window: 0.01}}
  - {name: W2_final, kind: steady_state_error, signal: "ctrl.W[1]", options: {window: 0.01}}
  - {name: W5_final, kind: steady_state_error, signal: "ctrl.W[4]", options: {window: 0.01}}
  - {name: input_max, kind: effort_max, signal: "comp.u[0]"}
report:
  title: "Paper 002: how each ambiguity option moves the trigger count and the weights (Example 1)"
  intro: >
    One run per option of the spec's ambiguity list, all else at the defaults of
    adp-fttc-example1.yaml. W*_final is the mean of the weight over the last 1% of the horizon.
    Paper: 367 transmissions, W = [0.211, 0.108, 0.001, 0.008, 0.008, 0.004].
  figures:
    - {kind: signals, name: weights-by-option, title: "critic weights W1, W2 per option", signals: ["ctrl.W[0]", "ctrl.W[1]"]}
  tables:
    - {title: "Per option", by: [ref.family, trig.select, obs.error_signal, obs.sign, obs.mu_term, comp.hold, ctrl.chi_dot], stat: mean}
  scorecard:
    - {name: "largest trigger count over the options", paper: 367, measured: "max(transmissions)", test: info}
    - {name: "smallest trigger count over the options", paper: 367, measured: "min(transmissions)", test: info}
