packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
time:
  steps: 100
