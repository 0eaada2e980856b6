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
  - {name: conv_time_x, kind: settling_time, signal: "plant.q[0]", reference: "ref.y[0]", options: {band: 0.02, reference_scale: 1.0}}
  - {name: conv_time_theta, kind: settling_time, signal: "plant.q[1]", reference: "ref.y[1]", options: {band: 0.02, reference_scale: 1.0}}
  - {name: rms_x, kind: rms, signal: "plant.q[0]", reference: "ref.y[0]"}
  - {name: rms_theta, kind: rms, signal: "plant.q[1]", reference: "ref.y[1]"}
  - {name: max_err_x, kind: max_abs, signal: "plant.q[0]", reference: "ref.y[0]"}
  - {name: max_err_theta, kind: max_abs, signal: "plant.q[1]", reference: "ref.y[1]"}
  - {name: sse_x, kind: steady_state_error, signal: "plant.q[0]", reference: "ref.y[0]", options: {window: 0.1}}
  - {name: sse_theta, kind: steady_state_error, signal: "plant.q[1]", reference: "ref.y[1]", options: {window: 0.1}}
  - {name: effort_x, kind: effort_energy, signal: "ctrl.u[0]"}
  - {name: effort_theta, kind: effort_energy, signal: "ctrl.u[1]"}
  - {name: umax_x, kind: effort_max, signal: "ctrl.u[0]"}
  - {name: umax_theta, kind: effort_max, signal: "ctrl.u[1]"}
  - {name: qmax_x, kind: max_abs, signal: "plant.q[0]"}
  - {name: qmax_theta, kind: max_abs, signal: "plant.q[1]"}
  - {name: qdmax_x, kind: max_abs, signal: "plant.qd[0]"}
  - {name: qdmax_theta, kind: max_abs, signal: "plant.qd[1]"}
  - {name: violations_q_x, kind: constraint_count, signal: "plant.q[0]", options: {bound: 1.5}}
  - {name: violations_q_theta, kind: constraint_count, signal: "plant.q[1]", options: {bound: 2.0}}
  - {name: violations_qd_x, kind: constraint_count, signal: "plant.qd[0]", options: {bound: 2.5}}
  - {name: violations_qd_theta, kind: constraint_count, signal: "plant.qd[1]", options: {bound: 3.0}}
