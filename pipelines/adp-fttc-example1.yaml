# Paper 002, Example 1: ADP fault-tolerant tracking of an affine nonlinear plant with
# the BEETS event trigger and an NN fault observer. The system is in
# shared/adp-fttc-base.yaml; every ambiguity of the spec is a named parameter there.
extends: shared/adp-fttc-base.yaml
name: adp-fttc-example1
description: >
  Example 1 of paper 002: x' = f(x) + g (u - u_f), critic NN with 6 polynomial neurons,
  BEETS transmission sampled at T = 0.01 s, NN fault observer, fault 8 cos(t/(2 pi)) after 5 s, 70 s.
variants:
  beets:
    description: the paper's scheme, BEETS transmission with fault compensation
  beets_no_compensation:
    description: BEETS, the fault estimate is not added (u = mu)
    set: {comp.compensate: false}
  time_reading:
    description: "ambiguity 1, named alternative: phi read as a function of time (T = t), BEETS with compensation"
    set:
      ref.family: time_harmonic
      ref.family_params: {amplitude: [0.1, 0.1], omega: 2.0, phase: [0.0, 1.5707963267948966]}
      ctrl.reference: time_harmonic
      ctrl.reference_params: {amplitude: [0.1, 0.1], omega: 2.0, phase: [0.0, 1.5707963267948966]}
  periodic:
    description: time-triggered transmission every T, with compensation
    components:
      trig:
        block: trigger.periodic
        parameters: {period: 0.01, size: 4}
    set:
      experiment.record: [plant.x, ref.d, eps.y, obs.xhat, obs.uf_hat, obs_err.y, uf_err.y, fault.y,
                          ctrl.mu, ctrl.W, ctrl.g_h, comp.u]
  lqr:
    description: discounted LQR on the linearisation at the origin (python-control), BEETS, compensation
    components:
      ctrl:
        block: controller.discounted_lqr
        parameters: {model: affine2, Q: [270.0, 40.0], R: 0.01, discount: 0.4}
    remove_connections: ["eps.y -> ctrl.chi[0:2]", "ref.d -> ctrl.chi[2:4]"]
    set:
      experiment.record: [plant.x, ref.d, eps.y, obs.xhat, obs.uf_hat, obs_err.y, uf_err.y, fault.y,
                          ctrl.mu, comp.u, trig.lhs, trig.rhs]
metrics:
  - {name: transmissions, kind: trigger_count, options: {component: trig}}
  - {name: iet_min, kind: iet_min, options: {component: trig}}
  - {name: iet_mean, kind: iet_mean, options: {component: trig}}
  - {name: tracking_rms_e1, kind: rms, signal: "eps.y[0]"}
  - {name: tracking_rms_e2, kind: rms, signal: "eps.y[1]"}
  - {name: tracking_rms_e1_first_20s, kind: rms, signal: "eps.y[0]", options: {t_to: 20.0}}
  - {name: obs_err_peak_e1_after_30s, kind: max_abs, signal: "obs_err.y[0]", options: {t_from: 30.0}}
  - {name: obs_err_peak_e2_after_30s, kind: max_abs, signal: "obs_err.y[1]", options: {t_from: 30.0}}
  - {name: fault_est_rms_after_onset, kind: rms, signal: "uf_err.y[0]", options: {t_from: 5.0}}
  - {name: fault_est_rms_after_30s, kind: rms, signal: "uf_err.y[0]", options: {t_from: 30.0}}
  - {name: obs_err_settle_e1, kind: settling_time, signal: "obs_err.y[0]", options: {band: 1.0, reference_scale: 0.01}}
  - {name: obs_err_settle_e2, kind: settling_time, signal: "obs_err.y[1]", options: {band: 1.0, reference_scale: 0.01}}
  - {name: input_max, kind: effort_max, signal: "comp.u[0]"}
  - {name: input_energy, kind: effort_energy, signal: "comp.u[0]"}
report:
  title: "Paper 002, Example 1: ADP fault-tolerant tracking with BEETS and an NN fault observer"
  intro: >
    Reproduction of Example 1 of paper 002 (spec ../shared/papers/spec-002-adp-fttc.md). Defaults of
    the spec's ambiguities: (1) phi(d) is the autonomous oscillator d' = [2 d2, -2 d1] (revised default; the
    time reading "sin(2T)" with T = t is the named variant time_reading, shown beside it); (2) 6 critic weights; (3) the BEETS
    condition on the whole chi (trig.select null); (4) RECONSTRUCTED law uf_hat' = Theta (g'(xhat - x) - 2 R mu)
    with the printed sign (obs.error_signal observer_error, obs.sign +1); (5) the total input mu + uf_hat held
    between events as the text says (comp.hold both; "hold mu only" is the band run beets~hold_mu, shown beside it); (6) chi' in
    delta from the nominal model (ctrl.chi_dot nominal).
    Discretisation (ours): communication step H = 1 ms, plant RK4 with dt = 1 ms inside the FMU, observer and
    reference RK4 over H with held inputs; trigger and critic act every T = 0.01 s. PLACEHOLDER thresholds (ours):
    "observation error small" means |x_i - xhat_i| < 0.01; the fault-estimate and tracking RMS have no paper value.
  figures:
    - {kind: signals, name: weights, title: "Fig. 2: critic weights W", signals: [ctrl.W], variants: [beets]}
    - {kind: response, name: state-estimate, title: "Fig. 3: state x and estimate xhat", signals: ["plant.x[0]", "plant.x[1]"], reference: ["obs.xhat[0]", "obs.xhat[1]"], variants: [beets]}
    - {kind: response, name: tracking, title: "Fig. 4: tracking of d", signals: ["plant.x[0]", "plant.x[1]"], reference: ["ref.d[0]", "ref.d[1]"]}
    - {kind: signals, name: observation-error, title: "Fig. 5: observation error E = x - xhat", signals: ["obs_err.y[0]", "obs_err.y[1]"], variants: [beets]}
    - {kind: response, name: fault-estimate, title: "Fig. 6: fault estimate uf_hat vs u_f", signals: ["obs.uf_hat[0]"], reference: ["fault.y[0]"], variants: [beets]}
    - {kind: input, name: inputs, title: "Fig. 7: applied input with and without compensation", signals: ["comp.u[0]"], variants: [beets, beets_no_compensation]}
    - {kind: inter_event, name: trigger-instants, title: "Fig. 8a: BEETS triggering instants (inter-event times)", component: trig, variants: [beets]}
    - {kind: signals, name: trigger-sides, title: "Fig. 8b: the two sides of condition (9)", signals: ["trig.lhs[0]", "trig.rhs[0]"], variants: [beets], log: true}
    - {kind: transmissions, name: transmissions, title: "cumulative transmissions vs periodic T", period: 0.01, component: trig}
  tables:
    - {title: "Metrics per variant", by: [variant], stat: mean}
  scorecard:
    - name: "transmissions in 70 s (BEETS)"
      paper: 367
      measured: "mean(transmissions, variant=beets)"
      test: "within 10%"
      note: "count of transmit events of trig; band: x0 +- 1e-6, H = 0.5 / 2 ms, hold mu only"
      band: &band002
        x0+: {"plant.x0[1]": 0.320001}
        x0-: {"plant.x0[1]": 0.319999}
        H0.5ms: {experiment.step: 5e-4, plant.dt: 5e-4}
        H2ms: {experiment.step: 2e-3, plant.dt: 2e-3}
        hold_mu: {comp.hold: mu}
    - name: "final critic weights"
      paper: [0.211, 0.108, 0.001, 0.008, 0.008, 0.004]
      measured: "final(ctrl.W, variant=beets)"
      test: "abs <= 0.05"
      band: *band002
    - {name: "transmissions in 70 s, time reading of phi (ambiguity 1 alternative)", paper: 367, measured: "mean(transmissions, variant=time_reading)", test: info}
    - {name: "final critic weights, time reading of phi (ambiguity 1 alternative)", paper: [0.211, 0.108, 0.001, 0.008, 0.008, 0.004], measured: "final(ctrl.W, variant=time_reading)", test: info}
    - {name: "transmissions in 70 s, hold mu only (ambiguity 5 alternative)", paper: 367, measured: "mean(transmissions, variant='beets~hold_mu')", test: info, note: "the band run beets~hold_mu"}
    - {name: "final critic weights, hold mu only (ambiguity 5 alternative)", paper: [0.211, 0.108, 0.001, 0.008, 0.008, 0.004], measured: "final(ctrl.W, variant='beets~hold_mu')", test: info, note: "the band run beets~hold_mu"}
    - {name: "observation error stays below 0.01 after (x1)", paper: 30, measured: "mean(obs_err_settle_e1, variant=beets)", test: "abs <= 10", unit: s, note: "threshold 0.01 is ours"}
    - {name: "observation error stays below 0.01 after (x2)", paper: 30, measured: "mean(obs_err_settle_e2, variant=beets)", test: "abs <= 10", unit: s, note: "threshold 0.01 is ours"}
    - {name: "RMS of uf_hat - u_f after the onset (5 s)", paper: "close to u_f from 5 s", measured: "mean(fault_est_rms_after_onset, variant=beets)", test: "< 0.5", note: "0.5 (6% of the 8 amplitude) is our threshold"}
    - {name: "tracking RMS of e1 during the first 20 s (BEETS)", paper: "tracks d in the first 20 s", measured: "mean(tracking_rms_e1_first_20s, variant=beets)", test: "< 0.05", note: "0.05 = amplitude of d, our threshold"}
    - {name: "compensation improves tracking (RMS e1: with < without)", paper: "without: degraded", measured: "mean(tracking_rms_e1, variant=beets) < mean(tracking_rms_e1, variant=beets_no_compensation)", test: "true"}
    - {name: "compensation keeps the input smaller (max |u|: with < without)", paper: "with: bounded", measured: "mean(input_max, variant=beets) < mean(input_max, variant=beets_no_compensation)", test: "true"}
    - {name: "minimum inter-event time >= T (no Zeno)", claim: by_construction, reason: "BEETS is evaluated every T = 0.01 s, so transmissions are at least T apart whatever the controller does", paper: 0.01, measured: "mean(iet_min, variant=beets)", test: ">= 0.0099", unit: s}
    - {name: "transmissions, periodic every T", ours: 7001, measured: "mean(transmissions, variant=periodic)", test: info}
    - {name: "peak |E1| = |x1 - xhat1| after 30 s against the lag estimate", ours: 0.067, measured: "mean(obs_err_peak_e1_after_30s, variant=beets)", test: info, note: "ours = |g1| max|u_f'| / (Theta |g|^2) = 0.9 x 1.273 / (17.52 x 0.97): the observer lags a moving fault"}
    - {name: "peak |E2| = |x2 - xhat2| after 30 s against the lag estimate", ours: 0.030, measured: "mean(obs_err_peak_e2_after_30s, variant=beets)", test: info, note: "ours = |g2| max|u_f'| / (Theta |g|^2) = 0.4 x 1.273 / (17.52 x 0.97)"}
    - {name: "transmissions, discounted LQR with BEETS", measured: "mean(transmissions, variant=lqr)", test: info}
    - {name: "tracking RMS e1, discounted LQR", measured: "mean(tracking_rms_e1, variant=lqr)", test: info}
  notes:
    - "Why the observation error never stays below 0.01: with the printed Theta = 17.52 and A = 1.66 the fault law (29) acts on uf_hat as a first-order filter with time constant tau = A / (Theta |g|^2) = 1.66 / (17.52 x 0.97) = 0.098 s, so uf_hat lags u_f by about tau u_f' (up to 0.12 for u_f' up to 8 / (2 pi) = 1.27), and the observation error E = x - xhat settles near g (uf_hat - u_f) / A, i.e. |E_i| about |g_i| |u_f'| / (Theta |g|^2) = 0.067 (x1) and 0.030 (x2) at the fault's fastest, both above 0.01. No reading of the ambiguities removes this lag; the rows 'peak |E_i| after 30 s' show the measured value beside the estimate."
    - "The example violates its own theorem's conditions: Q_bar = diag(270, 40, 0, 0) has lambda_min(Q_bar) = 0, and R = 0.01 is smaller than |g| = 0.985, while the theorem assumes a positive definite Q_bar and R large enough against |g|. The paper's convergence guarantees therefore do not cover its own example."
    - "Robustness bands (the band column): the transmission count and the final weights are measured again with x1(0) +- 1e-6, H = 0.5 ms and 2 ms (the plant's internal step with it), and the other hold choice (mu only); each perturbation is an ordinary run of the variant beets~<perturbation>. The claim holds only over the whole band (for the weights: if the paper's vector lies within the band widened by the tolerance)."
    - "Counts come from the events table (transmit events of component trig), never from a constant."
    - "The discounted LQR value eps' P eps has a cross term eps1 eps2 that the paper's basis lacks, so the paper's weights are where the gradient descent settles, not the HJB solution."
    - "pipelines/adp-fttc-options.yaml flips each ambiguity option one at a time and reports the trigger count and the final weights."
