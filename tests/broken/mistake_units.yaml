name: mistake_units
rate: 100
duration: 1.0
blocks:
  surface:
    kind: surface
  ft:
    kind: constant
    params: {value: [0, 0, 5]}
  normal:
    kind: normal_estimator
    inputs: {v: ft.y, F_c: surface.point, kappa: k.y}
  k:
    kind: constant
