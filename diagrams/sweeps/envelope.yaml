# The method over the envelope of issue #9: surfaces, patterns, sizes, periods, forces, pause
# rotations, gradual rotations, sensor noise and tremor with several seeds, and people who
# hold still, let go early or grab hard. Every scenario is diagrams/wipe.yaml (or
# rotating_surface.yaml) with `--set` overrides only, judged by the paper's claims with the
# thresholds of tests/wipe.rs and tests/rotating_surface.rs (src/commands/sweep/probe.rs
# lists the metrics; the first demonstration's periods count from the person's first motion,
# after any hold). Run: pa-graph sweep diagrams/sweeps/envelope.yaml
name: envelope
diagram: ../wipe.yaml
duration: 60.0

vars:
  # the end of a demonstration: kappa >= 0.99 held 1 s, at most 45 s (as tests/variants.rs)
  until: "until_kappa: 0.99, hold_time: 1.0, max_duration: 45.0"
  alone: "{do: let_go, duration: 200.0}"
  circle: "pattern: circle, size: 0.08, period: 3.0"
  # the pause of Experiment 1, at fixed times: let go until 55 s, pause 10 s (the surface turns
  # at 59 s), resume, wipe on to the end (90 s)
  pause: "{do: let_go, until: 55.0}, {do: pause, duration: 10.0}, {do: resume}, {alone}"

criteria:
  # Experiment 1's first part (tests/wipe.rs, tests/variants.rs)
  first_demo:
    - {metric: periods_to_kappa99, max: 8}
    - {metric: omega_err_pct, max: 3}
    - {metric: alone_s, min: 5}
    # the robot alone against the tool's demonstrated path (robot.p, what the DMP learned), not
    # the simulated person's intended path, which its hand lags by up to 4.7 mm on fast or far
    # patterns (path_target_mm and demo_lag_mm report both; src/commands/sweep/probe.rs)
    - {metric: path_mm, max: 5}
    - {metric: force_rms, max: 1}
    - {metric: force_mean_diff, max: 1}
    - {metric: fh_err, max: 1}
    # no takeover before anything is demonstrated (kappa risen during the approach)
    - {metric: kappa_before_demo, max: 0.5}
  # the arm never at a torque, velocity or position limit (issue #9, class 7)
  posture:
    - {metric: limit_hits, max: 0}
  # Experiment 1 after the pause and the rotation (tests/wipe.rs)
  pause:
    - {metric: normal_err_1s, max: 2}
    - {metric: plane_mm, max: 2}
    - {metric: kappa_min_pause, min: 0.99}
  # Experiment 1's grab and second pattern (tests/wipe.rs; issue #9: within 4 periods, not 6)
  grab:
    - {metric: grab_drop_s, max: 1}
    - {metric: periods2_to_kappa99, max: 4}
    - {metric: omega2_err_pct, max: 3}
  # Experiment 2 (tests/rotating_surface.rs), from the takeover on
  turning:
    - {metric: periods_to_kappa99, max: 8}
    - {metric: normal_err_auto, max: 3}
    - {metric: contact_losses, max: 0}
    - {metric: press_min, min: 1}
    - {metric: force_rms_auto, max: 2}
    - {metric: depth_mm, max: 2}
    - {metric: kappa_min_auto, min: 0.99}

groups:
  # --- the paper's two experiments, as shipped ---
  - class: experiments
    name: "wipe"
    duration: 125.0
    period: 3.0
    period2: 4.0
    criteria: [first_demo, grab, pause, posture]
  - class: experiments
    name: "rotating_surface"
    diagram: ../rotating_surface.yaml
    duration: 75.0
    period: 3.0
    criteria: [turning, posture]

  # --- demonstration surface: tilted 10-30 deg about x, y and the diagonal ---
  - class: tilt
    name: "tilt_{axis}_{deg}"
    period: 3.0
    criteria: [first_demo, posture]
    cases:
      - {axis: x, deg: 10, n: "[0, 0.17365, -0.98481]"}
      - {axis: x, deg: 20, n: "[0, 0.34202, -0.93969]"}
      - {axis: x, deg: 30, n: "[0, 0.5, -0.86603]"}
      - {axis: y, deg: 10, n: "[-0.17365, 0, -0.98481]"}
      - {axis: y, deg: 20, n: "[-0.34202, 0, -0.93969]"}
      - {axis: y, deg: 30, n: "[-0.5, 0, -0.86603]"}
      - {axis: xy, deg: 15, n: "[-0.18301, 0.18301, -0.96593]"}
      - {axis: xy, deg: 30, n: "[-0.35355, 0.35355, -0.86603]"}
      - {axis: ny, deg: 25, n: "[0.42262, 0, -0.90631]"}
    set:
      - "surface.normal={n}"
      - "operator.script=[{do: approach}, {do: demonstrate, {circle}, force: 10.0, {until}}, {alone}]"

  # --- vertical surfaces (windows, doors) facing x or y, and other points and heights ---
  - class: placement
    name: "{where}_{P}"
    period: "{T}"
    duration: 65.0
    criteria: [first_demo, posture]
    cases:
      - {where: window_x, P: circle, S: "0.08", T: 4.0, n: "[1, 0, 0]", pt: "[0.70, 0.0, 0.45]"}
      - {where: window_x, P: figure8, S: "[0.10, 0.08]", T: 4.0, n: "[1, 0, 0]", pt: "[0.70, 0.0, 0.45]"}
      - {where: door_y, P: circle, S: "0.08", T: 4.0, n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]"}
      - {where: door_y, P: ellipse, S: "[0.10, 0.06]", T: 3.0, n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]"}
      - {where: table_low, P: circle, S: "0.08", T: 3.0, n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]"}
      # The far, low table first shipped at p_t = (0.68, 0.10, 0.25) is out of reach: with the tool
      # normal to the table (down) the ellipse's far end (x = 0.78) puts the wrist 0.80 m from the
      # shoulder, beyond the LWR's 0.79 m (upper arm 0.40 + forearm 0.39), so no posture exists
      # (tests/reach.rs searches them with the joint limits; main: joint 6 at -120 deg, 79 limit
      # hits, Omega 75 %). 0.67 m is the farthest centre (1 cm steps) where every point of the
      # ellipse has a posture within the limits; there the elbow is 0.12 rad from straight and the
      # arm heavy along x (the person pushes 8.6 N RMS to guide it, 4.2 N at x = 0.55, up to 25 N
      # at the far end). Its kappa dips during the final hold, which moved the DMP's anchor by 5 mm
      # while the oscillators' phases stood still at kappa = 1 (path 6.1 mm); the DMP's anchor
      # held fixes it (README: deviations, periodic_dmp.latch_g).
      - {where: table_far, P: ellipse, S: "[0.10, 0.05]", T: 3.0, n: "[0, 0, -1]", pt: "[0.67, 0.10, 0.25]"}
    set:
      - "surface.normal={n}"
      - "surface.point={pt}"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: 10.0, {until}}, {alone}]"

  # A high table: the top at 0.50 m is above the robot's default start (tip at 0.35 m), so the arm
  # starts with the tip 5 cm above the table at (0.55, 0, 0.55), tool down (robot.q0 from the IK,
  # checked by tests/reach.rs). Started under it, the approach pulled the tool up through the 5 cm
  # plate from below: 917 N at t = 5.01 s, 4 limit hits, the observer read a 633 N F_h (fh_err
  # 12.8 N RMS).
  - class: placement
    name: "{where}_{P}"
    period: "{T}"
    duration: 65.0
    criteria: [first_demo, posture]
    cases:
      - {where: table_high, P: circle, S: "0.08", T: 3.0, n: "[0, 0, -1]", pt: "[0.45, -0.15, 0.50]"}
    set:
      - "surface.normal={n}"
      - "surface.point={pt}"
      - "robot.q0=[0.0, -0.430965667933, 0.0, 0.948734082958, 0.0, -1.761892902695, 0.0]"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: 10.0, {until}}, {alone}]"

  # --- patterns and sizes 3-12 cm ---
  - class: pattern
    name: "{P}_{tag}"
    period: 3.0
    criteria: [first_demo, posture]
    cases:
      - {P: circle, tag: 3cm, S: "0.03"}
      - {P: circle, tag: 5cm, S: "0.05"}
      - {P: circle, tag: 12cm, S: "0.12"}
      - {P: ellipse, tag: 3cm, S: "[0.05, 0.03]"}
      - {P: ellipse, tag: 12cm, S: "[0.12, 0.06]"}
      - {P: figure8, tag: 3cm, S: "[0.04, 0.03]"}
      - {P: figure8, tag: 8cm, S: "[0.10, 0.08]"}
      - {P: figure8, tag: 12cm, S: "[0.12, 0.10]"}
    set:
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: 3.0, force: 10.0, {until}}, {alone}]"

  # --- periods 2-6 s ---
  - class: period
    name: "{P}_T{T}"
    period: "{T}"
    duration: 70.0
    criteria: [first_demo, posture]
    cases:
      - {P: circle, S: "0.08", T: 2.0}
      - {P: circle, S: "0.08", T: 2.5}
      - {P: circle, S: "0.08", T: 4.0}
      - {P: circle, S: "0.08", T: 5.0}
      - {P: circle, S: "0.08", T: 6.0}
      - {P: figure8, S: "[0.10, 0.08]", T: 2.5}
      - {P: figure8, S: "[0.10, 0.08]", T: 5.0}
      - {P: ellipse, S: "[0.10, 0.05]", T: 6.0}
    set:
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: 10.0, {until}}, {alone}]"

  # --- demonstrated forces 2-20 N ---
  - class: force
    name: "{P}_{F}N"
    period: 3.0
    criteria: [first_demo, posture]
    cases:
      - {P: circle, S: "0.08", F: 2.0}
      - {P: circle, S: "0.08", F: 5.0}
      - {P: circle, S: "0.08", F: 15.0}
      - {P: circle, S: "0.08", F: 20.0}
      - {P: figure8, S: "[0.10, 0.08]", F: 2.0}
    set:
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: 3.0, force: {F}, {until}}, {alone}]"

  # --- pause, rotation by up to 40 deg about an axis through p_t, resume ---
  - class: pause_rotation
    name: "pause_{P}_{F}N_{tag}"
    period: "{T}"
    duration: 90.0
    criteria: [first_demo, pause, posture]
    cases:
      - {P: circle, S: "0.08", T: 3.0, F: 10.0, tag: x40, axis: "[1, 0, 0]", deg: 40}
      - {P: circle, S: "0.08", T: 3.0, F: 10.0, tag: y40, axis: "[0, 1, 0]", deg: 40}
      - {P: circle, S: "0.08", T: 3.0, F: 10.0, tag: ym25, axis: "[0, 1, 0]", deg: -25}
      - {P: circle, S: "0.08", T: 3.0, F: 10.0, tag: xy30, axis: "[1, 1, 0]", deg: 30}
      - {P: circle, S: "0.08", T: 3.0, F: 10.0, tag: xz40, axis: "[1, 0, 1]", deg: 40}
      - {P: figure8, S: "[0.10, 0.08]", T: 4.0, F: 10.0, tag: x40, axis: "[1, 0, 0]", deg: 40}
      - {P: figure8, S: "[0.10, 0.08]", T: 4.0, F: 2.0, tag: x40, axis: "[1, 0, 0]", deg: 40}
      - {P: figure8, S: "[0.10, 0.08]", T: 5.0, F: 10.0, tag: xm30, axis: "[1, 0, 0]", deg: -30}
    set:
      - "surface.schedule=[{at: 59.0, axis: {axis}, angle_deg: {deg}}]"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, {until}}, {pause}]"

  # --- gradual rotations up to 2 deg/s while the robot wipes alone (Experiment 2) ---
  - class: turning
    name: "turn_{tag}"
    diagram: ../rotating_surface.yaml
    period: 3.0
    duration: "{end}"
    criteria: [turning, posture]
    cases:
      - {tag: x1.5, axis: "[1, 0, 0]", deg: 30, to: 55.0, end: 65.0}
      - {tag: x2, axis: "[1, 0, 0]", deg: 30, to: 50.0, end: 60.0}
      - {tag: y2, axis: "[0, 1, 0]", deg: 30, to: 50.0, end: 60.0}
      - {tag: ym2, axis: "[0, 1, 0]", deg: -30, to: 50.0, end: 60.0}
      - {tag: xy2, axis: "[1, 1, 0]", deg: 30, to: 50.0, end: 60.0}
      - {tag: y1, axis: "[0, 1, 0]", deg: 30, to: 65.0, end: 75.0}
    set:
      - "surface.schedule=[{from: 35.0, to: {to}, axis: {axis}, angle_deg: {deg}}]"

  # --- F/T noise up to 0.5 N and tremor up to 1 N, several seeds (the result must not depend on it) ---
  - class: noise
    name: "noise_{tag}_seed{seed}"
    period: 3.0
    criteria: [first_demo, posture]
    cases:
      - {tag: ft0.2, ft: 0.2, tr: 0.0, seed: 1}
      - {tag: ft0.5, ft: 0.5, tr: 0.0, seed: 1}
      - {tag: ft0.5, ft: 0.5, tr: 0.0, seed: 2}
      - {tag: ft0.5, ft: 0.5, tr: 0.0, seed: 3}
      - {tag: tremor1, ft: 0.0, tr: 1.0, seed: 1}
      - {tag: tremor1, ft: 0.0, tr: 1.0, seed: 2}
      - {tag: both, ft: 0.5, tr: 1.0, seed: 4}
    set:
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "operator.script=[{do: approach}, {do: demonstrate, {circle}, force: 10.0, {until}}, {alone}]"

  # --- noise through the pause and the 40 deg rotation (issue #9, class 2) ---
  - class: noise_pause
    name: "noise_pause_{tag}_seed{seed}"
    period: 3.0
    duration: 90.0
    criteria: [first_demo, pause, posture]
    cases:
      - {tag: ft0.3, ft: 0.3, tr: 0.0, seed: 1}
      - {tag: ft0.5, ft: 0.5, tr: 0.0, seed: 2}
      - {tag: tremor1, ft: 0.0, tr: 1.0, seed: 3}
    set:
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "surface.schedule=[{at: 59.0, axis: [1, 0, 0], angle_deg: 40}]"
      - "operator.script=[{do: approach}, {do: demonstrate, {circle}, force: 10.0, {until}}, {pause}]"

  # --- people: holding still first, letting go early (kappa 0.5-0.9) ---
  - class: person
    name: "hold_still_{s}s"
    period: 3.0
    duration: 70.0
    criteria: [first_demo, posture]
    cases:
      - {s: 3.0}
      - {s: 6.0}
    set:
      - "operator.script=[{do: approach}, {do: grab, force: 1.0, duration: {s}}, {do: demonstrate, {circle}, force: 10.0, {until}}, {alone}]"
  - class: person
    name: "let_go_at_kappa{k}"
    period: 3.0
    criteria: [first_demo, posture]
    cases:
      - {k: 0.5}
      - {k: 0.7}
      - {k: 0.9}
    set:
      - "operator.script=[{do: approach}, {do: demonstrate, {circle}, force: 10.0, until_kappa: {k}, hold_time: 0.5, max_duration: 45.0}, {alone}]"

  # --- a grab (40 N as the paper, or hard: 60 N) and a new pattern taken over within 4 of its periods ---
  - class: grab
    name: "grab{G}_{P}_T{T2}"
    period: 3.0
    period2: "{T2}"
    duration: 85.0
    criteria: [first_demo, grab, posture]
    cases:
      - {G: 40, P: figure8, S: "[0.10, 0.08]", T2: 4.0}
      - {G: 60, P: figure8, S: "[0.10, 0.08]", T2: 4.0}
      - {G: 60, P: figure8, S: "[0.10, 0.08]", T2: 3.0}
      - {G: 40, P: figure8, S: "[0.08, 0.06]", T2: 5.0}
      - {G: 60, P: ellipse, S: "[0.10, 0.05]", T2: 3.5}
    set:
      - "surface.schedule=[]"   # wipe.yaml turns the surface at 82 s (its pause); no pause here
      - "operator.script=[{do: approach}, {do: demonstrate, {circle}, force: 10.0, {until}}, {do: let_go, duration: 6.0}, {do: grab, force: {G}}, {do: demonstrate, pattern: {P}, size: {S}, period: {T2}, force: 10.0, {until}}, {alone}]"

  # --- small: the envelope's smallest patterns (3 cm) at its slowest periods, whose axes' variance
  # is about the paper's eq. (9) threshold p0 = 1e-4 m^2 itself (found by a corner sweep: a 3 x 3 cm
  # figure-8 at 5 s froze Omega 22 % off, at 6 s 229 %, eq. (9) flipping to the y axis' double
  # frequency; README: deviations) ---
  - class: small
    name: "small_{tag}"
    period: "{T}"
    duration: 70.0
    criteria: [first_demo, posture]
    cases:
      - {tag: figure8_3x3cm_T4, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.03, 0.03]", T: 4.0, F: 8.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: figure8_3x3cm_T5, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.03, 0.03]", T: 5.0, F: 8.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: figure8_3x3cm_T6, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.03, 0.03]", T: 6.0, F: 8.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: figure8_3x2.4cm_T6, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.03, 0.024]", T: 6.0, F: 8.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: window_x_figure8_3x3cm_T5, n: "[1, 0, 0]", pt: "[0.70, 0.0, 0.45]", P: figure8, S: "[0.03, 0.03]", T: 5.0, F: 8.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: tilt_x20_figure8_3x3cm_T6, n: "[0, 0.34202, -0.93969]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.03, 0.03]", T: 6.0, F: 8.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: figure8_3x3cm_T5_noise_seed3, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.03, 0.03]", T: 5.0, F: 8.0, ft: 0.5, tr: 1.0, seed: 3}
      - {tag: circle3cm_T6, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: circle, S: "0.03", T: 6.0, F: 8.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: ellipse3x2cm_T6, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: ellipse, S: "[0.03, 0.02]", T: 6.0, F: 8.0, ft: 0.0, tr: 0.0, seed: 1}
    set:
      - "surface.normal={n}"
      - "surface.point={pt}"
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, {until}}, {alone}]"
  # a hard grab (60 N) from them, then Experiment 1's 8 x 6 cm figure-8 at 3 s
  - class: small
    name: "small_grab60_{tag}"
    period: "{T}"
    period2: "3.0"
    duration: 100.0
    criteria: [grab, posture]
    cases:
      - {tag: figure8_3x2.4cm_T6, P: figure8, S: "[0.03, 0.024]", T: 6.0}
      - {tag: circle3cm_T6, P: circle, S: "0.03", T: 6.0}
      - {tag: figure8_3x2.4cm_T2, P: figure8, S: "[0.03, 0.024]", T: 2.0}
    set:
      - "surface.schedule=[]"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: 8.0, {until}}, {do: let_go, duration: 6.0}, {do: grab, force: 60}, {do: demonstrate, pattern: figure8, size: [0.08, 0.06], period: 3.0, force: 8.0, {until}}, {alone}]"

  # --- crossed: the factors above two or three at a time, at values none of the groups above
  # uses (other seeds, sizes, periods, forces, axes), so that a fix that only holds where it was
  # measured shows here ---
  - class: crossed
    name: "cross_{tag}"
    period: "{T}"
    duration: 70.0
    criteria: [first_demo, posture]
    cases:
      - {tag: tilt_x20_figure8_5N, n: "[0, 0.34202, -0.93969]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.10, 0.08]", T: 4.0, F: 5.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: tilt_xy30_ellipse12_T5, n: "[-0.35355, 0.35355, -0.86603]", pt: "[0.55, 0.0, 0.30]", P: ellipse, S: "[0.12, 0.06]", T: 5.0, F: 10.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: tilt_ny20_circle6_noise_seed21, n: "[0.34202, 0, -0.93969]", pt: "[0.55, 0.0, 0.30]", P: circle, S: "0.06", T: 3.5, F: 8.0, ft: 0.4, tr: 0.5, seed: 21}
      - {tag: window_x_ellipse_noise_seed7, n: "[1, 0, 0]", pt: "[0.70, 0.0, 0.45]", P: ellipse, S: "[0.10, 0.06]", T: 3.0, F: 10.0, ft: 0.5, tr: 0.0, seed: 7}
      - {tag: window_x_figure8_2N_T5, n: "[1, 0, 0]", pt: "[0.70, 0.0, 0.45]", P: figure8, S: "[0.10, 0.08]", T: 5.0, F: 2.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: door_y_figure8_15N_T3, n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]", P: figure8, S: "[0.10, 0.08]", T: 3.0, F: 15.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: door_y_circle10_tremor_seed9, n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]", P: circle, S: "0.10", T: 4.0, F: 10.0, ft: 0.0, tr: 1.0, seed: 9}
      - {tag: table_low_figure8_T5, n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: figure8, S: "[0.10, 0.08]", T: 5.0, F: 10.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: circle12_T2, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: circle, S: "0.12", T: 2.0, F: 10.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: figure8_3cm_T6, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.04, 0.03]", T: 6.0, F: 10.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: ellipse3cm_T2, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: ellipse, S: "[0.05, 0.03]", T: 2.0, F: 10.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: circle5_T6_2N, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: circle, S: "0.05", T: 6.0, F: 2.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: figure8_T2.5_20N, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.10, 0.08]", T: 2.5, F: 20.0, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: ellipse_T5_2N_noise_seed5, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: ellipse, S: "[0.10, 0.05]", T: 5.0, F: 2.0, ft: 0.3, tr: 0.0, seed: 5}
      - {tag: figure8_noise_seed11, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.10, 0.08]", T: 4.0, F: 10.0, ft: 0.5, tr: 1.0, seed: 11}
      - {tag: figure8_noise_seed12, n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.10, 0.08]", T: 4.0, F: 10.0, ft: 0.5, tr: 1.0, seed: 12}
    set:
      - "surface.normal={n}"
      - "surface.point={pt}"
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, {until}}, {alone}]"
  - class: crossed
    name: "cross_pause_{tag}"
    period: "{T}"
    duration: 90.0
    criteria: [first_demo, pause, posture]
    cases:
      - {tag: ellipse_5N_ym30_noise_seed5, n: "[0, 0, -1]", P: ellipse, S: "[0.10, 0.05]", T: 3.5, F: 5.0, axis: "[0, 1, 0]", deg: -30, ft: 0.3, tr: 0.0, seed: 5}
      - {tag: figure8_T3_15N_xy40, n: "[0, 0, -1]", P: figure8, S: "[0.10, 0.08]", T: 3.0, F: 15.0, axis: "[1, 1, 0]", deg: 40, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: circle12_yz35_tremor_seed9, n: "[0, 0, -1]", P: circle, S: "0.12", T: 3.0, F: 10.0, axis: "[0, 1, 1]", deg: 35, ft: 0.0, tr: 1.0, seed: 9}
      - {tag: tilt_x20_circle_x20, n: "[0, 0.34202, -0.93969]", P: circle, S: "0.08", T: 3.0, F: 10.0, axis: "[1, 0, 0]", deg: 20, ft: 0.0, tr: 0.0, seed: 1}
      - {tag: circle3_5N_diag30, n: "[0, 0, -1]", P: circle, S: "0.03", T: 3.0, F: 5.0, axis: "[1, -1, 1]", deg: 30, ft: 0.0, tr: 0.0, seed: 1}
    set:
      - "surface.normal={n}"
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "surface.schedule=[{at: 59.0, axis: {axis}, angle_deg: {deg}}]"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, {until}}, {pause}]"
  - class: crossed
    name: "cross_turn_{tag}"
    diagram: ../rotating_surface.yaml
    period: 3.0
    duration: 60.0
    criteria: [turning, posture]
    cases:
      - {tag: xmy2, axis: "[1, -1, 0]", deg: 30, ft: 0.0, seed: 1}
      - {tag: ym1.5_noise_seed8, axis: "[0, 1, 0]", deg: -22.5, ft: 0.3, seed: 8}
    set:
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "surface.schedule=[{from: 35.0, to: 50.0, axis: {axis}, angle_deg: {deg}}]"
  - class: crossed
    name: "cross_grab{G}_{tag}"
    period: 3.0
    period2: "{T2}"
    duration: 85.0
    criteria: [first_demo, grab, posture]
    cases:
      - {G: 50, tag: circle_T2.5, P: circle, S: "0.08", T2: 2.5, ft: 0.0, seed: 1}
      - {G: 40, tag: ellipse12_T5, P: ellipse, S: "[0.12, 0.06]", T2: 5.0, ft: 0.0, seed: 1}
      - {G: 60, tag: figure8_12cm_T3.5, P: figure8, S: "[0.12, 0.10]", T2: 3.5, ft: 0.0, seed: 1}
      - {G: 40, tag: figure8_T4_noise_seed13, P: figure8, S: "[0.10, 0.08]", T2: 4.0, ft: 0.5, seed: 13}
    set:
      - "surface.schedule=[]"
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.script=[{do: approach}, {do: demonstrate, {circle}, force: 10.0, {until}}, {do: let_go, duration: 6.0}, {do: grab, force: {G}}, {do: demonstrate, pattern: {P}, size: {S}, period: {T2}, force: 10.0, {until}}, {alone}]"
  - class: crossed
    name: "cross_person_{tag}"
    period: "{T}"
    duration: 80.0
    criteria: [first_demo, posture]
    cases:
      - {tag: hold_still_10s_figure8, P: figure8, S: "[0.10, 0.08]", T: 4.0, pre: "{do: grab, force: 1.0, duration: 10.0}, ", k: 0.99, h: 1.0}
      - {tag: let_go_at_kappa0.6_ellipse_T4, P: ellipse, S: "[0.10, 0.05]", T: 4.0, pre: "", k: 0.6, h: 0.5}
    set:
      - "operator.script=[{do: approach}, {pre}{do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: 10.0, until_kappa: {k}, hold_time: {h}, max_duration: 45.0}, {alone}]"

  # --- other surface materials: Experiment 1 whole on a stiffer, softer, more or less slippery
  # and less damped surface (the contact law's parameters, surface.rs) ---
  - class: material
    name: "material_{tag}"
    duration: 125.0
    period: 3.0
    period2: 4.0
    criteria: [first_demo, grab, pause, posture]
    cases:
      - {tag: stiffness_1e5, m: "surface.stiffness=100000"}
      # 10 000 N/m, not softer: `plane_mm` is the tool's depth under the undeformed plane, which
      # includes the surface's own deflection F / k (0.5 mm at the default 20 000 N/m and 10 N):
      # at 5 000 N/m it was 2.02 mm against the bound of 2, the material's 2 mm and not the method
      - {tag: stiffness_1e4, m: "surface.stiffness=10000"}
      - {tag: friction_0.6, m: "surface.friction=0.6"}
      - {tag: friction_0.05, m: "surface.friction=0.05"}
      - {tag: damping_20, m: "surface.damping=20"}
    set:
      - "{m}"

  # --- random: drawn from the envelope by scripts/random_envelope.py --seed 1 --n 40
  # (regenerate, do not edit by hand)
  - class: random
    name: "rnd_demo_{name}"
    period: "{T}"
    duration: 75.0
    criteria: [first_demo, posture]
    cases:
      - {n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: figure8, S: "[0.089, 0.071]", T: 5.06, F: 3.6, ft: 0.28, tr: 0.0, seed: 3440, pre: "", k: 0.99, h: 1.0, name: table_low_figure89cm_T5.06_3.6N_s3440}
      - {n: "[0.15697, 0.198, -0.96755]", pt: "[0.55, 0.0, 0.30]", P: ellipse, S: "[0.069, 0.049]", T: 2.01, F: 5.6, ft: 0.0, tr: 0.96, seed: 5201, pre: "", k: 0.99, h: 1.0, name: table_tilt15_ellipse7cm_T2.01_5.6N_s5201}
      - {n: "[0.00944, -0.0069, -0.99993]", pt: "[0.55, 0.0, 0.30]", P: circle, S: 0.115, T: 3.52, F: 3.3, ft: 0.11, tr: 0.55, seed: 8124, pre: "", k: 0.99, h: 1.0, name: table_tilt1_circle11cm_T3.52_3.3N_s8124}
      - {n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: ellipse, S: "[0.046, 0.03]", T: 3.84, F: 3.9, ft: 0.44, tr: 0.0, seed: 1639, pre: "", k: 0.99, h: 1.0, name: table_low_ellipse5cm_T3.84_3.9N_s1639}
      - {n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: figure8, S: "[0.099, 0.08]", T: 5.44, F: 2.6, ft: 0.39, tr: 0.0, seed: 6916, pre: "", k: 0.99, h: 1.0, name: table_low_figure810cm_T5.44_2.6N_s6916}
      - {n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: ellipse, S: "[0.05, 0.039]", T: 4, F: 17.5, ft: 0.44, tr: 0.0, seed: 6624, pre: "", k: 0.99, h: 1.0, name: table_low_ellipse5cm_T4_17.5N_s6624}
      - {n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]", P: figure8, S: "[0.042, 0.034]", T: 4.2, F: 10.1, ft: 0.0, tr: 0.55, seed: 8331, pre: "", k: 0.99, h: 1.0, name: door_y_figure84cm_T4.2_10.1N_s8331}
      - {n: "[0.052, -0.39297, -0.91808]", pt: "[0.55, 0.0, 0.30]", P: ellipse, S: "[0.063, 0.044]", T: 3.88, F: 4.1, ft: 0.0, tr: 0.0, seed: 9473, pre: "", k: 0.99, h: 1.0, name: table_tilt23_ellipse6cm_T3.88_4.1N_s9473}
      - {n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]", P: figure8, S: "[0.042, 0.034]", T: 4.01, F: 19.2, ft: 0.0, tr: 0.0, seed: 8984, pre: "", k: 0.99, h: 1.0, name: door_y_figure84cm_T4.01_19.2N_s8984}
      - {n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: ellipse, S: "[0.066, 0.052]", T: 4.31, F: 5.8, ft: 0.32, tr: 0.0, seed: 94, pre: "", k: 0.99, h: 1.0, name: table_low_ellipse7cm_T4.31_5.8N_s94}
      - {n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]", P: figure8, S: "[0.066, 0.053]", T: 2.52, F: 12, ft: 0.48, tr: 0.0, seed: 5976, pre: "", k: 0.99, h: 1.0, name: door_y_figure87cm_T2.52_12N_s5976}
      - {n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: figure8, S: "[0.059, 0.047]", T: 5.25, F: 5.2, ft: 0.32, tr: 0.0, seed: 5426, pre: "", k: 0.99, h: 1.0, name: table_low_figure86cm_T5.25_5.2N_s5426}
      - {n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]", P: figure8, S: "[0.032, 0.03]", T: 2.92, F: 3, ft: 0.0, tr: 0.0, seed: 9029, pre: "", k: 0.99, h: 1.0, name: door_y_figure83cm_T2.92_3N_s9029}
      - {n: "[1, 0, 0]", pt: "[0.70, 0.0, 0.45]", P: circle, S: 0.089, T: 4.69, F: 2.4, ft: 0.11, tr: 0.0, seed: 4089, pre: "", k: 0.99, h: 1.0, name: window_x_circle9cm_T4.69_2.4N_s4089}
    set:
      - "surface.normal={n}"
      - "surface.point={pt}"
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "operator.script=[{do: approach}, {pre}{do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, until_kappa: {k}, hold_time: {h}, max_duration: 45.0}, {alone}]"
  - class: random
    name: "rnd_person_{name}"
    period: "{T}"
    duration: 80.0
    criteria: [first_demo, posture]
    cases:
      - {n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: ellipse, S: "[0.05, 0.03]", T: 3.02, F: 17.9, ft: 0.0, tr: 0.0, seed: 4825, pre: "{do: grab, force: 1.0, duration: 2.9}, ", k: 0.99, h: 1.0, name: table_low_ellipse5cm_T3.02_17.9N_hold2.9s_s4825}
      - {n: "[1, 0, 0]", pt: "[0.70, 0.0, 0.45]", P: ellipse, S: "[0.063, 0.03]", T: 3.55, F: 5.3, ft: 0.14, tr: 0.0, seed: 8358, pre: "", k: 0.68, h: 0.5, name: window_x_ellipse6cm_T3.55_5.3N_letgo0.68_s8358}
      - {n: "[0, 1, 0]", pt: "[0.45, 0.35, 0.45]", P: circle, S: 0.046, T: 3.59, F: 2.2, ft: 0.0, tr: 0.0, seed: 8296, pre: "{do: grab, force: 1.0, duration: 7.8}, ", k: 0.99, h: 1.0, name: door_y_circle5cm_T3.59_2.2N_hold7.8s_s8296}
      - {n: "[0, 0, -1]", pt: "[0.50, 0.15, 0.15]", P: figure8, S: "[0.086, 0.069]", T: 4.07, F: 3.3, ft: 0.0, tr: 0.66, seed: 5264, pre: "", k: 0.77, h: 0.5, name: table_low_figure89cm_T4.07_3.3N_letgo0.77_s5264}
    set:
      - "surface.normal={n}"
      - "surface.point={pt}"
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "operator.script=[{do: approach}, {pre}{do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, until_kappa: {k}, hold_time: {h}, max_duration: 45.0}, {alone}]"
  - class: random
    name: "rnd_pause_{name}"
    period: "{T}"
    duration: 90.0
    criteria: [first_demo, pause, posture]
    cases:
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.057, 0.045]", T: 3.25, F: 15, ft: 0.44, tr: 0.95, seed: 2593, axis: "[0.1411, -0.65947, 0.73837]", deg: -39.2, name: table_figure86cm_T3.25_15N_rot-39_s2593}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: circle, S: 0.082, T: 2.98, F: 7.8, ft: 0.48, tr: 0.6, seed: 282, axis: "[0.65172, -0.37094, -0.66156]", deg: 30.2, name: table_circle8cm_T2.98_7.8N_rot30_s282}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.078, 0.062]", T: 2.64, F: 6.8, ft: 0.12, tr: 0.33, seed: 8819, axis: "[0.58897, 0.22777, 0.77539]", deg: 21, name: table_figure88cm_T2.64_6.8N_rot21_s8819}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.1, 0.08]", T: 2.12, F: 6.2, ft: 0.0, tr: 0.0, seed: 5255, axis: "[0.85828, -0.41568, 0.30094]", deg: 33.5, name: table_figure810cm_T2.12_6.2N_rot33_s5255}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.037, 0.03]", T: 4.69, F: 15.6, ft: 0.0, tr: 0.0, seed: 7501, axis: "[0.63325, 0.1925, -0.74962]", deg: -23.5, name: table_figure84cm_T4.69_15.6N_rot-24_s7501}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: ellipse, S: "[0.112, 0.062]", T: 2.62, F: 16.2, ft: 0.2, tr: 0.0, seed: 1641, axis: "[-0.23613, -0.2203, -0.94642]", deg: 19.5, name: table_ellipse11cm_T2.62_16.2N_rot20_s1641}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.1, 0.08]", T: 2.74, F: 14.7, ft: 0.24, tr: 0.37, seed: 3264, axis: "[-0.24185, 0.70566, 0.666]", deg: 38.2, name: table_figure810cm_T2.74_14.7N_rot38_s3264}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: circle, S: 0.059, T: 4.42, F: 15.7, ft: 0.23, tr: 0.0, seed: 9487, axis: "[-0.22045, -0.52053, 0.8249]", deg: -31.9, name: table_circle6cm_T4.42_15.7N_rot-32_s9487}
    set:
      - "surface.normal={n}"
      - "surface.point={pt}"
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "surface.schedule=[{at: 59.0, axis: {axis}, angle_deg: {deg}}]"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, {until}}, {pause}]"
  - class: random
    name: "rnd_grab_{name}"
    period: "{T}"
    period2: "{T2}"
    duration: 100.0
    criteria: [first_demo, grab, posture]
    cases:
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: ellipse, S: "[0.074, 0.055]", T: 2.36, F: 6.3, ft: 0.0, tr: 0.96, seed: 2839, G: 46.4, P2: circle, S2: 0.119, T2: 5.29, name: table_ellipse7cm_T2.36_6.3N_grab46_circle_T5.29_s2839}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.056, 0.045]", T: 3.68, F: 2.8, ft: 0.0, tr: 0.45, seed: 9060, G: 46, P2: figure8, S2: "[0.119, 0.095]", T2: 2.82, name: table_figure86cm_T3.68_2.8N_grab46_figure8_T2.82_s9060}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.052, 0.042]", T: 2.91, F: 9.6, ft: 0.27, tr: 0.55, seed: 8816, G: 55.9, P2: ellipse, S2: "[0.105, 0.049]", T2: 3.94, name: table_figure85cm_T2.91_9.6N_grab56_ellipse_T3.94_s8816}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: circle, S: 0.036, T: 3.13, F: 2.7, ft: 0.2, tr: 0.0, seed: 6518, G: 40.1, P2: circle, S2: 0.085, T2: 2.93, name: table_circle4cm_T3.13_2.7N_grab40_circle_T2.93_s6518}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.113, 0.09]", T: 3.43, F: 8.7, ft: 0.23, tr: 0.0, seed: 3688, G: 45.5, P2: ellipse, S2: "[0.08, 0.061]", T2: 5.67, name: table_figure811cm_T3.43_8.7N_grab46_ellipse_T5.67_s3688}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: circle, S: 0.099, T: 2.62, F: 4.7, ft: 0.0, tr: 0.0, seed: 3340, G: 43.3, P2: figure8, S2: "[0.057, 0.046]", T2: 4.21, name: table_circle10cm_T2.62_4.7N_grab43_figure8_T4.21_s3340}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: circle, S: 0.107, T: 3.88, F: 18.2, ft: 0.0, tr: 0.4, seed: 3566, G: 53.6, P2: figure8, S2: "[0.098, 0.079]", T2: 2.21, name: table_circle11cm_T3.88_18.2N_grab54_figure8_T2.21_s3566}
      - {n: "[0, 0, -1]", pt: "[0.55, 0.0, 0.30]", P: figure8, S: "[0.106, 0.085]", T: 2.54, F: 19.7, ft: 0.0, tr: 0.4, seed: 1656, G: 55.5, P2: circle, S2: 0.116, T2: 2.56, name: table_figure811cm_T2.54_19.7N_grab56_circle_T2.56_s1656}
    set:
      - "surface.normal={n}"
      - "surface.point={pt}"
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "operator.tremor_std={tr}"
      - "operator.seed={seed}"
      - "surface.schedule=[]"
      - "operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, {until}}, {do: let_go, duration: 6.0}, {do: grab, force: {G}}, {do: demonstrate, pattern: {P2}, size: {S2}, period: {T2}, force: {F}, {until}}, {alone}]"
  - class: random
    name: "rnd_turn_{name}"
    diagram: ../rotating_surface.yaml
    period: 3.0
    duration: "{end}"
    criteria: [turning, posture]
    cases:
      - {name: rate1.76_deg-23_az160_ft0.0_s6265, axis: "[-0.94101, 0.33839, 0]", deg: -23.2, to: 48.16, end: 58.16, ft: 0.0, seed: 6265}
      - {name: rate1.91_deg28_az59_ft0.15_s3474, axis: "[0.51037, 0.85995, 0]", deg: 28.1, to: 49.7, end: 59.7, ft: 0.15, seed: 3474}
      - {name: rate0.68_deg22_az327_ft0.0_s9165, axis: "[0.84195, -0.53956, 0]", deg: 22, to: 67.43, end: 77.43, ft: 0.0, seed: 9165}
      - {name: rate0.51_deg14_az208_ft0.49_s2833, axis: "[-0.87907, -0.47669, 0]", deg: 13.8, to: 62.27, end: 72.27, ft: 0.49, seed: 2833}
      - {name: rate0.93_deg21_az112_ft0.0_s7314, axis: "[-0.37475, 0.92713, 0]", deg: 20.8, to: 57.48, end: 67.48, ft: 0.0, seed: 7314}
      - {name: rate1.69_deg-26_az196_ft0.44_s9348, axis: "[-0.95963, -0.28127, 0]", deg: -26.2, to: 50.52, end: 60.52, ft: 0.44, seed: 9348}
    set:
      - "ft.noise_std={ft}"
      - "ft.seed={seed}"
      - "surface.schedule=[{from: 35.0, to: {to}, axis: {axis}, angle_deg: {deg}}]"
