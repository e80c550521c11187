packing:
  kind: lattice
  nx: 0
  ny: 3
  radius: 3 mm
materail:
  rho: 1750 kg/m^3
time:
  h: 1e-4
  steps: 100
