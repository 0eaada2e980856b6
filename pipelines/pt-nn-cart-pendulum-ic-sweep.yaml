# Paper 001: does the tracking error converge within T_d whatever the initial condition?
# 30 random initial conditions inside the constraint set (ours: 90 % of a for positions,
# 50 % of b for velocities), horizon 5 s (T_d <= 1.185 s; 5 s leaves the error time to settle).
name: pt-nn-cart-pendulum-ic-sweep
description: >
  The predefined-time adaptive NN controller of paper 001 and the computed-torque PD
  reference from 30 random initial conditions with |x0| <= 1.35 m, |theta0| <= 1.8 rad,
  |xdot0| <= 1.25 m/s, |thetadot0| <= 1.5 rad/s.
extends: pt-nn-cart-pendulum.yaml
experiment:
  start: 0.0
  stop: 5.0
  step: 1e-3
  record_every: 10
variants:
  pt_nn:
    description: predefined-time adaptive NN with constraint mapping, as printed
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
sweep:
  random:
    samples: 30
    seed: 2026
    parameters:
      plant.x0: {uniform: [-1.35, 1.35]}
      plant.theta0: {uniform: [-1.8, 1.8]}
      plant.xdot0: {uniform: [-1.25, 1.25]}
      plant.thetadot0: {uniform: [-1.5, 1.5]}
metrics:
  - {name: conv_time_x, kind: settling_time, signal: "plant.q[0]", reference: "ref.y[0]", options: {band: 0.02, reference_scale: 1.0}}
  - {name: conv_time_theta, kind: settling_time, signal: "plant.q[1]", reference: "ref.y[1]", options: {band: 0.02, reference_scale: 1.0}}
  - {name: max_err_x_after_Td, kind: max_abs, signal: "plant.q[0]", reference: "ref.y[0]", options: {t_from: 1.185}}
  - {name: max_err_theta_after_Td, kind: max_abs, signal: "plant.q[1]", reference: "ref.y[1]", options: {t_from: 1.185}}
  - {name: qmax_x, kind: max_abs, signal: "plant.q[0]"}
  - {name: qmax_theta, kind: max_abs, signal: "plant.q[1]"}
  - {name: qdmax_x, kind: max_abs, signal: "plant.qd[0]"}
  - {name: qdmax_theta, kind: max_abs, signal: "plant.qd[1]"}
  - {name: umax_x, kind: effort_max, signal: "ctrl.u[0]"}
  - {name: umax_theta, kind: effort_max, signal: "ctrl.u[1]"}
