name: faults
description: >
  Fault injection in the wipe loop (issue #11): the person demonstrates a circle until the
  robot takes over, then lets go for good; while the robot wipes alone, the F/T signal the
  controller and learners see is hit by a 100 N spike of 20 ms (t = 40 s), a dropout held for
  100 ms (t = 50 s), a stuck value for 100 ms (t = 60 s), a bias drifting 2 N/s for 1 s
  (t = 70 s) and a lag of 20 ms for 2 s (t = 80 s), and clipped at +-60 N all along; the
  tool is bumped by 30 N sideways for 0.2 s (t = 90 s); the table rises by 5 mm in 0.5 s
  (t = 100 s) and turns to another material, twice as stiff with twice the friction
  (t = 110 s). tests/faults.rs asserts the recovery after each. At t = 120 s the F/T sensor
  dies (reads zero until the end): the robot must not go on pressing blind, and the
  supervisor's contact watchdog (contact_timeout) lifts it off into its safe stop (mode 3).
rate: 1000                 # Hz
duration: 132.0            # s

blocks:
  # --- plant: the surface, the arm with its contact, the wrist F/T sensor, the person ---
  surface:
    kind: surface
    params:
      point: [0.55, 0.0, 0.30]        # p_t, known to the robot (Fig. 1)
      normal: [0.0, 0.0, -1.0]        # horizontal table: the normal along a base axis
      schedule:
        - {from: 100.0, to: 100.5, translate: [0.0, 0.0, 0.005]}   # the table rises by 5 mm
        - {at: 110.0, stiffness: 40000.0, friction: 0.4}          # another material
  # An external wrench on the tool: a 30 N sideways bump for 0.2 s (a spike on zero).
  no_wrench:
    kind: constant
    params: {value: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], type: vec6}
  bump:
    kind: spike
    params: {type: vec6, intervals: [[90.0, 90.2]], amplitude: [0.0, 30.0, 0.0, 0.0, 0.0, 0.0]}
    inputs: {u: no_wrench.y}
  robot:
    kind: robot
    params:
      urdf: ../../robots/kuka_lwr4plus.urdf
    inputs: {tau: controller.tau, F_h: operator.F_h, T_h: operator.T_h, normal: surface.normal, point: surface.point, material: surface.material, disturbance: bump.y}
  ft:
    kind: ft_sensor
    inputs: {F_contact: robot.F_contact}
  # The faults, in series on the measured force F_c (vec3, N): every consumer reads fault.y.
  lag:
    kind: delay_ticks
    params: {type: vec3, n: 20, intervals: [[80.0, 82.0]]}   # 20 ms late for 2 s, one tick otherwise
    inputs: {u: ft.F_c}
  spike:
    kind: spike
    params: {type: vec3, intervals: [[40.0, 40.02]], amplitude: [0.0, 0.0, 100.0]}
    inputs: {u: lag.y}
  dropout:
    kind: dropout
    params: {type: vec3, intervals: [[50.0, 50.1]], mode: hold}
    inputs: {u: spike.y}
  stuck:
    kind: stuck
    params: {type: vec3, intervals: [[60.0, 60.1]]}
    inputs: {u: dropout.y}
  bias:
    kind: bias_drift
    params: {type: vec3, at: 70.0, until: 71.0, b0: 0.0, rate: [0.0, 0.0, 2.0]}
    inputs: {u: stuck.y}
  dead:
    kind: dropout
    params: {type: vec3, intervals: [[120.0, 1.0e9]], mode: zero}   # the sensor dies for good
    inputs: {u: bias.y}
  fault:
    kind: clip
    params: {type: vec3, lo: -60.0, hi: 60.0}
    inputs: {u: dead.y}
  operator:
    kind: operator
    params:
      script:
        - do: approach
        - {do: demonstrate, pattern: circle, size: 0.08, period: 3.0, force: 10.0, until_kappa: 0.99, hold_time: 1.0, max_duration: 45.0}
        - {do: let_go, duration: 200.0}
    inputs: {p: robot.p, v: robot.v, F_c: fault.y, kappa: kappa.kappa, normal: surface.normal, point: surface.point, quat: robot.quat, w: robot.w}

  # --- estimation: F_h, the surface normal, the automation level ---
  observer:
    kind: momentum_observer
    params: {friction: 0.5}           # the robot's joint_damping, known to the model
    inputs: {tau: robot.tau_applied, qdot: robot.qdot, M: robot.M, ctqd: robot.ctqd, J: robot.J, F_c: fault.y}
  normal:
    kind: normal_estimator
    params: {debounce: 0.8}           # contact confirmed over 0.8 s: n_c(0) from the settled force
    inputs: {v: robot.v, F_c: fault.y, kappa: kappa.kappa}
  kappa:
    kind: automation_level
    inputs: {p_d: supervisor.p_ref, p: robot.p, F_h: observer.F_h, R: normal.R, pause: supervisor.hold, Omega: frequency.Omega, F_d: force.F_d, p_bar: frequency.p_bar}

  # --- learning: oscillators, fundamental frequency, periodic DMP, force profile ---
  oscillators:
    kind: afo_bank
    inputs: {p: robot.p, kappa: kappa.kappa, hold: supervisor.hold}
  frequency:
    kind: frequency_extractor
    inputs: {p: robot.p, omega: oscillators.omega, kappa: kappa.kappa, hold: supervisor.hold}
  dmp:
    kind: periodic_dmp
    # Kernel width h = 5 N. The block's default, 10 N, fits a circle more tightly, but its
    # narrow kernels leave a ripple at N Omega / 2 pi (about 10 Hz here) that shakes the
    # normal force by 1.3 N RMS; 5 N gives 0.8 N RMS. 2.5 N (0.6 N RMS) fits the figure-8
    # too loosely for kappa to rise within 6 of its periods.
    params: {h: 150.0}
    inputs: {Omega: frequency.Omega, p: robot.p, g: oscillators.alpha0, kappa: kappa.kappa, hold: supervisor.hold}
  force:
    kind: force_rbf
    params: {h: 150.0}                # same bases as the DMP
    inputs: {Phi: dmp.Phi, F_c: fault.y, kappa: kappa.kappa, hold: supervisor.hold}
  rotation:
    kind: task_rotation
    inputs: {R_rel: normal.R_rel, point: surface.point, p_d: dmp.p_d, v_d: dmp.v_d, F_d: force.F_d}

  # --- control: pause mode, hybrid force/position controller, energy tank ---
  supervisor:
    kind: task_supervisor
    # contact lost for more than 3 s while running: the safe stop (the 20 ms spike loses it ~1.6 s)
    params: {lift: 0.10, contact_timeout: 3.0}
    inputs: {pause: operator.pause, contact: normal.contact, p: robot.p, n_c: normal.n_c, p_d: rotation.p_d, v_d: rotation.v_d, F_d: rotation.F_d, F_c: ft.F_c}
  controller:
    kind: hybrid_controller
    inputs:
      kappa: kappa.kappa
      p_ref: supervisor.p_ref
      v_ref: supervisor.v_ref
      F_ref: supervisor.F_ref
      n_c: normal.n_c
      R: normal.R
      F_c: fault.y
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

record:
  - {signal: robot.p, every: 10}
  - {signal: robot.quat, every: 10}
  - {signal: robot.limit, every: 10}
  - {signal: robot.F_contact, every: 10}
  - {signal: bump.y, every: 10}
  - {signal: surface.material, every: 10}
  - {signal: oscillators.omega, every: 10}
  - {signal: frequency.Omega, every: 10}
  - {signal: kappa.kappa, every: 10}
  - {signal: normal.n_c, every: 10}
  - {signal: normal.contact, every: 10}
  - {signal: surface.normal, every: 10}
  - {signal: surface.point, every: 10}
  - {signal: operator.F_h, every: 10}
  - {signal: operator.phase, every: 10}
  - {signal: operator.target, every: 10}
  - {signal: operator.pause, every: 10}
  - {signal: observer.F_h, every: 10}
  - {signal: ft.F_c, every: 10}
  - {signal: fault.y, every: 10}
  - {signal: force.F_d, every: 10}
  - {signal: dmp.p_d, every: 10}
  - {signal: dmp.Phi, every: 10}
  - {signal: rotation.p_d, every: 10}
  - {signal: rotation.F_d, every: 10}
  - {signal: supervisor.mode, every: 10}
  - {signal: supervisor.p_ref, every: 10}
  - {signal: controller.F_e, every: 10}
  - {signal: tank.T, every: 10}
