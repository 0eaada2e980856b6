# Paper 001: predefined-time adaptive NN tracking with full-state constraints on a
# vehicle with an inverted pendulum; spec ../shared/papers/spec-001-predefined-time.md.
name: pt-nn-cart-pendulum
description: >
  CartPendulum (M = 10 kg, m = 1 kg, l = 1 m, g = 10 m/s²) tracking q_d = [sin t, π/2]
  from q(0) = [0.5, 1.0], q̇(0) = 0, under the predefined-time adaptive NN controller
  (k1..k8 = 5, η = 0.5) and two comparators.
system:
  components:
    plant:
      fmu: CartPendulum
      parameters: {M: 10.0, m: 1.0, l: 1.0, g: 10.0, model: 0, x0: 0.5, theta0: 1.0,
                   xdot0: 0.0, thetadot0: 0.0}
    ref:            # q_d = [sin t, π/2]
      block: sine
      parameters: {amplitude: [1.0, 0.0], offset: [0.0, 1.5707963267948966]}
    ref_d:          # q̇_d = [cos t, 0]
      block: sine
      parameters: {amplitude: [1.0, 0.0], phase: [1.5707963267948966, 0.0]}
    ref_dd:         # q̈_d = [-sin t, 0] (used by the computed-torque reference only)
      block: sine
      parameters: {amplitude: [-1.0, 0.0]}
    ctrl:
      block: controller.predefined_time_nn
      parameters:
        n: 2
        a: [1.5, 2.0]
        b: [2.5, 3.0]
        c: [30.0, 15.0]
        k1: 5.0
        k2: 5.0
        k3: 5.0
        k4: 5.0
        k5: 5.0
        k6: 5.0
        k7: 5.0
        k8: 5.0
        eta: 0.5
        switch: sign
        model: cart_pendulum
        model_parameters: {M: 10.0, m: 1.0, l: 1.0, g: 10.0, form: lagrangian}
  connections:
    - plant.q -> ctrl.q
    - plant.qd -> ctrl.qd
    - ref.y -> ctrl.r
    - ref_d.y -> ctrl.rd
    - ctrl.u -> plant.u
experiment:
  start: 0.0
  stop: 10.0
  step: 1e-3
  record_every: 10
variants:
  pt_nn:
    description: predefined-time adaptive NN with constraint mapping, as printed (sign switch)
  pt_nn_tanh:
    description: the same with sign(z) replaced by tanh(z / 0.01)
    set: {ctrl.switch: tanh, ctrl.epsilon: 0.01}
  pt_nn_literal:
    description: plant and controller model with the literal printed matrices (model 1)
    set: {plant.model: 1, ctrl.model_parameters: {M: 10.0, m: 1.0, l: 1.0, g: 10.0, form: literal}}
  pt_nn_wide:
    description: "diagnostic: bounds b = [10, 10], c = [300, 100] (ours) to see whether the placeholders cause the failure"
    set: {ctrl.b: [10.0, 10.0], ctrl.c: [300.0, 100.0]}
  pt_nn_on_reference:
    description: "started exactly on the reference: q(0) = q_d(0) = [0, π/2], q̇(0) = q̇_d(0) = [1, 0]"
    set: {plant.x0: 0.0, plant.theta0: 1.5707963267948966, plant.xdot0: 1.0, plant.thetadot0: 0.0}
  ft_nn:
    description: finite-time adaptive NN comparator (no mapping, sig^r only, u = x3)
    components:
      ctrl:
        block: controller.finite_time_nn
        parameters:
          n: 2
          model: cart_pendulum
          model_parameters: {M: 10.0, m: 1.0, l: 1.0, g: 10.0, form: lagrangian}
  ct_pd:
    description: computed-torque PD on the nominal model, Kp = 25, Kd = 10 (ours)
    components:
      ctrl:
        block: controller.computed_torque_pd
        parameters:
          n: 2
          Kp: [25.0, 25.0]
          Kd: [10.0, 10.0]
          model: cart_pendulum
          model_parameters: {M: 10.0, m: 1.0, l: 1.0, g: 10.0, form: lagrangian}
    add_connections: [ref_dd.y -> ctrl.rdd]
metrics:
  - {name: conv_time_x, kind: settling_time, signal: "plant.q[0]", reference: "ref.y[0]", options: {until_event: constraint_violated, band: 0.02, reference_scale: 1.0}}
  - {name: conv_time_theta, kind: settling_time, signal: "plant.q[1]", reference: "ref.y[1]", options: {until_event: constraint_violated, band: 0.02, reference_scale: 1.0}}
  - {name: rms_x, kind: rms, signal: "plant.q[0]", reference: "ref.y[0]", options: {until_event: constraint_violated}}
  - {name: rms_theta, kind: rms, signal: "plant.q[1]", reference: "ref.y[1]", options: {until_event: constraint_violated}}
  - {name: max_err_x, kind: max_abs, signal: "plant.q[0]", reference: "ref.y[0]", options: {until_event: constraint_violated}}
  - {name: max_err_theta, kind: max_abs, signal: "plant.q[1]", reference: "ref.y[1]", options: {until_event: constraint_violated}}
  - {name: sse_x, kind: steady_state_error, signal: "plant.q[0]", reference: "ref.y[0]", options: {until_event: constraint_violated, window: 0.1}}
  - {name: sse_theta, kind: steady_state_error, signal: "plant.q[1]", reference: "ref.y[1]", options: {until_event: constraint_violated, window: 0.1}}
  - {name: effort_x, kind: effort_energy, signal: "ctrl.u[0]", options: {until_event: constraint_violated}}
  - {name: effort_theta, kind: effort_energy, signal: "ctrl.u[1]", options: {until_event: constraint_violated}}
  - {name: umax_x, kind: effort_max, signal: "ctrl.u[0]", options: {until_event: constraint_violated}}
  - {name: umax_theta, kind: effort_max, signal: "ctrl.u[1]", options: {until_event: constraint_violated}}
  - {name: qmax_x, kind: max_abs, signal: "plant.q[0]"}
  - {name: qmax_theta, kind: max_abs, signal: "plant.q[1]"}
  - {name: qdmax_x, kind: max_abs, signal: "plant.qd[0]"}
  - {name: qdmax_theta, kind: max_abs, signal: "plant.qd[1]"}
  - {name: t_violation, kind: first_event, options: {kind: constraint_violated}}
  - {name: violations_q_x, kind: constraint_count, signal: "plant.q[0]", options: {bound: 1.5}}
  - {name: violations_q_theta, kind: constraint_count, signal: "plant.q[1]", options: {bound: 2.0}}
  - {name: violations_qd_x, kind: constraint_count, signal: "plant.qd[0]", options: {bound: 2.5}}
  - {name: violations_qd_theta, kind: constraint_count, signal: "plant.qd[1]", options: {bound: 3.0}}
report:
  title: "Paper 001: predefined-time adaptive NN tracking with full-state constraints (cart with inverted pendulum)"
  intro: >
    Reproduction of the simulation of paper 001 (spec ../shared/papers/spec-001-predefined-time.md).
    TEXT: plant M = 10 kg, m = 1 kg, l = 1 m, g = 10 m/s², reference q_d = [sin t, π/2], gains k1..k8 = 5,
    η = 0.5, no disturbance. RECONSTRUCTED (options): plant and controller model 'lagrangian'
    (M12 = −m l sin θ, C12 = −m l θ̇ cos θ; variant pt_nn_literal uses the printed matrices); the printed
    extra k3 z1 term in α1 dropped; one θ̂ per coordinate (ctrl.adaptation); RBF centres on the diagonal
    (5 nodes at (c, …, c), c ∈ {−2, −1, 0, 1, 2}, ctrl.rbf_layout); the comparator [47] replaced by the same
    backstepping without mapping and with sig^r only (ft_nn) and by a computed-torque PD (ct_pd).
    PLACEHOLDER (ours, the paper gives none): a = [1.5, 2.0], b = [2.5, 3.0], c = [30, 15], σ1..σ4 = 1,
    γ1..γ4 = 5 (used only in T_d), θ̂(0) = 0, x3(0) = 0, q(0) = [0.5, 1.0], q̇(0) = 0, RBF width 2, horizon 10 s,
    communication step 1 ms (plant RK4 1 ms, controller states RK4 over H with held inputs), convergence
    band |e| < 0.02 (m or rad), steady-state error = mean error over the last 10 % (1 s), Kp = 25, Kd = 10 of ct_pd.
  figures:
    - {kind: response, name: fig03-x-output, title: "Fig. 3: x and its reference", signals: ["plant.q[0]"], reference: ["ref.y[0]"], variants: [pt_nn, ft_nn, ct_pd]}
    - {kind: signals, name: fig04-x-errors, title: "Fig. 4: errors z1, z2, z3 (x)", signals: ["ctrl.z1[0]", "ctrl.z2[0]", "ctrl.z3[0]"], variants: [pt_nn, ft_nn]}
    - {kind: signals, name: fig05-x-states, title: "Fig. 5: states ξ1 = x, ξ2 = ẋ", signals: ["plant.q[0]", "plant.qd[0]"], variants: [pt_nn, ft_nn, ct_pd]}
    - {kind: input, name: fig06-x-input, title: "Fig. 6: control F", signals: ["ctrl.u[0]"], variants: [pt_nn, ft_nn, ct_pd]}
    - {kind: response, name: fig07-theta-output, title: "Fig. 7: θ and its reference", signals: ["plant.q[1]"], reference: ["ref.y[1]"], variants: [pt_nn, ft_nn, ct_pd]}
    - {kind: signals, name: fig08-theta-errors, title: "Fig. 8: errors z1, z2, z3 (θ)", signals: ["ctrl.z1[1]", "ctrl.z2[1]", "ctrl.z3[1]"], variants: [pt_nn, ft_nn]}
    - {kind: signals, name: fig09-theta-states, title: "Fig. 9: states ξ1 = θ, ξ2 = θ̇", signals: ["plant.q[1]", "plant.qd[1]"], variants: [pt_nn, ft_nn, ct_pd]}
    - {kind: input, name: fig10-theta-input, title: "Fig. 10: control τ", signals: ["ctrl.u[1]"], variants: [pt_nn, ft_nn, ct_pd]}
    - {kind: signals, name: mechanisms, title: "Why the printed design fails (cosim): input gain ∂u/∂x3 = c·sech²(x3) of ż3 and the z2 gain |∂α2/∂z2| of α̇2 (log scale)",
       signals: ["ctrl.input_gain[0]", "ctrl.input_gain[1]", "ctrl.z2_gain[0]", "ctrl.z2_gain[1]"], variants: [pt_nn, pt_nn_on_reference], log: true,
       caption: "Mechanism (1): the input gain collapses towards 0 as x3 winds up and u saturates. Mechanism (2): |∂α2/∂z2| = k3·r·|z2|^(r−1) + k4·s·|z2|^(s−1) + k5 grows without bound as z2 → 0 (r = 0.5), against the fixed damping k8 = 5 of the z3 loop. Read up to the first constraint violation (the run ends there)."}
  tables:
    - title: "Table 1 (produced by cosim): convergence time (|e| < 0.02 for good, s; nan = never), RMS / max / steady-state error, control effort ∫u² dt and max |u|, per coordinate"
      metrics: [conv_time_x, conv_time_theta, rms_x, rms_theta, max_err_x, max_err_theta, sse_x, sse_theta, effort_x, effort_theta, umax_x, umax_theta]
      by: [variant]
      stat: mean
    - title: "Constraint check from the signals: max |q_i|, |q̇_i| (bounds a = [1.5, 2.0], b = [2.5, 3.0]; pt_nn_wide uses b = [10, 10], c = [300, 100]) and samples past the spec's bounds"
      metrics: [qmax_x, qmax_theta, qdmax_x, qdmax_theta, umax_x, umax_theta, violations_q_x, violations_q_theta, violations_qd_x, violations_qd_theta]
      by: [variant]
      stat: mean
  scorecard:
    - {name: "T_d as the paper reports it, 3π/(2 k_r), from the gains", claim: by_construction, reason: "the paper's own arithmetic on the gains, recomputed; no simulation enters it", paper: 0.5604, measured: "final(ctrl.Td[1], variant=pt_nn)", test: "within 0.1%", unit: s}
    - {name: "T_d from the theorem's formula 3π/(2 η min(k_r, k_s)), from the gains", claim: by_construction, reason: "arithmetic on the gains (the theorem's formula against the paper's number); no simulation enters it", paper: 0.5604, measured: "final(ctrl.Td[0], variant=pt_nn)", test: "within 1%", unit: s, note: "1.185 s: the paper dropped η and the min"}
    - {name: "x error within 0.02 after T_d = 0.5604 s", paper: 0.5604, measured: "mean(conv_time_x, variant=pt_nn)", test: "<= paper", nan_fails: true, unit: s, note: "nan: never converges (counts as failing)"}
    - {name: "θ error within 0.02 after T_d = 0.5604 s", paper: 0.5604, measured: "mean(conv_time_theta, variant=pt_nn)", test: "<= paper", nan_fails: true, unit: s}
    - {name: "x error within 0.02 after the formula's T_d = 1.185 s", paper: 1.185, measured: "mean(conv_time_x, variant=pt_nn)", test: "<= paper", nan_fails: true, unit: s}
    - {name: "max |x| / a1 < 1", paper: 1.0, measured: "max(qmax_x, variant=pt_nn) / 1.5", test: "< 1"}
    - {name: "max |θ| / a2 < 1", paper: 1.0, measured: "max(qmax_theta, variant=pt_nn) / 2.0", test: "< 1"}
    - {name: "max |ẋ| / b1 < 1", paper: 1.0, measured: "max(qdmax_x, variant=pt_nn) / 2.5", test: "< 1"}
    - {name: "max |θ̇| / b2 < 1", paper: 1.0, measured: "max(qdmax_theta, variant=pt_nn) / 3.0", test: "< 1"}
    - {name: "max |F| / c1 < 1", claim: by_construction, reason: "u = c1·tanh(x3) cannot exceed c1 whatever the controller does", paper: 1.0, measured: "max(umax_x, variant=pt_nn) / 30.0", test: "<= 1", note: "u = c tanh(x3) rounds to c once |x3| > 19"}
    - {name: "max |τ| / c2 < 1", claim: by_construction, reason: "u = c2·tanh(x3) cannot exceed c2 whatever the controller does", paper: 1.0, measured: "max(umax_theta, variant=pt_nn) / 15.0", test: "<= 1"}
    - {name: "faster convergence than the finite-time NN comparator (x)", paper: "faster", measured: "mean(conv_time_x, variant=pt_nn) < mean(conv_time_x, variant=ft_nn)", test: "true"}
    - {name: "higher accuracy than the comparator (RMS x)", paper: "higher", measured: "mean(rms_x, variant=pt_nn) < mean(rms_x, variant=ft_nn)", test: "true"}
    - {name: "higher accuracy than the comparator (RMS θ)", paper: "higher", measured: "mean(rms_theta, variant=pt_nn) < mean(rms_theta, variant=ft_nn)", test: "true"}
    - {name: "bounded control smaller than the comparator's (max |F|)", claim: by_construction, reason: "the PT-NN input is c·tanh(·), bounded by c, the comparator's is not saturated", paper: "bounded", measured: "mean(umax_x, variant=pt_nn) < mean(umax_x, variant=ft_nn)", test: "true"}
    - {name: "smooth switch (tanh) changes the outcome (RMS x, tanh vs sign)", measured: "mean(rms_x, variant=pt_nn_tanh)", test: info}
    - {name: "literal printed matrices (RMS x)", measured: "mean(rms_x, variant=pt_nn_literal)", test: info}
    - {name: "wide bounds b, c (RMS x)", measured: "mean(rms_x, variant=pt_nn_wide)", test: info}
    - {name: "computed-torque PD reference: x error within 0.02 after", measured: "mean(conv_time_x, variant=ct_pd)", test: info, unit: s}
    - {name: "first constraint violation (constraint_violated events per run, PT-NN)", measured: "count(events, kind=constraint_violated, variant=pt_nn)", test: info, note: "the block emits the event once, at the first sample with |q_i| >= a_i or |q̇_i| >= b_i (value: which state); after it the mapped states are clipped and every value is meaningless"}
    - {name: "started on the reference: no constraint violation (time of the first one, PT-NN)", paper: "q stays in the constraint set", measured: "count(events, kind=constraint_violated, variant=pt_nn_on_reference)", test: "< 1"}
    - {name: "started on the reference: time of the first constraint violation", measured: "mean(t_violation, variant=pt_nn_on_reference)", test: info, unit: s,
        note: "nan = no violation; the event's value says which state left its bound"}
    - {name: "first constraint violation time (PT-NN, from q(0) = [0.5, 1.0])", measured: "mean(t_violation, variant=pt_nn)", test: info, unit: s}
    - {name: "independence of the initial condition: see pt-nn-cart-pendulum-ic-sweep", measured: "count(runs)", test: info}
  notes:
    - "Scoring: every tracking, peak and effort metric is read up to the first constraint_violated event (metric option until_event); a convergence time whose window the violation cuts is nan (it cannot be seen to stay converged), so it fails its claim."
    - "Why the printed design cannot work, three mechanisms. (1) α2 contains +x3, so z3 = x3 − α2 and ż3 = ẋ3 − α̇2 see the input through u = c·tanh(x3): the input gain of ż3 is g·c·sech²(x3), which vanishes once u saturates (|x3| large), and nothing unwinds x3 (no anti-wind-up). (2) α̇2 contains (k5 + k3·r·|z2|^(r−1))·D·z3 with r < 1: a positive feedback on z3 whose gain grows without bound as z2 → 0, i.e. precisely as the loop converges. (3) α̇2 contains v itself (the control the NN output enters), so 'the NN approximates α̇2' is circular: the term the network must learn depends on the network's own output."
    - "Figure 'mechanisms' plots mechanisms (1) and (2) as signals of the controller (ports input_gain and z2_gain, one per coordinate)."
    - "Started exactly on the reference (pt_nn_on_reference) the loop still leaves the constraint set: see the scorecard row for the time cosim measures (the event's value names the state)."
    - "Does not reproduce with the spec's placeholders: the first virtual law asks for |θ̇| ≈ 8 rad/s (> b2 = 3) and |ẋ| ≈ 4.4 m/s (> b1 = 2.5) from q(0) = [0.5, 1.0]; the second asks for |F| ≈ 1500 N (c1 = 30); the input saturates, x3 = v integrates on (wind-up), and q̇, then q leave their bounds. The mapping is in the controller only, so nothing stops the plant."
    - "Structural reason (also with wide bounds, pt_nn_wide, and in a monolithic solve of the same loop): α̇2, which the paper lets an RBF network with bounded regressor (||Ψ3|| ≤ √5) absorb, contains (k3 + k5 + …) ż2 ∋ (k3 + k5) z3, a term that grows with z3; with all k_i = 5 it outweighs −k8 z3, and ||Ψ3|| → 0 when x3 leaves the centres' range."
    - "ft_nn (no mapping, u = x3) diverges too; ct_pd (exact nominal model) tracks, but it ignores the constraints."
    - "T_d values come from the block (predefined_time_bound in cosim/blocks/studies/pt_nn/predefined_time.py), recorded as ctrl.Td."
