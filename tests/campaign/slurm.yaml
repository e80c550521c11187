# The sweep of tests/campaign/slurm.sh: three cell-small points (cohesion and duration zipped); the third
# runs about 50 s on one core with the accelerated solver (more on a loaded machine), longer than the 20 s
# after which the test's one-minute time limit sends USR1 (40 s before it).
base: ../../decks/paper/cell-small.yaml
set:
  output.checkpoint.wall_interval: 600 s
axes:
  - gamma: {key: cohesion.gamma, values: [0 N, 3.8e-2 N, 3.8e-3 N]}
    T: {key: time.duration, values: [0.02 ms, 0.02 ms, 2 ms]}
