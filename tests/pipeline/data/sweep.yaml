# Small MassSpringDamper + LQR pipeline for the pipeline tests:
# 2 variants x 3 stiffness values x 2 noise seeds = 12 short runs.
name: sweep
system:
  components:
    plant:
      fmu: MassSpringDamper
      parameters: {m: 1.0, c: 0.5, k: 2.0, sigma: 0.05}
    ref:
      block: step
      parameters: {initial: [0.0], final: [1.0], time: 0.05}
    ctrl:
      block: controller.state_feedback
      parameters:
        A: [[0.0, 1.0], [-2.0, -0.5]]
        B: [[0.0], [1.0]]
        Q: [[10.0, 0.0], [0.0, 1.0]]
        R: [[0.1]]
  connections:
    - plant.x -> ctrl.x[0]
    - plant.v -> ctrl.x[1]
    - ref.y -> ctrl.r
    - ctrl.u -> plant.F
experiment:
  start: 0.0
  stop: 0.2
  step: 1e-3
  record: [plant.x, plant.v, ref.y, ctrl.u]
variants:
  soft:
    set: {system.components.ctrl.parameters.R: [[1.0]]}
  hard:
    set: {system.components.ctrl.parameters.R: [[0.01]]}
sweep:
  grid: {system.components.plant.parameters.k: [1.0, 2.0, 3.0]}
seeds: 2
metrics:
  - {name: rms_error, kind: rms, signal: "plant.x[0]", reference: "ref.y[0]"}
  - {name: effort, kind: effort_energy, signal: "ctrl.u[0]"}
  - {name: max_u, kind: effort_max, signal: "ctrl.u[0]"}
