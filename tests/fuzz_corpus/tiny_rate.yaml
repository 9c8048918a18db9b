name: pi_loop
description: >
  A PI controller around a first-order plant (tau = 0.5 s), the loop closed through a
  unit delay. The reference steps from 0 to 1 at t = 0.5 s; the integral removes the
  steady-state error.
rate: 5e-324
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
