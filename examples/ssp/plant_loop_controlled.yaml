# The SSP plant with a Python block around it: the pipeline's components: and connections:
# come on top of the SSP's. Here a gain block scales the lag's output for recording, and
# the plant's fault input u_f gets a value that overrides the one the SSP binds.
name: ssp-plant-loop-controlled
system:
  ssp: plant_loop.ssp
  components:
    plant: {parameters: {u_f: 0.1}}     # merged into the SSP's plant: overrides its bound value
    gain: {block: gain, parameters: {K: -2.0}}
  connections:
    - lag.y -> gain.u
experiment:
  stop: 5.0
  step: 0.01
  record: [plant.x, gain.y]
