name: syntax
rate: 1000
duration: 1.0
blocks:
  src:
    kind: step
    params: {at: 0.5
  g:
    kind: gain
