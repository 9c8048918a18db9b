name: bad_plot_topic
rate: 100
duration: 1.0
blocks:
  src:
    kind: step
record: [src.y]
plots:
  - file: f
    panels:
      - {series: ["/src/y", "/src/yy", "/src/y[1]"]}
