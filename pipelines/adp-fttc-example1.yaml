# Paper 002, Example 1: ADP fault-tolerant tracking of an affine nonlinear plant with
# the BEETS event trigger and an NN fault observer. The system is in
# shared/adp-fttc-base.yaml; every ambiguity of the spec is a named parameter there.
extends: shared/adp-fttc-base.yaml
name: adp-fttc-example1
description: >
  Example 1 of paper 002: x' = f(x) + g (u - u_f), critic NN with 6 polynomial neurons,
  BEETS transmission sampled at T = 0.01 s, NN fault observer, fault 8 cos(t/(2 pi)) after 5 s, 70 s.
metrics:
  - {name: transmissions, kind: trigger_count, options: {component: trig}}
  - {name: iet_min, kind: iet_min, options: {component: trig}}
  - {name: iet_mean, kind: iet_mean, options: {component: trig}}
  - {name: tracking_rms_e1, kind: rms, signal: "eps.y[0]"}
  - {name: tracking_rms_e2, kind: rms, signal: "eps.y[1]"}
  - {name: tracking_rms_e1_after_20s, kind: rms, signal: "eps.y[0]", options: {t_from: 20.0}}
  - {name: fault_est_rms_after_onset, kind: rms, signal: "uf_err.y[0]", options: {t_from: 5.0}}
  - {name: fault_est_rms_after_30s, kind: rms, signal: "uf_err.y[0]", options: {t_from: 30.0}}
  - {name: obs_err_settle_e1, kind: settling_time, signal: "obs_err.y[0]", options: {band: 1.0, reference_scale: 0.01}}
  - {name: obs_err_settle_e2, kind: settling_time, signal: "obs_err.y[1]", options: {band: 1.0, reference_scale: 0.01}}
  - {name: input_max, kind: effort_max, signal: "comp.u[0]"}
  - {name: input_energy, kind: effort_energy, signal: "comp.u[0]"}
