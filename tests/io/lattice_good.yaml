# A good lattice deck for the deck tests: 4 x 3 disks of radius 3 mm under gravity.
title: lattice test
packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
material:
  rho: 2 g/cm^3
gravity:
  y: -9.81 m/s^2
laws:
  sample:
    mu: 0.3
time:
  h: 1e-4 s
  steps: 100
output:
  series:
    interval: 1e-3 s
