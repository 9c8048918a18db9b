name: mistake_portlevel
rate: 100
duration: 1.0
blocks:
  src:
    kind: step
  g:
    kind: gain
    u: src.y
