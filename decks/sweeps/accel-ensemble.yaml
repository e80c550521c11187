# accel-ensemble.yaml: does the accelerated solver change the physics beyond the chaos of the shear? Five
# members of cell-medium to 1 ms (the packing seed 1, the sliding velocity moved by 0-4e-6 of itself), solved
# with Anderson acceleration (the decks' solver) and with plain sweeps over-relaxed at 1.6 (the
# solver before it). docs/accuracy.md ("The accelerated
# solver") reports it; scripts/solver_ensemble.py reads it.
#
#   tribosim sweep decks/sweeps/accel-ensemble.yaml -o results/accel-ensemble
#   scripts/campaign run results/accel-ensemble --jobs 2 --threads 1
#   scripts/solver_ensemble.py results/accel-ensemble
base: ../paper/cell-medium.yaml
set:
  time.duration: 1 ms
  output.snapshots.interval: 0.5 ms
axes:
  - solver: {key: solver.acceleration, values: [anderson, none]}
    relaxation: {key: solver.relaxation, values: [1, 1.6]}
  - V: {key: walls.lower.x.velocity, values: [1 m/s, 1.000001 m/s, 1.000002 m/s, 1.000003 m/s, 1.000004 m/s]}
