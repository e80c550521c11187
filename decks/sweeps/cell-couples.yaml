# cell-couples.yaml: the full-size cell of the paper (decks/paper/cell.yaml) at its four (P, V) couples of
# equal power P V = 10 MPa m/s, each at eta = gamma / (P d L_z) = 0.1 (gamma on the 1 mm slice), to 10 ms,
# each prepared under its own pressure. At 1 MPa the preparation needs about 5.9 ms to come to rest, more
# than the deck's 5 ms, hence the longer preparation.max_time (a run that does not come to rest stops with
# status preparation_failed). About 2.5-4.4 h a point on one thread here; two one-thread points at a time
# use this machine's two cores better than one point on two threads (docs/paper-reproduction.md).
#
#   tribosim sweep decks/sweeps/cell-couples.yaml -o results/cell-couples
#   scripts/campaign run results/cell-couples --jobs 2 --threads 1
base: ../paper/cell.yaml
set:
  time.duration: 10 ms
  preparation.max_time: 20 ms
axes:
  - P: {key: walls.upper.y.pressure, values: [10 MPa, 5 MPa, 2 MPa, 1 MPa]}
    V: {key: walls.lower.x.velocity, values: [1 m/s, 2 m/s, 5 m/s, 10 m/s]}
    gamma: {key: cohesion.gamma, values: [3.8e-2 N, 1.9e-2 N, 7.6e-3 N, 3.8e-3 N]}
