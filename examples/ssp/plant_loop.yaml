# An SSP system: build the archive first with `python examples/ssp/make_ssp.py`, then
# `cosim run examples/ssp/plant_loop.yaml`. The same system written in YAML is plant_loop_yaml.yaml.
name: ssp-plant-loop
system:
  ssp: plant_loop.ssp
experiment:
  stop: 5.0
  step: 0.01
  record: [plant.x, lag.y]
