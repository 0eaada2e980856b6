# Paper 000, Example 1: the RECONSTRUCTED items of the spec flipped one at a time.
name: et-nussbaum-example1-options
extends: shared/et-nussbaum-example1-system.yaml
description: >
  Every RECONSTRUCTED item of spec-000 is a named option; this pipeline flips them one at a
  time on the Example 1 loop (trigger relative_csch), 20 noise seeds per variant (fewer than the
  100 of et-nussbaum-example1.yaml to stay in the run-time budget, about 1.1 min wall with 2 workers at load average 2-3 on 2 cores).
  ctrl.control_form = spec_literal (the spec's literal varpi) is not a variant here: it drops
  the Nussbaum sign and diverges within 0.2 s on both examples (h_2 < 0), see
  tests/studies/et_nussbaum/test_controller.py::test_spec_literal_control_form_diverges.
variants:
  spec_default:
    description: "exp_cos Nussbaum, N(xi_n) outside varpi, tanh smoothing, compensation on, z0 = 1"
  sq_cos:
    description: "Nussbaum N = xi^2 cos xi; N(0) = 0, so gamma = 1 (with gamma = 0.02 the loop does not start in 20 s)"
    set: {ctrl.nussbaum: sq_cos, ctrl.gamma: [1.0]}
  no_smoothing:
    description: "sig^(4 beta - 3)(v) itself instead of |v|^p tanh(v / eps_s)"
    set: {ctrl.smoothing: none}
  no_compensation:
    description: "compensation signals q_i off (plain dynamic surface control)"
    set: {ctrl.compensation: "off"}
  z0_small:
    description: "trigger normalisation z0 = 0.1 (the csch term reacts ten times more to the errors)"
    set: {trig.z0: 0.1}
seeds: 20
metrics:
  - {name: rms_z1, kind: rms, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 5.0}}
  - {name: max_abs_z1_late, kind: max_abs, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 5.0}}
  - {name: settling_z1_01, kind: settling_time, signal: "ctrl.z[0]", reference: 0.0, options: {band: 0.1, reference_scale: 1.0}}
  - {name: triggers, kind: trigger_count, options: {component: trig}}
  - {name: iet_min, kind: iet_min, options: {component: trig}}
  - {name: max_abs_xi2, kind: max_abs, signal: "ctrl.xi[1]"}
  - {name: max_abs_N2, kind: max_abs, signal: "ctrl.N[1]"}
  - {name: max_abs_q1, kind: max_abs, signal: "ctrl.q[0]"}
report:
  title: "Paper 000, Example 1: the reconstructed options of the spec"
  intro: >
    Each row flips one RECONSTRUCTED item of ../shared/papers/spec-000-et-nussbaum.md on the
    Example 1 loop with the paper's trigger rule (20 noise seeds). Gains are OURS (PLACEHOLDER),
    the same as in et-nussbaum-example1.yaml. The spec's literal control law
    (ctrl.control_form = spec_literal) is not run here: it loses the sign of N(xi_n) and diverges
    within 0.2 s on both examples (tests/studies/et_nussbaum/test_controller.py).
  figures:
    - {kind: ensemble, name: z1-per-option, signals: ["ctrl.z[0]"], spread: quantile,
        title: "Tracking error z1 per option", caption: "Ensemble mean with the 5-95 % band (failed runs are absent)."}
    - {kind: ensemble, name: xi2-N2-per-option, signals: ["ctrl.xi[1]", "ctrl.N[1]"], spread: minmax,
        title: "xi2 and N(xi2) per option", caption: "Mean and min-max over seeds."}
  tables:
    - {title: "Per option (mean ± std over the runs that finished)",
        metrics: [rms_z1, max_abs_z1_late, settling_z1_01, triggers, iet_min, max_abs_xi2, max_abs_N2, max_abs_q1]}
  scorecard:
    - {name: "every option finishes", claim: info, paper: "-", measured: "count(runs, status=failed)", test: "< 1"}
    - {name: "sq_cos also tracks (RMS of z1 after 5 s)", paper: "either Nussbaum function", measured: "mean(rms_z1, variant=sq_cos)", test: "< 0.1"}
    - {name: "difference of the RMS of z1 after 5 s, without minus with compensation signals (> 0: they help)", paper: "compensation improves DSC", measured: "mean(rms_z1, variant=no_compensation) - mean(rms_z1, variant=spec_default)", test: "info",
        note: "positive = compensation helps"}
