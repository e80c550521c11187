# A small campaign for the tests of the local (GNU parallel) and Slurm paths: cell-small, 2 x 2 points.
base: ../../decks/paper/cell-small.yaml
set:
  time.duration: 0.02 ms
axes:
  - P: {key: walls.upper.y.pressure, values: [5 MPa, 10 MPa]}
    V: {key: walls.lower.x.velocity, values: [2 m/s, 1 m/s]}
  - gamma: {key: cohesion.gamma, values: [0 N, 3.8e-2 N]}
