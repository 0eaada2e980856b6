# Paper 001: does the tracking error converge within T_d whatever the initial condition?
# 30 random initial conditions inside the constraint set (ours: 90 % of a for positions,
# 50 % of b for velocities), horizon 5 s (T_d <= 1.185 s; 5 s leaves the error time to settle).
name: pt-nn-cart-pendulum-ic-sweep
description: >
  The predefined-time adaptive NN controller of paper 001 and the computed-torque PD
  reference from 30 random initial conditions with |x0| <= 1.35 m, |theta0| <= 1.8 rad,
  |xdot0| <= 1.25 m/s, |thetadot0| <= 1.5 rad/s.
# standalone (no extends): extends would also merge in every variant of the main file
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
  - {name: conv_time_x, kind: settling_time, signal: "plant.q[0]", reference: "ref.y[0]", options: {until_event: constraint_violated, band: 0.02, reference_scale: 1.0}}
  - {name: conv_time_theta, kind: settling_time, signal: "plant.q[1]", reference: "ref.y[1]", options: {until_event: constraint_violated, band: 0.02, reference_scale: 1.0}}
  - {name: max_err_x_after_Td, kind: max_abs, signal: "plant.q[0]", reference: "ref.y[0]", options: {until_event: constraint_violated, t_from: 1.185}}
  - {name: max_err_theta_after_Td, kind: max_abs, signal: "plant.q[1]", reference: "ref.y[1]", options: {until_event: constraint_violated, t_from: 1.185}}
  - {name: qmax_x, kind: max_abs, signal: "plant.q[0]"}
  - {name: qmax_theta, kind: max_abs, signal: "plant.q[1]"}
  - {name: qdmax_x, kind: max_abs, signal: "plant.qd[0]"}
  - {name: qdmax_theta, kind: max_abs, signal: "plant.qd[1]"}
  - {name: umax_x, kind: effort_max, signal: "ctrl.u[0]", options: {until_event: constraint_violated}}
  - {name: umax_theta, kind: effort_max, signal: "ctrl.u[1]", options: {until_event: constraint_violated}}
report:
  title: "Paper 001: convergence within T_d from 30 initial conditions"
  intro: >
    30 random initial conditions (PLACEHOLDER ranges, ours: 90 % of a for positions, 50 % of b for velocities,
    sweep seed 2026) inside the constraint set a = [1.5, 2.0], b = [2.5, 3.0]; horizon 5 s; all other settings
    as pt-nn-cart-pendulum (see its report for every RECONSTRUCTED and PLACEHOLDER item). Convergence time =
    time after which |q_i − q_d,i| stays below 0.02 (ours); nan = never within 5 s.
  figures:
    - {kind: ensemble, name: sweep-x, title: "x over the initial conditions", signals: ["plant.q[0]"], variants: [pt_nn, ct_pd]}
    - {kind: ensemble, name: sweep-theta, title: "θ over the initial conditions", signals: ["plant.q[1]"], variants: [pt_nn, ct_pd]}
    - {kind: histogram, name: sweep-max-theta-dot, title: "max |θ̇| per run", metric: qdmax_theta}
  tables:
    - {title: "Over the 30 initial conditions (mean ± std)", by: [variant], stat: mean_std}
    - {title: "Worst case over the 30 initial conditions", by: [variant], stat: max}
  scorecard:
    - {name: "worst x convergence time over the sweep <= T_d (paper's 0.5604 s)", paper: 0.5604, measured: "max(conv_time_x, variant=pt_nn)", test: "<= paper", nan_fails: true, unit: s}
    - {name: "worst θ convergence time over the sweep <= T_d (paper's 0.5604 s)", paper: 0.5604, measured: "max(conv_time_theta, variant=pt_nn)", test: "<= paper", nan_fails: true, unit: s}
    - {name: "worst x convergence time over the sweep <= formula's T_d = 1.185 s", paper: 1.185, measured: "max(conv_time_x, variant=pt_nn)", test: "<= paper", nan_fails: true, unit: s}
    - {name: "worst θ convergence time over the sweep <= formula's T_d = 1.185 s", paper: 1.185, measured: "max(conv_time_theta, variant=pt_nn)", test: "<= paper", nan_fails: true, unit: s}
    - {name: "worst max |x| / a1 over the sweep < 1", paper: 1.0, measured: "max(qmax_x, variant=pt_nn) / 1.5", test: "< 1"}
    - {name: "worst max |θ| / a2 over the sweep < 1", paper: 1.0, measured: "max(qmax_theta, variant=pt_nn) / 2.0", test: "< 1"}
    - {name: "worst max |ẋ| / b1 over the sweep < 1", paper: 1.0, measured: "max(qdmax_x, variant=pt_nn) / 2.5", test: "< 1"}
    - {name: "worst max |θ̇| / b2 over the sweep < 1", paper: 1.0, measured: "max(qdmax_theta, variant=pt_nn) / 3.0", test: "< 1"}
    - {name: "worst max |F| / c1 over the sweep", claim: by_construction, reason: "u = c1·tanh(x3) cannot exceed c1 whatever the controller does", paper: 1.0, measured: "max(umax_x, variant=pt_nn) / 30.0", test: "<= 1"}
    - {name: "worst max |τ| / c2 over the sweep", claim: by_construction, reason: "u = c2·tanh(x3) cannot exceed c2 whatever the controller does", paper: 1.0, measured: "max(umax_theta, variant=pt_nn) / 15.0", test: "<= 1"}
    - {name: "computed-torque PD: worst x convergence time", measured: "max(conv_time_x, variant=ct_pd)", test: info, unit: s}
    - {name: "computed-torque PD: worst θ convergence time", measured: "max(conv_time_theta, variant=ct_pd)", test: info, unit: s}
    - {name: "runs", measured: "count(runs)", test: info}
