# Shared system of the paper-002 pipelines (ADP fault-tolerant tracking with BEETS and
# an NN fault observer). Parameters default to Example 1; adp-fttc-example2.yaml overrides.
# Not run by `cosim reproduce` (pipelines/shared/).
name: adp-fttc-base
description: ADP-FTTC base system (paper 002)
system:
  components:
    plant:
      fmu: AffineNonlinear2
      parameters: {dt: 1e-3}
    fault:                      # u_f = 8 cos(t / (2 pi)) for 5 < t <= 70
      block: fault.profile
      parameters: {shape: cosine, amplitude: [8.0], omega: 0.15915494309189535, t_on: 5.0, t_off: 70.0}
    ref:                        # d' = phi(d), ambiguity 1: the autonomous oscillator [2 d2, -2 d1]
      block: reference.ode
      parameters:
        family: linear
        family_params: {S: [[0.0, 2.0], [-2.0, 0.0]]}
        d0: [0.053, -0.041]
    eps:                        # tracking error eps = x - d
      block: sum
      parameters: {signs: "+-", size: 2}
    trig:                       # BEETS, eq. (9); ambiguity 3: select null = whole chi
      block: trigger.beets
      parameters: {period: 0.01, size: 4, weight: 1.2, select: null}
    ctrl:
      block: controller.adp_critic
      parameters:
        model: affine2
        reference: linear                            # ambiguity 1 (as ref)
        reference_params: {S: [[0.0, 2.0], [-2.0, 0.0]]}
        basis: [[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 2], [1, 0, 1, 0], [0, 1, 0, 1]]
        W0: [0.0, 0.004, 0.001, 0.007, 0.009, 0.0]   # ambiguity 2: 6 weights
        Qbar: [270.0, 40.0, 0.0, 0.0]
        R: 0.01
        discount: 0.4
        learning_rate: 0.01
        period: 0.01
        chi_dot: nominal                             # ambiguity 6
        observer_gain: 1.66
    obs:
      block: observer.nn_fault
      parameters:
        model: affine2
        gain: 1.66
        Theta: 17.52
        R: 0.01
        xhat0: [0.6, -0.6]
        error_signal: observer_error                 # ambiguity 4 (RECONSTRUCTED)
        sign: 1.0                                    # ambiguity 4: printed sign of law (29)
        mu_term: true
    comp:                       # u = mu + uf_hat, ambiguity 5: the total input held between events
      block: controller.fault_compensation
      parameters: {size: 1, compensate: true, hold: both}
    obs_err:                    # observation error E = x - xhat
      block: sum
      parameters: {signs: "+-", size: 2}
    uf_err:                     # fault estimation error uf_hat - u_f
      block: sum
      parameters: {signs: "+-", size: 1}
  connections:
    - plant.x -> eps.u1
    - ref.d -> eps.u2
    - eps.y -> trig.u[0:2]
    - ref.d -> trig.u[2:4]
    - eps.y -> ctrl.chi[0:2]
    - ref.d -> ctrl.chi[2:4]
    - trig.y -> ctrl.chi_s
    - ctrl.mu -> comp.mu
    - obs.uf_hat -> comp.uf_hat
    - comp.u -> plant.u
    - fault.y -> plant.u_f
    - plant.x -> obs.x
    - comp.u -> obs.u
    - ctrl.mu -> obs.mu
    - ref.d -> obs.d
    - plant.x -> obs_err.u1
    - obs.xhat -> obs_err.u2
    - obs.uf_hat -> uf_err.u1
    - fault.y -> uf_err.u2
experiment:
  start: 0.0
  stop: 70.0
  step: 1e-3
  record_every: 10
  integrator: rk4
  substeps: 1
  record: [plant.x, ref.d, eps.y, obs.xhat, obs.uf_hat, obs_err.y, uf_err.y, fault.y,
           ctrl.mu, ctrl.W, ctrl.g_h, comp.u, trig.lhs, trig.rhs]
