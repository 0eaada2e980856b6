# Shared system of paper 000, Example 2 (stochastic mass-spring-damper).
# Used through `extends:` by pipelines/et-nussbaum-example2*.yaml; not run by reproduce.
# Every gain below is a PLACEHOLDER (the paper's design parameters were lost in extraction).
name: et-nussbaum-example2-system
system:
  components:
    plant:
      fmu: StochasticMassSpringDamper
      parameters:
        # TEXT: h1 = -2 + 0.5 sin(5) as printed; RECONSTRUCTED reading sin(5 t) (h1_freq: 5, h1_phase: 0);
        # the literal constant is h1_freq: 0, h1_phase: 5.  TEXT: h2 = -2 + 0.1 sin(3 t)
        h1_off: -2.0
        h1_amp: 0.5
        h1_freq: 5.0
        h1_phase: 0.0
        h2_off: -2.0
        h2_amp: 0.1
        h2_freq: 3.0
        m: 2.0            # TEXT
        k: 1.0            # PLACEHOLDER
        c: 0.5            # PLACEHOLDER
        g_a: 0.6          # TEXT: g = 0.6 x1 x2
        noise: 1.0
        x1_0: 0.2         # PLACEHOLDER
        x2_0: 0.0
        # the paper's input nonlinearity of Example 2 was lost: PLACEHOLDER, the same dead-zone as Example 1
        actuator: 2
        dt: 1e-3
    ref:
      block: sine
      parameters: {amplitude: 1.0, omega: 1.0}          # TEXT: y_d = sin t
    ctrl:
      block: controller.nussbaum_dsc
      parameters:
        n: 2
        k: [4.0, 30.0]          # PLACEHOLDER: inner stage faster than the outer one (DSC)
        c: [1.0, 2.0]           # PLACEHOLDER
        a: [1.0]                # PLACEHOLDER
        gamma: [0.02]           # PLACEHOLDER: keeps xi inside the first lobe of exp_cos
        kappa: [2.0]            # PLACEHOLDER
        l: [1.0]                # PLACEHOLDER
        nn: [0.0, 1.0]          # TEXT: the first subsystem is linear, alpha_1 has no NN term
        filter_tau: [0.01]      # PLACEHOLDER, s
        beta: 0.9               # PLACEHOLDER in (3/4, 1)
        lam: 0.1                # PLACEHOLDER
        sigma: 0.1              # PLACEHOLDER
        mu0: 0.2                # PLACEHOLDER, equal to the trigger's mu0
        iota: 1.2               # PLACEHOLDER, > mu1 csch(1)/(1 - mu0) = 1.06
        o: 0.1                  # PLACEHOLDER
        nussbaum: exp_cos       # RECONSTRUCTED option: exp_cos | sq_cos
        control_form: nussbaum_gain   # RECONSTRUCTED option: nussbaum_gain | spec_literal
        smoothing: tanh         # RECONSTRUCTED option (Remark 3): tanh | none
        eps_s: 0.05
        compensation: "on"      # RECONSTRUCTED compensation signals: on | off
        rbf_nodes: 9            # PLACEHOLDER: centres -2..2 step 0.5 on the diagonal, width 2
        rbf_low: -2.0
        rbf_high: 2.0
        rbf_width: 2.0
    trig:
      block: trigger.relative_csch
      # RECONSTRUCTED rule |e| >= mu0 |v| + mu1 csch(shift + sum z_i^2 / z0); TEXT: shift = 1
      parameters: {mu0: 0.2, mu1: 1.0, shift: 1.0, z0: 1.0, n_errors: 2}
  connections:
    - plant.x -> ctrl.x
    - ref.y -> ctrl.yd
    - ctrl.varpi -> trig.u
    - ctrl.z -> trig.z
    - trig.y -> plant.v
experiment:
  start: 0.0
  stop: 20.0                 # PLACEHOLDER horizon (spec)
  step: 0.01                 # communication step H; the plant integrates internally with dt = 1e-3
  event_tolerance: 1e-5      # trigger instants bisected to 10 us inside the step
  record_every: 2
  record: [plant.x, plant.u, plant.v_applied, ref.y, ctrl.varpi, ctrl.z, ctrl.vc, ctrl.xi, ctrl.N, ctrl.theta, ctrl.q]
