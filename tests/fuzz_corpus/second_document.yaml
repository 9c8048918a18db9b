    kind: sine
description: A 1 Hz sine with a 20 Hz ripple, smoothed by a first-order low-pass (tau = 20 ms).
rate: 1000          # Hz
duration: 5.0       # s
blocks:
  slow:
 #   kind: sine
    params: {amplitude: 1.0, omega: 6.283185307179586}      # 1 Hz
  ripple:
name: filtered_sine
  mix:
    kind: sum
    params: {signs: "++"}
    inputs: {u0: slow.y, u1: ripple.y}
  filter:
    kind: lowpass
    params: {tau: 0.02}
    inputs: {u: mix.y}
record:
  - slow
  - mix
  - filter
