# Paper 002, Example 2: single-link robot arm under ADP fault-tolerant tracking with BEETS.
# The system is shared/adp-fttc-base.yaml with the plant, models, reference and fault replaced.
extends: shared/adp-fttc-base.yaml
name: adp-fttc-example2
description: >
  Example 2 of paper 002: robot arm x' = [x2; -0.2 x2 - 4.905 sin x1] + [0; 0.1](u - u_f), fault
  0.4 + 0.06 sin(1.2 t/(5 pi)) after 7 s, reference phi = [0.08 sin 3t, 0.08 cos 3t], 60 s.
system:
  components:
    plant:
      fmu: RobotArm
      parameters: {dt: 1e-3}
    fault:
      block: fault.profile
      parameters: {shape: sine, amplitude: [0.06], omega: 0.07639437268410976, offset: [0.4], t_on: 7.0, t_off: 60.0}
    ref:
      block: reference.ode
      parameters:               # ambiguity 1: the autonomous oscillator d' = [3 d2, -3 d1]
        family: linear
        family_params: {S: [[0.0, 3.0], [-3.0, 0.0]]}
        d0: [0.002, -0.001]
    ctrl:
      parameters:
        model: robot_arm
        reference_params: {S: [[0.0, 3.0], [-3.0, 0.0]]}
    obs:
      parameters: {model: robot_arm}
experiment: {stop: 60.0}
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
      ref.family_params: {amplitude: [0.08, 0.08], omega: 3.0, phase: [0.0, 1.5707963267948966]}
      ctrl.reference: time_harmonic
      ctrl.reference_params: {amplitude: [0.08, 0.08], omega: 3.0, phase: [0.0, 1.5707963267948966]}
  hold_mu:
    description: "ambiguity 5, named alternative: hold mu only, uf_hat applied every communication step"
    set: {comp.hold: mu}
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
        parameters: {model: robot_arm, Q: [270.0, 40.0], R: 0.01, discount: 0.4}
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
  - {name: fault_est_rms_after_onset, kind: rms, signal: "uf_err.y[0]", options: {t_from: 7.0}}
  - {name: fault_est_rms_after_30s, kind: rms, signal: "uf_err.y[0]", options: {t_from: 30.0}}
  - {name: obs_err_settle_e1, kind: settling_time, signal: "obs_err.y[0]", options: {band: 1.0, reference_scale: 0.01}}
  - {name: obs_err_settle_e2, kind: settling_time, signal: "obs_err.y[1]", options: {band: 1.0, reference_scale: 0.01}}
  - {name: input_max, kind: effort_max, signal: "comp.u[0]"}
  - {name: input_energy, kind: effort_energy, signal: "comp.u[0]"}
report:
  title: "Paper 002, Example 2: ADP fault-tolerant tracking with BEETS and an NN fault observer"
  intro: >
    Reproduction of Example 2 (single-link robot arm) of paper 002. PLACEHOLDER: the paper's Table I
    (Q, R, Omega, A, l_h, Upsilon, Theta, basis, W(0)) was lost, so Example 1's values are reused, and
    xhat(0) = [0.6, -0.6] is Example 1's too; all of these are ours, not the paper's. (spec ../shared/papers/spec-002-adp-fttc.md). Defaults of
    the spec's ambiguities: (1) phi(d) is the autonomous oscillator d' = [3 d2, -3 d1] (revised default; the
    time reading "sin(2T)" with T = t is the named variant time_reading, shown beside it); (2) 6 critic weights; (3) the BEETS
    condition on the whole chi (trig.select null); (4) RECONSTRUCTED law uf_hat' = Theta (g'(xhat - x) - 2 R mu)
    with the printed sign (obs.error_signal observer_error, obs.sign +1); (5) the total input mu + uf_hat held
    between events as the text says (comp.hold both; "hold mu only" is the named variant hold_mu); (6) chi' in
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
    - {name: "transmissions in 60 s (BEETS)", paper: 298, measured: "mean(transmissions, variant=beets)", test: "within 10%", note: "count of transmit events of trig"}
    - {name: "observation error stays below 0.01 after (x1)", paper: "in a short time", measured: "mean(obs_err_settle_e1, variant=beets)", test: "< 10", unit: s, note: "threshold 0.01 and 10 s are ours"}
    - {name: "observation error stays below 0.01 after (x2)", paper: "in a short time", measured: "mean(obs_err_settle_e2, variant=beets)", test: "< 10", unit: s, note: "threshold 0.01 and 10 s are ours"}
    - {name: "RMS of uf_hat - u_f after the onset (7 s)", paper: "close to u_f after the onset at 7 s", measured: "mean(fault_est_rms_after_onset, variant=beets)", test: "< 0.05", note: "0.05 (12% of the 0.4 fault) is our threshold"}
    - {name: "tracking RMS of e1 during the first 20 s (BEETS)", paper: "tracks d in the first 20 s", measured: "mean(tracking_rms_e1_first_20s, variant=beets)", test: "< 0.027", note: "0.027 = amplitude of d, our threshold"}
    - {name: "compensation improves tracking (RMS e1: with < without)", paper: "without: degraded", measured: "mean(tracking_rms_e1, variant=beets) < mean(tracking_rms_e1, variant=beets_no_compensation)", test: "true"}
    - {name: "compensation keeps the input smaller (max |u|: with < without)", paper: "with: bounded", measured: "mean(input_max, variant=beets) < mean(input_max, variant=beets_no_compensation)", test: "true"}
    - {name: "minimum inter-event time >= T (no Zeno)", claim: by_construction, reason: "BEETS is evaluated every T = 0.01 s, so transmissions are at least T apart whatever the controller does", paper: 0.01, measured: "mean(iet_min, variant=beets)", test: ">= 0.0099", unit: s}
    - {name: "transmissions, periodic every T", ours: 6001, measured: "mean(transmissions, variant=periodic)", test: info}
    - {name: "transmissions in 60 s, time reading of phi (ambiguity 1 alternative)", paper: 298, measured: "mean(transmissions, variant=time_reading)", test: info}
    - {name: "transmissions in 60 s, hold mu only (ambiguity 5 alternative)", paper: 298, measured: "mean(transmissions, variant=hold_mu)", test: info}
    - {name: "transmissions, discounted LQR with BEETS", measured: "mean(transmissions, variant=lqr)", test: info}
    - {name: "tracking RMS e1, discounted LQR", measured: "mean(tracking_rms_e1, variant=lqr)", test: info}
  notes:
    - "Why the observation error is slow here: with g = [0, 0.1] and Example 1's Theta = 17.52 and A = 1.66 (PLACEHOLDER), law (29) filters the fault with time constant A / (Theta |g|^2) = 1.66 / (17.52 x 0.01) = 9.5 s, so after the 0.4 step at 7 s uf_hat needs tens of seconds to reach u_f. The paper's own Table I values were lost."
    - "The example violates its theorem's conditions as Example 1 does: lambda_min(Q_bar) = 0 with Q_bar = diag(Q, 0)."
    - "Counts come from the events table (transmit events of component trig), never from a constant."
    - "The discounted LQR value eps' P eps has a cross term eps1 eps2 that the paper's basis lacks, so the paper's weights are where the gradient descent settles, not the HJB solution."
    - "pipelines/adp-fttc-options.yaml flips each ambiguity option one at a time and reports the trigger count and the final weights."
