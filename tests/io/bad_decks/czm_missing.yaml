packing:
  kind: lattice
  nx: 4
  ny: 3
  radius: 3 mm
laws:
  sample:
    kind: czm
    C_n: 1e5 MPa/mm
time:
  h: 1e-4 s
  steps: 100
