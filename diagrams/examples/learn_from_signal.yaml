name: learn_from_signal
description: >
  The learning half of Fig. 2 on a generated signal. A figure-8 (x: 0.15 m at 0.25 Hz,
  y: 0.075 m at 0.5 Hz, z: no motion) around (0.55, 0.1, 0.3) m, with 0.5 mm of white
  noise on every axis, feeds the adaptive frequency oscillators (eqs. 5-8), the
  fundamental-frequency extractor (eq. 9) and the periodic DMP (eqs. 10-15), whose
  anchor g is the oscillators' DC terms. The automation level kappa is 0 (learning)
  until t = 40 s, then 1: oscillators and DMP weights freeze and the DMP reproduces
  the figure-8 on its own. A contact force of 10 N + 3 N sin(Omega t) along z (the
  force of the surface on the tool, with 0.3 N of noise) is learned on the DMP's phase
  by the force RBF (eqs. 16-17), which reproduces F_d = -F_c after the freeze.
rate: 1000          # Hz
duration: 50.0      # s
blocks:
  shape:            # the noise-free demonstration
    kind: sine
    params:
      type: vec3
      amplitude: [0.15, 0.075, 0.0]                                  # m
      omega: [1.5707963267948966, 3.141592653589793, 0.0]            # rad/s: 0.25 Hz and 0.5 Hz
      offset: [0.55, 0.1, 0.3]                                       # m
  sensor_noise:
    kind: noise
    params: {type: vec3, std: 0.0005, seed: 1}                       # m
  p:                # the measured position
    kind: sum
    params: {type: vec3, signs: "++"}
    inputs: {u0: shape.y, u1: sensor_noise.y}
  contact:          # the noise-free contact force on the tool
    kind: sine
    params: {type: vec3, amplitude: [0.0, 0.0, 3.0], omega: [0.0, 0.0, 1.5707963267948966], offset: [0.0, 0.0, 10.0]}  # N
  force_noise:
    kind: noise
    params: {type: vec3, std: 0.3, seed: 2}                          # N
  F_c:              # the measured contact force
    kind: sum
    params: {type: vec3, signs: "++"}
    inputs: {u0: contact.y, u1: force_noise.y}
  kappa:
    kind: step
    params: {at: 40.0, before: 0.0, after: 1.0}
  hold:
    kind: constant
    params: {value: false}
  oscillators:
    kind: afo_bank
    inputs: {p: p.y, kappa: kappa.y, hold: hold.y}
  frequency:
    kind: frequency_extractor
    inputs: {p: p.y, omega: oscillators.omega, kappa: kappa.y, hold: hold.y}
  dmp:
    kind: periodic_dmp
    inputs: {Omega: frequency.Omega, p: p.y, g: oscillators.alpha0, kappa: kappa.y, hold: hold.y}
  force:
    kind: force_rbf
    inputs: {Phi: dmp.Phi, F_c: F_c.y, kappa: kappa.y, hold: hold.y}
record:
  - shape.y
  - p.y
  - kappa.y
  - oscillators.omega
  - oscillators.alpha0
  - frequency
  - dmp
  - contact.y
  - F_c.y
  - force.F_d
metrics:                       # the thresholds of tests/learn_from_signal.rs
  Omega_final: {final: frequency.Omega, unit: rad/s}               # truth: pi / 2
  Omega_error: {max: "abs(frequency.Omega / 1.5707963267948966 - 1)", after: 25.0}
  dmp_error_learning: {rms: "norm(dmp.p_d - shape.y)", after: 32.0, before: 40.0, unit: m}
  dmp_error_alone: {rms: "norm(dmp.p_d - shape.y)", after: 40.0, unit: m}
  force_error_alone: {rms: "norm(force.F_d + contact.y)", after: 40.0, unit: N}
checks:
  - {metric: Omega_error, max: 0.01}
  - {metric: dmp_error_learning, max: 0.008}
  - {metric: dmp_error_alone, max: 0.0025}
  - {metric: force_error_alone, max: 0.2}
