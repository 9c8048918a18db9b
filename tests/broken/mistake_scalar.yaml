name: mistake_scalar
rate: 100
duration: 1.0
blocks:
  src:
    kind: step
  f:
    kind: lowpass
    params: {tau: fast}
    inputs: {u: src.y}
