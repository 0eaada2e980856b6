# plant_loop.ssp written out in YAML: the same components, connections and bound values.
name: ssp-plant-loop-yaml
system:
  components:
    plant: {fmu: AffineNonlinear2, parameters: {"x0[1]": 0.5, u_f: 0.0}}
    lag: {fmu: LagWithStop, parameters: {t_stop: 100.0}}
  connections:
    - plant.x[0] -> lag.u
    - lag.y -> plant.u
experiment:
  stop: 5.0
  step: 0.01
  record: [plant.x, lag.y]
