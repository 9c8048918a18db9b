name: hold_contact
description: >
  No person and kappa = 1 from the start: the hybrid controller (eqs. 18-22) presses the
  LWR's tool with F_d = 10 N on a plane tilted by 20 degrees about the base x axis and
  holds the tip where it touched the plane. The tool starts at rest with its tip on the
  plane at (0.55, 0, 0.35) m and its +z along the normal (q0 from the robot's IK; starting
  vertical, the 20 degree step of the full k_R = 100 N m/rad would spin the wrist into its
  velocity limit within 5 ms). The normal n_c and the task
  frame R are constants (the true ones): holding still gives the normal estimator no
  excitation to correct a friction-tilted first estimate. The energy tank is in the loop.
  tests/hold_contact.rs checks the steady-state force and position.
rate: 1000          # Hz
duration: 5.0       # s
blocks:
  surface:
    kind: surface
    params:
      point: [0.55, 0.0, 0.35]
      normal: [0.0, 0.3420201433256687, -0.9396926207859084]   # (0, sin 20°, -cos 20°)
      stiffness: 20000.0
      damping: 100.0
      friction: 0.2
  no_hand:
    kind: constant
    params: {value: [0.0, 0.0, 0.0]}
  no_bump:
    kind: constant
    params: {value: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], type: vec6}   # no external wrench on the tool
  robot:
    kind: robot
    params:
      urdf: builtin:kuka_lwr4plus
      # tip at (0.55, 0, 0.35) m, tool +z along the normal (dynamics::ik::solve from the default q0)
      q0: [-0.169556933782, -0.484264495029, 0.067609092278, 1.423265184141, 0.328833291586, -1.289438053395, 0.0]
    inputs:
      tau: controller.tau
      F_h: no_hand.y
      T_h: no_hand.y
      normal: surface.normal
      point: surface.point
      material: surface.material
      disturbance: no_bump.y
  ft:
    kind: ft_sensor
    params: {noise_std: 0.05, seed: 7}
    inputs: {F_contact: robot.F_contact}
  kappa:
    kind: constant
    params: {value: 1.0}
  p_ref:
    kind: constant
    params: {value: [0.55, 0.0, 0.35]}
  v_ref:
    kind: constant
    params: {value: [0.0, 0.0, 0.0]}
  F_d:
    kind: constant
    params: {value: [0.0, 3.420201433256687, -9.396926207859084]}   # 10 N along the normal
  n_c:
    kind: constant
    params: {value: [0.0, 0.3420201433256687, -0.9396926207859084]}
  R:
    kind: constant
    params:
      value:                     # rows: x, n_c × x, n_c
        - [1.0, 0.0, 0.0]
        - [0.0, -0.9396926207859084, -0.3420201433256687]
        - [0.0, 0.3420201433256687, -0.9396926207859084]
  F_ext:
    kind: constant
    params: {value: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}   # no estimate of the external wrench
  tank:
    kind: energy_tank
    inputs: {P_var: controller.P_var, P_diss: controller.P_diss}
  controller:
    kind: hybrid_controller
    inputs:
      kappa: kappa.y
      p_ref: p_ref.y
      v_ref: v_ref.y
      F_ref: F_d.y
      n_c: n_c.y
      R: R.y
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
      F_ext: F_ext.y
record:
  - robot.p
  - robot.quat
  - robot.q
  - robot.F_contact
  - robot.limit
  - ft.F_c
  - controller
  - tank
metrics:                       # from 2 s on, as tests/hold_contact.rs
  force_error: {max: "abs(-dot(robot.F_contact, surface.normal) - 10)", after: 2.0, unit: N}
  limit_hit: {max: robot.limit}
  tank_alpha_min: {min: tank.alpha}
checks:
  - {metric: force_error, max: 0.2}
  - {metric: limit_hit, max: 0}
  - {metric: tank_alpha_min, min: 1}
