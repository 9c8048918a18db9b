name: wipe
description: >
  Experiment 1 of the paper (Section III, Fig. 4). A person demonstrates a circle on a
  horizontal surface until the robot takes over; the robot wipes on its own; the person
  grabs the robot and demonstrates a figure-8; the robot takes over; the person pauses the
  task, the surface is rotated by 40 degrees about an axis through p_t, the task is resumed,
  and the robot finds the surface and wipes the learned figure-8 on the rotated surface.
  The paper's Fig. 2 is one subsystem block (diagrams/fig2.yaml); docs/fig2-wiring.md has
  the port contract.
rate: 1000                 # Hz, as the paper's KUKA LWR4+ control loop
duration: 125.0            # s

blocks:
  # --- the surface and the person ---
  surface:
    kind: surface
    params:
      point: [0.55, 0.0, 0.30]        # p_t, known to the robot (Fig. 1)
      normal: [0.0, 0.0, -1.0]        # horizontal table: the normal along a base axis
      schedule:
        - {at: 82.0, axis: [1.0, 0.0, 0.0], angle_deg: 40.0}   # rotated during the pause
  operator:
    kind: operator
    params:
      script:
        - do: approach
        - {do: demonstrate, pattern: circle, size: 0.08, period: 3.0, force: 10.0, until_kappa: 0.99, hold_time: 1.0, max_duration: 45.0}
        - {do: let_go, duration: 6.0}
        - {do: grab, force: 40.0}
        - {do: demonstrate, pattern: figure8, size: [0.10, 0.08], period: 4.0, force: 10.0, until_kappa: 0.99, hold_time: 1.0, max_duration: 45.0}
        - {do: let_go, until: 78.0}
        - {do: pause, duration: 10.0}
        - do: resume
        - {do: let_go, duration: 60.0}
    inputs: {p: fig2.p, v: fig2.v, F_c: fig2.F_c, kappa: fig2.kappa, normal: surface.normal, point: surface.point, quat: fig2.quat, w: fig2.w}

  # --- the paper's Fig. 2: learning, estimation, control and the arm (diagrams/fig2.yaml) ---
  fig2:
    kind: subsystem
    file: fig2.yaml
    # Kernel width h = 5 N. The block's default, 10 N, fits a circle more tightly, but its
    # narrow kernels leave a ripple at N Omega / 2 pi (about 10 Hz here) that shakes the
    # normal force by 1.3 N RMS; 5 N gives 0.8 N RMS. 2.5 N (0.6 N RMS) fits the figure-8
    # too loosely for kappa to rise within 6 of its periods.
    params: {h: 150.0}
    inputs: {F_h: operator.F_h, T_h: operator.T_h, pause: operator.pause, normal: surface.normal, point: surface.point, material: surface.material}

record:
  - {signal: robot.p, every: 10}
  - {signal: robot.v, every: 10}           # read back by diagrams/examples/learn_from_recording.yaml
  - {signal: robot.quat, every: 10}
  - {signal: robot.limit, every: 10}
  - {signal: oscillators.omega, every: 10}
  - {signal: frequency.Omega, every: 10}
  - {signal: frequency.omega_used, every: 10}   # the omega_i eq. (9) takes (their means over a period)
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
  - {signal: robot.F_contact, every: 10}  # the true contact force (the sweep's criteria judge it)
  - {signal: force.F_d, every: 10}
  - {signal: dmp.p_d, every: 10}
  - {signal: dmp.Phi, every: 10}
  - {signal: rotation.p_d, every: 10}
  - {signal: rotation.F_d, every: 10}
  - {signal: supervisor.mode, every: 10}
  - {signal: supervisor.hold, every: 10}   # read back by diagrams/examples/learn_from_recording.yaml
  - {signal: supervisor.p_ref, every: 10}
  - {signal: controller.F_e, every: 10}
  - {signal: tank.T, every: 10}

# What `pa-graph run` reports, computed during the run (README, "Metrics and checks"). The
# checks are the thresholds of tests/wipe.rs where a metric can express them. The person's
# phase (operator.phase): 0 approach, 1 demonstrate, 2 let go, 3 pause; the script pauses at 78 s.
metrics:
  takeover_circle: {time_between: {from: "operator.phase == 1", to: "kappa.kappa >= 0.99"}}        # within 8 periods of 3 s
  kappa_drop_at_grab: {time_between: {from: "operator.phase == 1", to: "kappa.kappa <= 0.1"}, occurrence: 2}
  takeover_figure8: {time_between: {from: "operator.phase == 1", to: "kappa.kappa >= 0.99"}, occurrence: 2}  # within 6 periods of 4 s
  t_kappa_1: {first_time: "kappa.kappa >= 1"}
  Omega_final: {final: frequency.Omega, unit: rad/s}
  Omega_error_figure8: {final: "abs(frequency.Omega / 1.5707963267948966 - 1)"}                     # against 2 pi / 4 s
  force_error_alone: {rms: "dot(rotation.F_d + ft.F_c, surface.normal)", when: "operator.phase == 2 && normal.contact && supervisor.mode == 0", before: 78.0, unit: N}
  force_error_running: {rms: "dot(rotation.F_d + ft.F_c, surface.normal)", when: "kappa.kappa >= 1 && normal.contact && supervisor.mode == 0", unit: N}
  kappa_min_after_pause: {min: kappa.kappa, after: 78.0}
  normal_error_final: {final: "angle_deg(normal.n_c, surface.normal)", unit: deg}
  normal_error_rotated: {max: "angle_deg(normal.n_c, surface.normal)", when: "normal.contact && supervisor.mode == 0", after: 100.0, unit: deg}
  plane_error_rotated: {rms: "dot(robot.p - surface.point, surface.normal)", when: "normal.contact && supervisor.mode == 0", after: 100.0, unit: m}
  F_h_error: {rms: "norm(observer.F_h - operator.F_h)", unit: N}
checks:
  - {metric: takeover_circle, max: 24.0}
  - {metric: kappa_drop_at_grab, max: 1.0}
  - {metric: takeover_figure8, max: 24.0}
  - {metric: Omega_error_figure8, max: 0.03}
  - {metric: force_error_alone, max: 1.0}
  - {metric: kappa_min_after_pause, min: 0.99}
  - {metric: normal_error_rotated, max: 2.0}
  - {metric: plane_error_rotated, max: 0.002}
  - {metric: F_h_error, max: 1.0}

# Foxglove 3D (src/foxglove): the arm's link frames on /tf, the surface and the F/T force on
# /scene, the URDF on /robot_description, 50 times per simulated second. Open the recording
# with docs/foxglove/wipe-layout.json.
foxglove:
  every: 20
  robot: robot
  surface: surface
  force: ft.F_c

plots:
  - file: fig4
    title: "Experiment 1 (the paper's Fig. 4)"
    panels:
      - {title: "a) x: learned p_d (dashed) over the position p", y: "m", ylim: [0.4, 0.7], series: ["/robot/p[0]", {signal: "/rotation/p_d[0]", style: dashed}]}
      - {title: "a) y", y: "m", ylim: [-0.1, 0.1], series: ["/robot/p[1]", {signal: "/rotation/p_d[1]", style: dashed}]}
      - {title: "a) z", y: "m", ylim: [0.2, 0.45], series: ["/robot/p[2]", {signal: "/rotation/p_d[2]", style: dashed}]}
      - {title: "b) omega per axis and the fundamental Omega", y: "rad/s", series: ["/oscillators/omega", "/frequency/Omega"]}
      - {title: "c) automation level", y: "kappa", series: ["/kappa/kappa"]}
      - {title: "d) normal: estimated n_c and true (dashed)", series: ["/normal/n_c", {signal: /surface/normal, label: "true", style: dashed}]}
      - {title: "e) operator force norm: estimated and true (dashed)", y: "N", series: ["norm(/observer/F_h)", {signal: "norm(/operator/F_h)", label: "|F_h| true", style: dashed}]}
  - file: fig4_path
    kind: xy
    title: "Experiment 1: tool path seen from above (x-y)"
    t: [0.01, null]          # from the second sample: /rotation/p_d is 0 at t = 0 (a line from (0, 0))
    x_label: "x (m)"
    y_label: "y (m)"
    series: [/robot/p, {signal: /rotation/p_d, style: dashed}]
