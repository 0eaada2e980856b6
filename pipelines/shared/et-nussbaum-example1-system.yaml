# Shared system of paper 000, Example 1 (non-strict feedback stochastic plant).
# Used through `extends:` by pipelines/et-nussbaum-example1*.yaml; not run by reproduce.
# Every gain below is a PLACEHOLDER (the paper's design parameters were lost in extraction).
name: et-nussbaum-example1-system
system:
  components:
    plant:
      fmu: NonStrictStochastic2
      parameters:
        # TEXT: h1 = -5 + 0.1 sin(0.8 t), h2 = -2 + 0.1 sin(3 t); all initial values 0
        h1_off: -5.0
        h1_amp: 0.1
        h1_freq: 0.8
        h2_off: -2.0
        h2_amp: 0.1
        h2_freq: 3.0
        # PLACEHOLDER drift/diffusion of the spec: f1 = 0.1 x1 x2^2, f2 = x1 x2 - 0.5 x2,
        # g1 = 0.1 x1 cos x2, g2 = 0.2 x1 x2 (independent Wiener processes per state)
        f1_a: 0.1
        f2_a: 1.0
        f2_b: -0.5
        g1_a: 0.1
        g2_a: 0.2
        noise: 1.0
        # input nonlinearity: 0 none, 1 saturation, 2 dead-zone (spec's PLACEHOLDER form), 3 backlash, 4 hysteresis
        actuator: 2
        dt: 1e-3
    ref:
      block: sine
      parameters: {amplitude: 1.0, omega: 1.0}          # TEXT: y_d = sin t
    ctrl:
      block: controller.nussbaum_dsc
      parameters:
        n: 2
        k: [2.0, 20.0]          # PLACEHOLDER: inner stage faster than the outer one (DSC)
        c: [1.0, 2.0]           # PLACEHOLDER
        a: [1.0]                # PLACEHOLDER
        gamma: [0.02]           # PLACEHOLDER: keeps xi inside the first lobe of exp_cos
        kappa: [2.0]            # PLACEHOLDER
        l: [1.0]                # PLACEHOLDER
        nn: [1.0]               # RBF terms in both stages (non-strict feedback: Z_i = [x1, x2, v_i])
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
