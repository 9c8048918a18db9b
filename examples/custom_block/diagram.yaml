name: deadband_sine
description: >
  A sine through the user's own `deadband` kind (examples/custom_block/src/deadband.rs), run
  by this crate's `my-pa-graph`: the library's kinds and its own in one diagram.
rate: 1000
duration: 2.0
blocks:
  wave:
    kind: sine
    params: {amplitude: 1.0, omega: 6.283185307179586}   # 1 Hz
  zone:
    kind: deadband
    params: {width: 0.5}
    inputs: {u: wave.y}
record:
  - {signal: wave.y}
  - {signal: zone.y}
metrics:
  zone_max: {max: zone.y}
checks:
  - {metric: zone_max, max: 0.5000001}
