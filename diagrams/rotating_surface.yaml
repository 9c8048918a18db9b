name: rotating_surface
description: >
  Experiment 2 of the paper (Section III, Fig. 5). A person demonstrates a circle on a
  horizontal surface until the robot takes over (kappa 0.99) and lets go; while the robot
  wipes the circle on its own, the surface turns gradually by 30 degrees about the x axis
  through p_t (from 35 s to 65 s: 1 deg/s; the estimate of eq. (2) lags a turning plane by
  about 2 s at the paper's beta_n = 1, so 1.5 deg/s would leave it 3.3 degrees behind). The normal estimator follows the turning surface and the
  learned circle and force profile are rotated with it, without re-demonstration.
  The same blocks and wiring as diagrams/wipe.yaml (docs/fig2-wiring.md), a shorter script.
rate: 1000                 # Hz, as the paper's KUKA LWR4+ control loop
duration: 75.0            # s

blocks:
  # --- plant: the surface, the arm with its contact, the wrist F/T sensor, the person ---
  surface:
    kind: surface
    params:
      point: [0.55, 0.0, 0.30]        # p_t, known to the robot (Fig. 1)
      normal: [0.0, 0.0, -1.0]        # horizontal table: the normal along a base axis
      schedule:
        - {from: 35.0, to: 65.0, axis: [1.0, 0.0, 0.0], angle_deg: 30.0}   # turned gradually while the robot wipes
  robot:
    kind: robot
    inputs: {tau: controller.tau, F_h: operator.F_h, T_h: operator.T_h, normal: surface.normal, point: surface.point, material: surface.material}
  ft:
    kind: ft_sensor
    inputs: {F_contact: robot.F_contact}
  operator:
    kind: operator
    params:
      script:
        - do: approach
        - {do: demonstrate, pattern: circle, size: 0.08, period: 3.0, force: 10.0, until_kappa: 0.99, hold_time: 1.0, max_duration: 45.0}
        - {do: let_go, duration: 120.0}                   # hands off to the end
    inputs: {p: robot.p, v: robot.v, F_c: ft.F_c, kappa: kappa.kappa, normal: surface.normal, point: surface.point, quat: robot.quat, w: robot.w}

  # --- estimation: F_h, the surface normal, the automation level ---
  observer:
    kind: momentum_observer
    params: {friction: 0.5}           # the robot's joint_damping, known to the model
    inputs: {tau: robot.tau_applied, qdot: robot.qdot, M: robot.M, ctqd: robot.ctqd, J: robot.J, F_c: ft.F_c}
  normal:
    kind: normal_estimator
    # as wipe.yaml: n_c(0) from the settled force; gamma_n = 600, beta_n = 3 (README: deviations)
    params: {debounce: 0.8, gamma_n: 600.0, beta_n: 3.0, force_tau: 0.05}   # force_tau: the thresholds see F_c low-passed (sensor noise)
    inputs: {v: robot.v, F_c: ft.F_c, kappa: kappa.kappa}
  kappa:
    kind: automation_level
    inputs: {p_d: supervisor.p_ref, p: robot.p, F_h: observer.F_h, R: normal.R, pause: supervisor.hold}

  # --- learning: oscillators, fundamental frequency, periodic DMP, force profile ---
  # The oscillators and eq. (9) see the tip in the estimated surface frame (in-plane, in-plane,
  # normal), so the normal axis is the idle one whatever the tilt (README: deviations).
  plane:
    kind: plane_coordinates
    inputs: {p: robot.p, R: normal.R, point: surface.point}
  oscillators:
    kind: afo_bank
    inputs: {p: plane.p_s, kappa: kappa.kappa, hold: supervisor.hold}
  frequency:
    kind: frequency_extractor
    inputs: {p: plane.p_s, omega: oscillators.omega, kappa: kappa.kappa, hold: supervisor.hold}
  centre:                             # the DMP's anchor g: the oscillators' DC terms in the base frame
    kind: afo_bank
    inputs: {p: robot.p, kappa: kappa.kappa, hold: supervisor.hold}
  dmp:
    kind: periodic_dmp
    params: {h: 150.0}                # as wipe.yaml (5 N kernels)
    inputs: {Omega: frequency.Omega, p: robot.p, g: centre.alpha0, kappa: kappa.kappa, hold: supervisor.hold}
  force:
    kind: force_rbf
    params: {h: 150.0}
    inputs: {Phi: dmp.Phi, F_c: ft.F_c, kappa: kappa.kappa, hold: supervisor.hold}
  rotation:
    kind: task_rotation
    inputs: {R_rel: normal.R_rel, point: surface.point, p_d: dmp.p_d, v_d: dmp.v_d, F_d: force.F_d}

  # --- control: pause mode, hybrid force/position controller, energy tank ---
  supervisor:
    kind: task_supervisor
    params: {lift: 0.10, approach_force: 5.0}   # re-approach pressing at least 5 N (> normal.contact_on, 3 N)
    inputs: {pause: operator.pause, contact: normal.contact, p: robot.p, n_c: normal.n_c, p_d: rotation.p_d, v_d: rotation.v_d, F_d: rotation.F_d}
  controller:
    kind: hybrid_controller
    inputs:
      kappa: kappa.kappa
      p_ref: supervisor.p_ref
      v_ref: supervisor.v_ref
      F_ref: supervisor.F_ref
      n_c: normal.n_c
      R: normal.R
      F_c: ft.F_c
      p: robot.p
      quat: robot.quat
      v: robot.v
      w: robot.w
      J: robot.J
      M: robot.M
      q: robot.q
      qdot: robot.qdot
      tank: tank.alpha
  tank:
    kind: energy_tank
    inputs: {P_var: controller.P_var, P_diss: controller.P_diss}

  # --- for the figure only: -F_c, the force the robot applies on the surface ---
  minus_F_c:
    kind: gain
    params: {k: -1.0, type: vec3}
    inputs: {u: ft.F_c}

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

plots:
  - file: fig5
    title: "Experiment 2 (the paper's Fig. 5): the surface turns by 30 degrees from 35 s to 65 s"
    panels:
      - {title: "a) x: rotated p_d (dashed) over the position p", y: "m", ylim: [0.4, 0.7], series: ["/robot/p[0]", {signal: "/rotation/p_d[0]", label: "p_d[0]", style: dashed}]}
      - {title: "a) y", y: "m", ylim: [-0.1, 0.1], series: ["/robot/p[1]", {signal: "/rotation/p_d[1]", label: "p_d[1]", style: dashed}]}
      - {title: "a) z", y: "m", ylim: [0.2, 0.4], series: ["/robot/p[2]", {signal: "/rotation/p_d[2]", label: "p_d[2]", style: dashed}]}
      - {title: "b) normal: estimated n_c and true (dashed)", series: [{signal: /normal/n_c, label: n_c}, {signal: /surface/normal, label: n, style: dashed}]}
      - {title: "c) desired force F_d and measured -F_c (dashed)", y: "N", series: [{signal: /rotation/F_d, label: F_d}, {signal: /minus_F_c/y, label: "-F_c", style: dashed}]}
      - {title: "d) rotation of the task: surface angle", y: "rad", series: [{signal: /surface/angle, label: angle}]}
