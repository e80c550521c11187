packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
time:
  h: 1e-4 s
  steps: 100
  duration: 1e-2 s
