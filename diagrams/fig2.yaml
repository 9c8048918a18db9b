name: fig2
description: >
  The paper's Fig. 2 once: the arm with its F/T sensor, the momentum observer (F_h), the
  normal estimator (eqs. (1)-(2)), the automation level (eqs. (3)-(5)), the adaptive
  oscillators and the frequency extractor (eqs. (6)-(9)), the periodic DMP (eqs. (10)-(12)),
  the force RBF (eq. (13)), the rotation of the task (eqs. (14)-(16)), the pause supervisor,
  the hybrid force/position controller (eqs. (17)-(22)) and the energy tank. The surface and
  the person stay outside: diagrams/wipe.yaml and rotating_surface.yaml use this file as one
  `kind: subsystem` block; docs/fig2-wiring.md has the port contract of each block.

# exposed inputs: inner blocks read them as `in.<name>`
inputs:
  F_h: "force of the person's hand on the arm (N), from the operator"
  T_h: "torque of the person's hand (N m), from the operator"
  pause: "the person's pause request, from the operator"
  normal: "true surface normal, from the surface (the plant's contact)"
  point: "p_t, a point of the surface known to the robot"
  material: "contact stiffness, damping, friction, v_eps, from the surface"

# exposed outputs (what the operator reads): name -> inner block.port
outputs:
  p: robot.p
  v: robot.v
  quat: robot.quat
  w: robot.w
  F_c: ft.F_c
  kappa: kappa.kappa

# exposed parameters: name -> the inner block.param they set
params:
  h: [dmp.h, force.h]          # kernel width of the DMP and of the force profile (the same bases)

blocks:
  # --- plant: the arm with its contact and the wrist F/T sensor ---
  disturbance:
    kind: constant
    params: {value: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], type: vec6}   # no external wrench on the tool (--set disturbance.value=[...] for one)
  robot:
    kind: robot
    params: {surface_thickness: 0.05}   # the surface is a 5 cm plate: a tool under a high table is not in it
    inputs: {tau: controller.tau, F_h: in.F_h, T_h: in.T_h, normal: in.normal, point: in.point, material: in.material, disturbance: disturbance.y}
  ft:
    kind: ft_sensor
    inputs: {F_contact: robot.F_contact}

  # --- estimation: F_h, the surface normal, the automation level ---
  observer:
    kind: momentum_observer
    # friction: the robot's joint_damping, known to the model. gain K_O = 200 /s instead of the
    # block's 50: F_h follows the person's tremor (8 Hz) and F_c's noise is filtered alike
    # (README: deviations, F_h error with noise and tremor).
    params: {friction: 0.5, gain: 200.0}
    inputs: {tau: robot.tau_applied, qdot: robot.qdot, M: robot.M, ctqd: robot.ctqd, J: robot.J, F_c: ft.F_c}
  normal:
    kind: normal_estimator
    # contact confirmed over 0.8 s: n_c(0) from the settled force. gamma_n = 600, beta_n = 3
    # instead of the paper's 60 and 1: the lag behind a turning plane is about
    # 1/beta_n + 1/(gamma_n lambda) (lambda ~ 0.014/beta_n for an 8 cm, 3 s circle), at least
    # 2.2 s with gamma_n = 60 whatever beta_n: 4.7 deg behind at 2 deg/s (README: deviations).
    params: {debounce: 0.8, gamma_n: 600.0, beta_n: 3.0, force_tau: 0.05}   # force_tau: the thresholds see F_c low-passed (sensor noise)
    inputs: {v: robot.v, F_c: ft.F_c, kappa: kappa.kappa}
  kappa:
    kind: automation_level
    inputs: {p_d: supervisor.p_ref, p: robot.p, F_h: observer.F_h, R: normal.R, pause: supervisor.hold, Omega: frequency.Omega, F_d: force.F_d, p_bar: frequency.p_bar}

  # --- learning: oscillators, fundamental frequency, periodic DMP, force profile ---
  # The oscillators and eq. (9) see the tip in the estimated surface frame (in-plane, in-plane,
  # normal), so the normal axis is the idle one whatever the tilt (README: deviations).
  plane:
    kind: plane_coordinates
    inputs: {p: robot.p, R: normal.R, point: in.point}
  oscillators:
    kind: afo_bank
    inputs: {p: plane.p_s, kappa: kappa.kappa, hold: supervisor.hold}
  frequency:
    # eq. (9) (frequency_extractor inside, unchanged), its Omega corrected after a pattern change
    # (a grab) by each axis's period from its extrema while the oscillators relock (README:
    # deviations; reseed: false is frequency_extractor bit for bit)
    kind: reseeded_frequency
    # eq. (9)'s variance threshold p0 = 1e-5 m^2 (a 3.2 mm standard deviation; the paper's 1e-4,
    # 1 cm, is the variance of the envelope's smallest, 3 cm pattern itself, whose axes then sat
    # on the sigmoid's slope and eq. (9) flipped to a figure-8's double-frequency axis: README,
    # deviations), a_s = 10 / p0 as the block's default is to its p0
    params: {p0: 1.0e-5, a_s: 1.0e+6}
    inputs: {p: plane.p_s, omega: oscillators.omega, kappa: kappa.kappa, hold: supervisor.hold}
  centre:                             # the DMP's anchor g: the oscillators' DC terms in the base frame
    kind: afo_bank
    inputs: {p: robot.p, kappa: kappa.kappa, hold: supervisor.hold}
  dmp:
    kind: periodic_dmp
    # Kernel width h = 5 N. The block's default, 10 N, fits a circle more tightly, but its
    # narrow kernels leave a ripple at N Omega / 2 pi (about 10 Hz here) that shakes the
    # normal force by 1.3 N RMS; 5 N gives 0.8 N RMS. 2.5 N (0.6 N RMS) fits the figure-8
    # too loosely for kappa to rise within 6 of its periods.
    params: {h: 150.0}
    inputs: {Omega: frequency.Omega, p: robot.p, g: centre.alpha0, kappa: kappa.kappa, hold: supervisor.hold}
  force:
    kind: force_rbf
    params: {h: 150.0}                # same bases as the DMP
    inputs: {Phi: dmp.Phi, F_c: ft.F_c, kappa: kappa.kappa, hold: supervisor.hold}
  rotation:
    kind: task_rotation
    inputs: {R_rel: normal.R_rel, point: in.point, p_d: dmp.p_d, v_d: dmp.v_d, F_d: force.F_d}

  # --- control: pause mode, hybrid force/position controller, energy tank ---
  supervisor:
    kind: task_supervisor
    # slide_speed: a touching re-approach slides along the surface at 2 cm/s while contact is
    # confirmed, so n_c(0) is the force without its friction along a well-defined velocity
    # (normal.slip_speed; friction 0.6: 5.96 -> 0.22 deg 1 s after the re-contact)
    params: {lift: 0.10, approach_force: 5.0, learn_in_contact: true, slide_speed: 0.02}   # re-approach pressing at least 5 N (> normal.contact_on, 1 N); learning from the first contact on (README: deviations)
    inputs: {pause: in.pause, contact: normal.contact, p: robot.p, n_c: normal.n_c, p_d: rotation.p_d, v_d: rotation.v_d, F_d: rotation.F_d, F_c: ft.F_c}
  controller:
    kind: hybrid_controller
    # the robot's joint_damping, kept from pressing on the surface (README: deviations)
    params: {joint_friction: 0.5, q_min: [-2.96706, -2.0944, -2.96706, -2.0944, -2.96706, -2.0944, -2.96706], q_max: [2.96706, 2.0944, 2.96706, 2.0944, 2.96706, 2.0944, 2.96706]}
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
      F_ext: observer.F_rob
  tank:
    kind: energy_tank
    inputs: {P_var: controller.P_var, P_diss: controller.P_diss}
