name: pi_loop
description: >
  A PI controller around a first-order plant (tau = 0.5 s), the loop closed through a
  unit delay. The reference steps from 0 to 1 at t = 0.5 s; the integral removes the
  steady-state error.
rate: 1000          # Hz
duration: 6.0       # s
blocks:
  ref:
    kind: step
    params: {at: 0.5, before: 0.0, after: 1.0}
  err:
    kind: sum
    params: {signs: "+-"}
    inputs: {u0: ref.y, u1: y_prev.y}
  kp:
    kind: gain
    params: {k: 2.0}
    inputs: {u: err.y}
  ki:
    kind: gain
    params: {k: 4.0}
    inputs: {u: err.y}
  integral:
    kind: integrator
    inputs: {u: ki.y}
  command:
    kind: sum
    params: {signs: "++"}
    inputs: {u0: kp.y, u1: integral.y}
  plant:
    kind: lowpass
    params: {tau: 0.5}
    inputs: {u: command.y}
  y_prev:
    kind: delay
    inputs: {u: plant.y}
record:
  - ref.y
  - err.y
  - command.y
  - plant.y
  - {signal: integral, every: 10}
metrics:
  rise_time: {time_between: {from: "ref.y > 0.5", to: "plant.y >= 0.9"}}   # s, step to 90 %
  overshoot: {max: "plant.y - ref.y", after: 0.5}
  error_rms: {rms: err.y, after: 0.5}
  final_error: {final: "abs(ref.y - plant.y)"}
checks:
  - {metric: final_error, max: 0.01}
  - {metric: overshoot, max: 0.25}
