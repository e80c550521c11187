packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
time:
  h: 1e-8 s
  steps: 100
output:
  series:
    interval: 1e-9 s
