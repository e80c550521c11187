packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
laws:
  sample:
    kind: cohesive
    eta: 0.1
time:
  h: 1e-4 s
  steps: 100
