name: filtered_sine
description: A 1 Hz sine with a 20 Hz ripple, smoothed by a first-order low-pass (tau = 20 ms).
rate: 1000          # Hz
duration: 5.0       # s
blocks:
  slow:
    kind: sine
    params: {amplitude: 1.0, omega: 6.283185307179586}      # 1 Hz
  ripple:
    kind: sine
    params: {amplitude: 0.2, omega: 125.66370614359172}     # 20 Hz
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
metrics:                       # after the filter's transient (5 tau = 0.1 s)
  ripple_in: {rms: "mix.y - slow.y", after: 0.2}     # the 20 Hz ripple: 0.2 / sqrt 2 (whole periods)
  error_out: {rms: "filter.y - slow.y", after: 0.2}  # what is left: the ripple's 7.8 % and the 1 Hz lag
  peak_out: {max: filter.y, after: 0.2}              # the sum through the filter
checks:
  - {metric: error_out, max: 0.2}
