name: mistake_two
rate: 100
duration: 1.0
blocks:
  src:
    kind: stepp
  g:
    kind: gain
    params: {kk: 2}
    inputs: {u: src.y}
  h:
    kind: gain
    inputs: {u: g.z}
