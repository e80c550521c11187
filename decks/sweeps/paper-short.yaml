# The paper's parameter study (decks/sweeps/paper.yaml) over its first millisecond: the 24 points that one
# session of this 2-core machine could run (about 6 minutes a point on one core), to exercise the campaign
# path and look at the running-in. Not the paper's steady state, which decks/sweeps/paper.yaml runs (10 ms).
#   tribosim sweep decks/sweeps/paper-short.yaml -o results/paper-short
#   scripts/campaign run results/paper-short && scripts/campaign collect results/paper-short
base: ../paper/cell-medium.yaml
set:
  time.duration: 1 ms
axes:
  - P: {key: walls.upper.y.pressure, values: [1 MPa, 2 MPa, 5 MPa, 10 MPa]}
    V: {key: walls.lower.x.velocity, values: [10 m/s, 5 m/s, 2 m/s, 1 m/s]}
  - gamma: {key: cohesion.gamma, values: [0 N, 3.8e-5 N, 3.8e-4 N, 3.8e-3 N, 3.8e-2 N, 3.8e-1 N]}
