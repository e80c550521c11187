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
    y:
      pressure: 10 MPa
      force: -3 N
time:
  h: 1e-8 s
  steps: 10
