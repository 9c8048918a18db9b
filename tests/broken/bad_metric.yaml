name: bad_metric
rate: 1000
duration: 1.0
blocks:
  src:
    kind: step
    params: {at: 0.5}
metrics:
  rise: {first_time: "src.y > 0.5"}
  level: {mean: "src.yy * 2", after: 0.5}
