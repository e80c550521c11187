packing:
  kind: random
  count: 20
  r_mean: 0.019 mm
  width: 0.6 mm
  height: 0.6 mm
walls:
  lower:
    x: {velocity: 1 m/s}
  upper:
    y: {velocity: 0 m/s}
preparation:
  max_time: 0.1 ms
time:
  h: 1e-8 s
  steps: 10
