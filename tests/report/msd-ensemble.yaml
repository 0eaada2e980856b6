# Test pipeline of the report layer: a noisy mass-spring-damper under LQR state feedback,
# the state sent to the controller by a send-on-delta trigger; 2 variants x 3 seeds.
name: msd-ensemble
description: Noisy MSD (sigma = 0.05) with LQR over a send-on-delta link, two thresholds.
system:
  components:
    plant:
      fmu: MassSpringDamper
      parameters: {m: 1.0, c: 0.5, k: 2.0, sigma: 0.05}
    ref:
      block: step
      parameters: {initial: [0.0], final: [1.0], time: 0.2}
    tx:
      block: trigger.send_on_delta
      parameters: {delta: 0.02, size: 2}
    ctrl:
      block: controller.state_feedback
      parameters:
        A: [[0.0, 1.0], [-2.0, -0.5]]
        B: [[0.0], [1.0]]
        Q: [[10.0, 0.0], [0.0, 1.0]]
        R: [[0.1]]
  connections:
    - plant.x -> tx.u[0]
    - plant.v -> tx.u[1]
    - tx.y -> ctrl.x
    - ref.y -> ctrl.r
    - ctrl.u -> plant.F
experiment:
  start: 0.0
  stop: 3.0
  step: 1e-3
  record: [plant.x, plant.v, ref.y, ctrl.u, tx.y]
variants:
  fine:
    description: delta = 0.02
  coarse:
    description: delta = 0.1
    set: {tx.delta: 0.1}
seeds: 3
metrics:
  - {name: settling_time, kind: settling_time, signal: "plant.x[0]", reference: "ref.y[0]", options: {t_from: 0.2, reference_scale: 1.0, band: 0.05}}
  - {name: rms_error, kind: rms, signal: "plant.x[0]", reference: "ref.y[0]"}
  - {name: effort, kind: effort_energy, signal: "ctrl.u[0]"}
  - {name: max_u, kind: effort_max, signal: "ctrl.u[0]"}
  - {name: trigger_count, kind: trigger_count, options: {component: tx}}
  - {name: iet_min, kind: iet_min, options: {component: tx}}
report:
  title: MSD over a send-on-delta link
  intro: Built by the report tests.
  figures:
    - {kind: response, name: response, signals: ["plant.x[0]"], reference: "ref.y[0]"}
    - {kind: error, name: error, signals: ["plant.x[0]"], reference: "ref.y[0]", band: 0.05, t_from: 0.2}
    - {kind: input, name: input, signals: [ctrl.u], t_to: 1.5}
    - {kind: inter_event, name: inter_event, component: tx}
    - {kind: transmissions, name: transmissions, component: tx, period: 0.05}
    - {kind: norm, name: norm, signals: [tx.y], title: "Norm of the transmitted state"}
    - {kind: ensemble, name: ensemble, signals: ["plant.v[0]"]}
    - {kind: histogram, name: histogram, metric: rms_error, bins: 6}
    - {kind: signals, name: signals, signals: ["plant.x[0]", "ctrl.u[0]"], runs: all}
    - {kind: xy, name: xy, signals: ["plant.x[0]", "plant.v[0]"], title: "Phase plane"}
  scorecard:
    - {name: fine sends more than coarse, measured: "mean(trigger_count, variant=fine) > mean(trigger_count, variant=coarse)", test: "true"}
    - {name: coarse sends more than fine, measured: "mean(trigger_count, variant=coarse) > mean(trigger_count, variant=fine)", test: "true"}
    - {name: rms error small, measured: mean(rms_error), variant: fine, test: "< 0.5", unit: m}
    - {name: rms error tiny, measured: mean(rms_error), variant: fine, test: "< 1e-6", unit: m}
    - {name: final position near 1, paper: 1.0, measured: "final(plant.x[0])", variant: fine, test: "within 10%"}
    - {name: final position near 2, paper: 2.0, measured: "final(plant.x[0])", variant: fine, test: "abs <= 0.1"}
    - {name: events counted, measured: "count(events, kind=transmit, component=tx)", variant: fine, test: "> 0"}
    - {name: no Zeno, measured: "min_gap(events, component=tx)", test: ">= 0.001"}
    - {name: ratio of rms, measured: "mean(rms_error, variant=coarse) / mean(rms_error, variant=fine)", test: info}
    - {name: missing metric, measured: mean(not_a_metric), test: "> 0"}
    - {name: runs all ok, measured: "count(runs, status=failed) == 0", test: "true"}
  notes: ["A note."]
