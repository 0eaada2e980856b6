# Paper 002, Example 1: each ambiguity option of the spec flipped one at a time, one named
# variant per reading (all else at the defaults of adp-fttc-example1.yaml). Shows how much each
# option moves the trigger count and the final critic weights. Ambiguity 6's third reading
# (chi_dot from the observer) needs an extra connection (obs.xhat -> ctrl.xhat) and is not here.
extends: shared/adp-fttc-base.yaml
name: adp-fttc-options
description: One-at-a-time variants over the spec-002 ambiguity options (Example 1, BEETS with compensation).
variants:
  defaults:
    description: "the spec's defaults: the oscillator d' = [2 d2, -2 d1], whole chi in the trigger, observer-error law, sign +1, total input held, nominal chi_dot"
  amb1_time_reading:
    description: "ambiguity 1: phi read as a function of time, [0.1 sin 2t, 0.1 cos 2t]"
    set:
      ref.family: time_harmonic
      ref.family_params: {amplitude: [0.1, 0.1], omega: 2.0, phase: [0.0, 1.5707963267948966]}
      ctrl.reference: time_harmonic
      ctrl.reference_params: {amplitude: [0.1, 0.1], omega: 2.0, phase: [0.0, 1.5707963267948966]}
  amb3_trigger_on_eps:
    description: "ambiguity 3: BEETS on the tracking-error part eps only"
    set: {trig.select: [0, 1]}
  amb4_extended_estimate:
    description: "ambiguity 4: the conventional chi_hat = [x_hat - d; d] in the fault law"
    set: {obs.error_signal: extended_estimate}
  amb4_sign_minus:
    description: "ambiguity 4: the whole bracket of law (29) negated, the sign the proof's cancellation needs"
    set: {obs.sign: -1.0}
  amb4_no_mu_term:
    description: "ambiguity 4: fault law without the -2 R mu term"
    set: {obs.mu_term: false}
  amb5_hold_mu:
    description: "ambiguity 5: hold mu only, uf_hat applied every communication step"
    set: {comp.hold: mu}
  amb6_finite_difference:
    description: "ambiguity 6: chi_dot inside delta by finite difference"
    set: {ctrl.chi_dot: finite_difference}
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
    One run per option of the spec's ambiguity list (one variant each), all else at the defaults of
    adp-fttc-example1.yaml. W*_final is the mean of the weight over the last 1% of the horizon.
    Paper: 367 transmissions, W = [0.211, 0.108, 0.001, 0.008, 0.008, 0.004].
  figures:
    - {kind: signals, name: weights-by-option, title: "critic weights W1, W2 per option", signals: ["ctrl.W[0]", "ctrl.W[1]"]}
  tables:
    - {title: "Per option", stat: mean}
  scorecard:
    - {name: "largest trigger count over the options", paper: 367, measured: "max(transmissions)", test: info}
    - {name: "smallest trigger count over the options", paper: 367, measured: "min(transmissions)", test: info}
    - {name: "transmissions in 70 s, spec defaults", paper: 367, measured: "mean(transmissions, variant=defaults)", test: "within 10%"}
    - {name: "transmissions in 70 s, time reading of phi (ambiguity 1)", paper: 367, measured: "mean(transmissions, variant=amb1_time_reading)", test: "within 10%"}
    - {name: "final critic weights, spec defaults", paper: [0.211, 0.108, 0.001, 0.008, 0.008, 0.004], measured: "final(ctrl.W, variant=defaults)", test: "within 25%"}
    - {name: "final critic weights, time reading of phi (ambiguity 1)", paper: [0.211, 0.108, 0.001, 0.008, 0.008, 0.004], measured: "final(ctrl.W, variant=amb1_time_reading)", test: "within 25%"}
    - {name: "final critic weights, finite-difference chi_dot (ambiguity 6)", paper: [0.211, 0.108, 0.001, 0.008, 0.008, 0.004], measured: "final(ctrl.W, variant=amb6_finite_difference)", test: "within 25%"}
    - {name: "the conventional chi_hat law diverges (the spec's trial)", paper: "diverged in a trial", measured: "count(runs, status=failed, variant=amb4_extended_estimate)", test: "> 0"}
