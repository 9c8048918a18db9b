name: mistake_indent
rate: 100
duration: 1.0
blocks:
  src:
    kind: step
   g:
    kind: gain
    inputs: {u: src.y}
