packing:
  kind: lattice
  nx: 1.5
  ny: 3
  radius: 3 mm
time:
  h: 1e-4 s
  steps: 100
