packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
time:
  h: 3 mm
  steps: 100
