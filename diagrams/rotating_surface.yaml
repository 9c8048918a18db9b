name: rotating_surface
description: >
  Experiment 2 of the paper (Section III, Fig. 5). A person demonstrates a circle on a
  horizontal surface until the robot takes over (kappa 0.99) and lets go; while the robot
  wipes the circle on its own, the surface turns gradually by 30 degrees about the x axis
  through p_t (from 35 s to 65 s: 1 deg/s; the estimate of eq. (2) lags a turning plane by
  about 2 s at the paper's beta_n = 1, so 1.5 deg/s would leave it 3.3 degrees behind). The normal estimator follows the turning surface and the
  learned circle and force profile are rotated with it, without re-demonstration.
  The same Fig. 2 subsystem as diagrams/wipe.yaml (diagrams/fig2.yaml), a shorter script.
rate: 1000                 # Hz, as the paper's KUKA LWR4+ control loop
duration: 75.0            # s

blocks:
  # --- the surface and the person ---
  surface:
    kind: surface
    params:
      point: [0.55, 0.0, 0.30]        # p_t, known to the robot (Fig. 1)
      normal: [0.0, 0.0, -1.0]        # horizontal table: the normal along a base axis
      schedule:
        - {from: 35.0, to: 65.0, axis: [1.0, 0.0, 0.0], angle_deg: 30.0}   # turned gradually while the robot wipes
  operator:
    kind: operator
    params:
      script:
        - do: approach
        - {do: demonstrate, pattern: circle, size: 0.08, period: 3.0, force: 10.0, until_kappa: 0.99, hold_time: 1.0, max_duration: 45.0}
        - {do: let_go, duration: 120.0}                   # hands off to the end
    inputs: {p: fig2.p, v: fig2.v, F_c: fig2.F_c, kappa: fig2.kappa, normal: surface.normal, point: surface.point, quat: fig2.quat, w: fig2.w}

  # --- the paper's Fig. 2 (diagrams/fig2.yaml), with the settings of wipe.yaml ---
  fig2:
    kind: subsystem
    file: fig2.yaml
    params: {h: 150.0}                # as wipe.yaml (5 N kernels)
    inputs: {F_h: operator.F_h, T_h: operator.T_h, pause: operator.pause, normal: surface.normal, point: surface.point, material: surface.material}

  # --- for the figure only: -F_c, the force the robot applies on the surface ---
  minus_F_c:
    kind: gain
    params: {k: -1.0, type: vec3}
    inputs: {u: fig2.F_c}

record:
  - {signal: robot.p, every: 10}
  - {signal: robot.quat, every: 10}
  - {signal: robot.limit, every: 10}
  - {signal: oscillators.omega, every: 10}
  - {signal: frequency.Omega, every: 10}
  - {signal: kappa.kappa, every: 10}
  - {signal: normal.n_c, every: 10}
  - {signal: normal.contact, every: 10}
  - {signal: surface.normal, every: 10}
  - {signal: surface.point, every: 10}
  - {signal: surface.angle, every: 10}
  - {signal: operator.F_h, every: 10}
  - {signal: operator.phase, every: 10}
  - {signal: operator.target, every: 10}
  - {signal: operator.pause, every: 10}
  - {signal: observer.F_h, every: 10}
  - {signal: ft.F_c, every: 10}
  - {signal: force.F_d, every: 10}
  - {signal: dmp.p_d, every: 10}
  - {signal: dmp.Phi, every: 10}
  - {signal: rotation.p_d, every: 10}
  - {signal: rotation.F_d, every: 10}
  - {signal: supervisor.mode, every: 10}
  - {signal: supervisor.p_ref, every: 10}
  - {signal: controller.F_e, every: 10}
  - {signal: tank.T, every: 10}
  - {signal: minus_F_c.y, every: 10}

# What `pa-graph run` reports, computed during the run (README, "Metrics and checks"): the
# acceptance of tests/rotating_surface.rs where a metric can express it, "from the takeover
# on" as "while kappa >= 0.99" (kappa must stay there: kappa_min_autonomous).
metrics:
  takeover: {first_time: "kappa.kappa >= 0.99"}                     # safely before the rotation (35 s)
  kappa_min_autonomous: {min: kappa.kappa, after: 30.0}
  contacts: {count: normal.contact}                                 # 1: contact never lost once made
  normal_error_autonomous: {max: "angle_deg(normal.n_c, surface.normal)", when: "kappa.kappa >= 0.99", unit: deg}
  normal_error_rotating: {max: "angle_deg(normal.n_c, surface.normal)", after: 35.0, before: 65.0, unit: deg}
  press_min_autonomous: {min: "-dot(ft.F_c, surface.normal)", when: "kappa.kappa >= 0.99", unit: N}
  force_error_autonomous: {rms: "dot(rotation.F_d + ft.F_c, surface.normal)", when: "kappa.kappa >= 0.99", unit: N}
  plane_error_autonomous: {rms: "dot(robot.p - surface.point, surface.normal)", when: "kappa.kappa >= 0.99", unit: m}
  Omega_final: {final: frequency.Omega, unit: rad/s}
checks:
  - {metric: takeover, max: 30.0}
  - {metric: kappa_min_autonomous, min: 0.99}
  - {metric: contacts, max: 1}
  - {metric: normal_error_autonomous, max: 3.0}
  - {metric: press_min_autonomous, min: 1.0}
  - {metric: force_error_autonomous, max: 2.0}
  - {metric: plane_error_autonomous, max: 0.002}

plots:
  - file: fig5
    title: "Experiment 2 (the paper's Fig. 5): the surface turns by 30 degrees from 35 s to 65 s"
    panels:
      - {title: "a) x: rotated p_d (dashed) over the position p", y: "m", ylim: [0.4, 0.7], series: ["/robot/p[0]", {signal: "/rotation/p_d[0]", label: "p_d[0]", style: dashed}]}
      - {title: "a) y", y: "m", ylim: [-0.1, 0.1], series: ["/robot/p[1]", {signal: "/rotation/p_d[1]", label: "p_d[1]", style: dashed}]}
      - {title: "a) z", y: "m", ylim: [0.2, 0.4], series: ["/robot/p[2]", {signal: "/rotation/p_d[2]", label: "p_d[2]", style: dashed}]}
      - {title: "b) normal: estimated n_c and true (dashed)", series: [{signal: /normal/n_c, label: n_c}, {signal: /surface/normal, label: n, style: dashed}]}
      - {title: "c) desired force F_d and measured -F_c (black, dashed)", y: "N", series: [{signal: /rotation/F_d, label: F_d}, {signal: /minus_F_c/y, label: "-F_c", style: dashed, color: black}]}
      - {title: "d) rotation of the task: surface angle", y: "rad", series: [{signal: /surface/angle, label: angle}]}
