name: learn_from_recording
description: >
  The learning and estimation blocks of Fig. 2 (oscillators, frequency extractor, periodic
  DMP, force RBF, normal estimator, automation level) learn open loop from a recording of a
  demonstration instead of the simulated robot. Every signal they read from the rest of the
  diagram comes from an MCAP topic through `mcap_source`: the tool position p and velocity v,
  the F/T force F_c, the estimated operator force F_h, the supervisor's p_ref and pause hold,
  the surface point p_t.
  By default it reads `out/wipe.mcap` (make it with `pa-graph run diagrams/wipe.yaml`), which
  holds those topics every 10 ticks: linear interpolation fills in the ticks between. With a
  recording of every tick the learned signals equal the closed-loop run's bit for bit
  (tests/learn_from_recording.rs). The learning blocks' parameters are wipe.yaml's.
rate: 1000                 # Hz
duration: 40.0             # s (at most the recording's length)

blocks:
  # --- the recorded demonstration ---
  p:
    kind: mcap_source
    params: {file: ../../out/wipe.mcap, topic: /robot/p, type: vec3, interpolation: linear}
  v:
    kind: mcap_source
    params: {file: ../../out/wipe.mcap, topic: /robot/v, type: vec3, interpolation: linear}
  F_c:
    kind: mcap_source
    params: {file: ../../out/wipe.mcap, topic: /ft/F_c, type: vec3, interpolation: linear}
  F_h:
    kind: mcap_source
    params: {file: ../../out/wipe.mcap, topic: /observer/F_h, type: vec3, interpolation: linear}
  p_ref:
    kind: mcap_source
    params: {file: ../../out/wipe.mcap, topic: /supervisor/p_ref, type: vec3, interpolation: linear}
  hold:
    kind: mcap_source
    params: {file: ../../out/wipe.mcap, topic: /supervisor/hold, type: bool}
  point:
    kind: mcap_source
    params: {file: ../../out/wipe.mcap, topic: /surface/point, type: vec3}

  # --- estimation: the surface normal, the automation level (as in wipe.yaml) ---
  normal:
    kind: normal_estimator
    params: {debounce: 0.8, gamma_n: 600.0, beta_n: 3.0, force_tau: 0.05}   # as diagrams/fig2.yaml
    inputs: {v: v.y, F_c: F_c.y, kappa: kappa.kappa}
  kappa:
    kind: automation_level
    inputs: {p_d: p_ref.y, p: p.y, F_h: F_h.y, R: normal.R, pause: hold.y, Omega: frequency.Omega, F_d: force.F_d, p_bar: frequency.p_bar}

  # --- learning: oscillators, fundamental frequency, periodic DMP, force profile ---
  plane:                              # the tip in the estimated surface frame (as fig2.yaml)
    kind: plane_coordinates
    inputs: {p: p.y, R: normal.R, point: point.y}
  oscillators:
    kind: afo_bank
    inputs: {p: plane.p_s, kappa: kappa.kappa, hold: hold.y}
  frequency:                          # eq. (9), Omega corrected after a grab (as fig2.yaml)
    kind: reseeded_frequency
    params: {p0: 1.0e-5, a_s: 1.0e+6}   # as fig2.yaml (README: deviations, eq. (9)'s p0)
    inputs: {p: plane.p_s, omega: oscillators.omega, kappa: kappa.kappa, hold: hold.y}
  centre:                             # the DMP's anchor g in the base frame (as fig2.yaml)
    kind: afo_bank
    inputs: {p: p.y, kappa: kappa.kappa, hold: hold.y}
  dmp:
    kind: periodic_dmp
    params: {h: 150.0}
    inputs: {Omega: frequency.Omega, p: p.y, g: centre.alpha0, kappa: kappa.kappa, hold: hold.y}
  force:
    kind: force_rbf
    params: {h: 150.0}
    inputs: {Phi: dmp.Phi, F_c: F_c.y, kappa: kappa.kappa, hold: hold.y}

record:
  - {signal: p.y, every: 10}
  - {signal: dmp.p_d, every: 10}
  - {signal: frequency.Omega, every: 10}
  - {signal: oscillators.omega, every: 10}
  - {signal: kappa.kappa, every: 10}
  - {signal: force.F_d, every: 10}
  - {signal: normal.n_c, every: 10}

plots:
  - file: learned
    title: "Learning from a recording"
    panels:
      - {title: "x: recorded p and learned p_d (dashed)", y: "m", series: ["/p/y[0]", {signal: "/dmp/p_d[0]", style: dashed}]}
      - {title: "y", y: "m", series: ["/p/y[1]", {signal: "/dmp/p_d[1]", style: dashed}]}
      - {title: "omega per axis and the fundamental Omega", y: "rad/s", series: ["/oscillators/omega", "/frequency/Omega"]}
      - {title: "automation level", y: "kappa", series: ["/kappa/kappa"]}
      - {title: "learned force F_d", y: "N", series: ["/force/F_d"]}
