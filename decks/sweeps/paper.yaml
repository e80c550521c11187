# The paper's parameter study (§5.3, Figs. 7-16): the third body's cohesion gamma on four (P, V) couples of
# equal power P V = 10 MPa m/s, 24 runs of 10 ms on the mid-size cell.
#   tribosim sweep decks/sweeps/paper.yaml          # -> results/paper/<point>/deck.yaml, points.list
#   scripts/campaign run results/paper              # GNU parallel; scripts/campaign slurm ... on a cluster
#   scripts/campaign collect results/paper          # -> results/paper/campaign.csv, then figures
# gamma is a force on the 1 mm slice; eta = gamma / (P d L_z) is 0 ... 1 at 10 MPa (ten times more at 1 MPa),
# reported for every point in campaign.csv.
base: ../paper/cell-medium.yaml
set:
  time.duration: 10 ms
axes:
  - P: {key: walls.upper.y.pressure, values: [1 MPa, 2 MPa, 5 MPa, 10 MPa]}
    V: {key: walls.lower.x.velocity, values: [10 m/s, 5 m/s, 2 m/s, 1 m/s]}
  - gamma: {key: cohesion.gamma, values: [0 N, 3.8e-5 N, 3.8e-4 N, 3.8e-3 N, 3.8e-2 N, 3.8e-1 N]}
