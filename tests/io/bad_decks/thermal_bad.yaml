packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
thermal:
  hold_below: 1 mm
  fixed:
    upper: 400 K
time:
  h: 1e-4 s
  steps: 100
