packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
walls:
  lower:
    x: {velocity: 1 m/s}
time:
  h: 1e-4 s
  steps: 100
