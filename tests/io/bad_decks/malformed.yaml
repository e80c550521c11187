packing:
  kind: lattice
  nx: [4, 5
  ny: 3
