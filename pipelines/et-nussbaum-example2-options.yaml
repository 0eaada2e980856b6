# Paper 000, Example 2: the RECONSTRUCTED items of the spec flipped one at a time.
name: et-nussbaum-example2-options
extends: shared/et-nussbaum-example2-system.yaml
description: >
  Every RECONSTRUCTED item of spec-000 is a named option; this pipeline flips them one at a
  time on the Example 2 loop (trigger relative_csch), 20 noise seeds per variant (fewer than the
  100 of et-nussbaum-example2.yaml to stay in the run-time budget, about 1.0 min wall with 2 workers at load average 2-3 on 2 cores).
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
  h1_literal:
    description: "h1 = -2 + 0.5 sin(5) read literally as a constant (h1_freq = 0, h1_phase = 5)"
    set: {plant.h1_freq: 0.0, plant.h1_phase: 5.0}
  z1_initial:
    description: "nonzero initial tracking error: x1(0) = 0.5 (z1(0) = 0.5, y_d(0) = 0); x1(0) = 1 diverges, see the notes"
    set: {plant.x1_0: 0.5}
  h2_positive:
    description: "control direction of the other sign: h2 = +2 + 0.1 sin 3t, so N(xi2) must change sign; gamma = 1 lets xi2 move"
    set: {plant.h2_off: 2.0, ctrl.gamma: [1.0]}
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
  title: "Paper 000, Example 2: the reconstructed options of the spec"
  intro: >
    Each row flips one RECONSTRUCTED item of ../shared/papers/spec-000-et-nussbaum.md on the
    Example 2 loop with the paper's trigger rule (20 noise seeds). Gains are OURS (PLACEHOLDER),
    the same as in et-nussbaum-example2.yaml. The spec's literal control law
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
    - {name: "h2 > 0: the Nussbaum argument xi2 moves past the first sign change of N (|xi2| > 1)", paper: "N(xi) finds the unknown control direction",
        measured: "min(max_abs_xi2, variant=h2_positive)", test: "> 1",
        note: "exp_cos: N(xi) < 0 needs |xi| > 1; N(0) = 1 is the wrong sign when h2 > 0"}
    - {name: "h2 > 0: tracking after the sign is found (RMS of z1 after 5 s)", paper: "N(xi) finds the unknown control direction",
        measured: "mean(rms_z1, variant=h2_positive)", test: "< 0.1"}
    - {name: "x1(0) = 0.5: tracking (RMS of z1 after 5 s)", paper: "bounded for any initial state (semi-global)", measured: "mean(rms_z1, variant=z1_initial)", test: "< 0.1"}
    - {name: "x1(0) = 0.5: largest |xi2| (does the initial error move the Nussbaum gain?)", measured: "max(max_abs_xi2, variant=z1_initial)", test: info}
  notes:
    - "Nussbaum gain variants. With h1, h2 < 0 and exp_cos (N(0) = 1) the default already has the right control direction, so xi2 barely moves. h2_positive flips the sign of h2 (+2 + 0.1 sin 3t) with gamma = 1: N(0) = 1 is then the wrong direction, z grows until xi2 passes |xi2| = 1 where exp(xi^2) cos(pi xi / 2) turns negative, and the loop then tracks (see the xi2-N2-per-option figure; in a development run, 1 seed and 10 s of Example 1, xi2 reached 1.74, |N(xi2)| 19 and the RMS of z1 after 5 s was 0.035, smaller than the default's 0.043 because |N| > 1 is a larger effective gain)."
    - "Nonzero initial error (z1_initial, x1(0) = 0.5): the direction is already right, so xi2 moves but N(xi2) does not change sign (development runs, 1 seed, 20 s: max |xi2| 0.09 in Example 1, 0.75 in Example 2, max |N(xi2)| = N(0) = 1 in both). x1(0) = 1 diverges in Example 1: the large initial v^3 drives xi2 at once beyond |xi| = 26 where exp(xi^2) overflows (the run fails at about 0.14 s, OverflowError in N; reproduce with --set plant.x1_0=1.0 on this variant), so the 'semi-global' claim does not survive this Nussbaum function with our PLACEHOLDER gains; sq_cos (polynomial) is the numerically safer choice. It is not shipped as a variant because it fails within 0.2 s."
    - "The |z1| <= 0.1 miss of et-nussbaum-example2.yaml is a deterministic periodic lag behind y_d = sin t set by the PLACEHOLDER k1, the same for every trigger rule: pipelines/et-nussbaum-example2-k1-sweep.yaml sweeps k1 and reports the k1 from which it holds (the shipped default is not tuned)."
