# paper-ensemble.yaml: the sample-to-sample spread of the parameter study. Two points of decks/sweeps/paper.yaml
# at eta = 0.1, (P, V) = (10 MPa, 1 m/s) with gamma 3.8e-2 N and (1 MPa, 10 m/s) with gamma 3.8e-3 N, each on
# two more samples (packing seeds 2 and 4; seed 3 jams at this area fraction): with the campaign's own point
# (seed 1) an ensemble of three members per point, 10 ms each: the spread of the figures in docs/campaign.
#
#   tribosim sweep decks/sweeps/paper-ensemble.yaml -o results/paper10-ensemble
#   scripts/campaign run results/paper10-ensemble
base: ../paper/cell-medium.yaml
set:
  time.duration: 10 ms
axes:
  - P: {key: walls.upper.y.pressure, values: [10 MPa, 1 MPa]}
    V: {key: walls.lower.x.velocity, values: [1 m/s, 10 m/s]}
    gamma: {key: cohesion.gamma, values: [3.8e-2 N, 3.8e-3 N]}
  - seed: {key: packing.seed, values: [2, 4]}
