# Paper 000, Example 2: the |z1| <= 0.1 miss against the PLACEHOLDER gain k1.
name: et-nussbaum-example2-k1-sweep
extends: shared/et-nussbaum-example2-system.yaml
description: >
  The late peak of |z1| (after 5 s, and after 10 s as the claim of the main pipeline reads it) is a deterministic periodic lag of the DSC loop behind
  y_d = sin t, set by the PLACEHOLDER outer gain k1 (ctrl.k[0]); the noise moves it by less
  than 1e-3. This pipeline sweeps k1 with every other placeholder as in
  et-nussbaum-example2.yaml (the default k1 = 4.0 is not changed), 3 noise seeds per point.
variants:
  spec_default:
    description: "the paper's trigger rule, every other gain the PLACEHOLDER of the shared system"
sweep:
  grid:
    ctrl.k.0: [2.0, 4.0, 6.0, 8.0]   # k1 = 16 diverges at t = 0.02 s (exp(xi^2) of N overflows), so it is not swept
seeds: 3
metrics:
  - {name: max_abs_z1_late, kind: max_abs, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 5.0}}
  - {name: max_abs_z1_after_10s, kind: max_abs, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 10.0}}
  - {name: rms_z1, kind: rms, signal: "ctrl.z[0]", reference: 0.0, options: {t_from: 5.0}}
  - {name: triggers, kind: trigger_count, options: {component: trig}}
  - {name: max_abs_xi2, kind: max_abs, signal: "ctrl.xi[1]"}
report:
  title: "Paper 000, Example 2: the |z1| <= 0.1 miss against the PLACEHOLDER gain k1"
  intro: >
    The paper's design parameters were lost in extraction, so every gain is OURS (PLACEHOLDER, see
    pipelines/shared/et-nussbaum-example2-system.yaml). The late peak of |z1| is the periodic lag of the
    loop behind y_d = sin t: it is nearly the same for every seed and every trigger rule, periodic
    included, so it is set by the gains and not by the noise or the event-triggering. Here only the
    outer gain k1 = ctrl.k[0] is swept (default 4.0, kept as the shipped default), 3 noise seeds per value.
  tables:
    - {title: "Worst seed per k1", by: [variant, ctrl.k.0], stat: max,
        metrics: [max_abs_z1_after_10s, max_abs_z1_late, rms_z1, triggers, max_abs_xi2]}
    - {title: "Mean ± std over the seeds per k1", by: [variant, ctrl.k.0], stat: mean_std,
        metrics: [max_abs_z1_after_10s, max_abs_z1_late, rms_z1, triggers]}
  scorecard:
    - {name: "|z1| <= 0.1 for good from t = 10 s (worst seed) holds for k1 >= (measured) with the other placeholders",
        paper: "residual set of z1 (radius lost; 0.1 is ours)", ours: 4.0,
        measured: "least_passing(max_abs_z1_after_10s, key=\"ctrl.k.0\", at_most=0.1)", test: "<= 8",
        note: "smallest swept k1 from which on every larger swept k1 passes too; 'ours' is the shipped placeholder k1; nan = no swept k1 passes"}
    - {name: "the same with the stricter window t >= 5 s: holds for k1 >=", measured: "least_passing(max_abs_z1_late, key=\"ctrl.k.0\", at_most=0.1)", test: info}
    - {name: "runs", measured: "count(runs)", test: info}
  notes:
    - "Development runs (3 seeds, 20 s): worst late max |z1| (t >= 5 s) 0.157 at k1 = 2, 0.108 at the default k1 = 4, 0.069 at k1 = 8, the spread over seeds below 1e-3; k1 = 16 diverges at t = 0.02 s (the Nussbaum argument's exp(xi^2) overflows), so the sweep stops at 8."
