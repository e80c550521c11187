# damage-scheme.yaml: does closing the step's damage with one recheck (solver.damage_scheme: recheck) change the
# physics beyond the chaos of the shear, against the fixed point it replaces, and what does damage_tol 1e-4 add?
# Five members of cell-medium to 2 ms (the packing seed 1, the sliding velocity moved by 0-4e-6 of itself) for
# each: fixed_point at damage_tol 1e-6 (the earlier default), recheck at 1e-6 (the default), recheck at 1e-4.
# docs/accuracy.md ("The damage scheme") reports it; scripts/solver_ensemble.py reads it.
#
#   tribosim sweep decks/sweeps/damage-scheme.yaml -o results/damage-scheme
#   scripts/campaign run results/damage-scheme --jobs 2 --threads 1
#   scripts/solver_ensemble.py results/damage-scheme --axis scheme
base: ../paper/cell-medium.yaml
set:
  time.duration: 2 ms
  output.snapshots.interval: 0.5 ms
axes:
  - scheme: {key: solver.damage_scheme, values: [fixed_point, recheck, recheck]}
    damage_tol: {key: solver.damage_tol, values: [1e-6, 1e-6, 1e-4]}
  - V: {key: walls.lower.x.velocity, values: [1 m/s, 1.000001 m/s, 1.000002 m/s, 1.000003 m/s, 1.000004 m/s]}
