# The quickstart notebook's two-variant pipeline: msd-lqr.yaml with a cheap and a costly input.
name: msd-lqr-variants
extends: ../pipelines/msd-lqr.yaml
variants:
  cheap:
    description: R = 0.01 (fast, large inputs)
    set: {ctrl.R: [[0.01]]}
  costly:
    description: R = 1 (slow, gentle inputs)
    set: {ctrl.R: [[1.0]]}
