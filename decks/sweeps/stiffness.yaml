# Stiffness against time step (issue 13, docs/accuracy.md): the paper's cell-small with its bonds' C_n and C_t
# at 1, 10, 100 and 1000 times the paper's (1e5 MPa/mm), crossed with h at 0.1, 1 and 10 times the paper's
# (1e-8 s), 20 us each. Whether each run holds, its energy_error and its sweeps: scripts/stiffness_map.py.
#   tribosim sweep decks/sweeps/stiffness.yaml -o results/stiffness
#   scripts/campaign run results/stiffness && scripts/stiffness_map.py results/stiffness
base: ../paper/cell-small.yaml
set:
  time.duration: 20 us
  output.series.interval: 1e-7 s
  output.snapshots.interval: 20 us
axes:
  - C: {key: laws.sample.C_n, values: [1e5 MPa/mm, 1e6 MPa/mm, 1e7 MPa/mm, 1e8 MPa/mm]}
    C_t: {key: laws.sample.C_t, values: [1e5 MPa/mm, 1e6 MPa/mm, 1e7 MPa/mm, 1e8 MPa/mm]}
    C_wall: {key: walls.upper.law.C_n, values: [1e5 MPa/mm, 1e6 MPa/mm, 1e7 MPa/mm, 1e8 MPa/mm]}
    C_t_wall: {key: walls.upper.law.C_t, values: [1e5 MPa/mm, 1e6 MPa/mm, 1e7 MPa/mm, 1e8 MPa/mm]}
  - h: {key: time.h, values: [1e-9 s, 1e-8 s, 1e-7 s]}
