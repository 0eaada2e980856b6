# MassSpringDamper with an LQR state-feedback controller and a unit step reference.
# The gain K is designed by python-control (control.lqr) from the same A, B the plant has.
name: msd-lqr
description: >
  Mass-spring-damper (m = 1 kg, c = 0.5 N.s/m, k = 2 N/m) under LQR state feedback
  u = N r - K x with Q = diag(10, 1), R = 0.1, tracking a unit step at t = 0.5 s.
system:
  components:
    plant:
      fmu: MassSpringDamper
      parameters: {m: 1.0, c: 0.5, k: 2.0}
    ref:
      block: step
      parameters: {initial: [0.0], final: [1.0], time: 0.5}
    ctrl:
      block: controller.state_feedback
      parameters:
        A: [[0.0, 1.0], [-2.0, -0.5]]     # [[0, 1], [-k/m, -c/m]]
        B: [[0.0], [1.0]]                 # [[0], [1/m]]
        Q: [[10.0, 0.0], [0.0, 1.0]]
        R: [[0.1]]
  connections:
    - plant.x -> ctrl.x[0]
    - plant.v -> ctrl.x[1]
    - ref.y -> ctrl.r
    - ctrl.u -> plant.F
experiment:
  start: 0.0
  stop: 10.0
  step: 1e-3
  record: [plant.x, plant.v, ref.y, ctrl.u]
metrics:
  - {name: settling_time, kind: settling_time, signal: "plant.x[0]", reference: "ref.y[0]", options: {t_from: 0.5, reference_scale: 1.0}}
  - {name: overshoot, kind: overshoot, signal: "plant.x[0]", reference: "ref.y[0]", options: {t_from: 0.5}}
  - {name: rms_error, kind: rms, signal: "plant.x[0]", reference: "ref.y[0]"}
  - {name: effort, kind: effort_energy, signal: "ctrl.u[0]"}
  - {name: max_u, kind: effort_max, signal: "ctrl.u[0]"}
