# rough-ensemble.yaml: is the rough-wall cell bistable? Five members of cell-medium to 1 ms: the packing
# seed 1 with the sliding velocity moved by 0, 1e-6 and 2e-6 of itself (the same prepared sample, a
# perturbation far below any physical question: it only lets the chaos of the shear show), and seeds 2 and 4
# (other samples; seed 3 jams at this area fraction). docs/paper-reproduction.md ("Rough walls") reports it; scripts/rough_walls.py reads it.
#
#   tribosim sweep decks/sweeps/rough-ensemble.yaml -o results/rough-ensemble
#   scripts/campaign run results/rough-ensemble --jobs 2 --threads 1
#   scripts/rough_walls.py report results/rough-ensemble
base: ../paper/cell-medium.yaml
set:
  time.duration: 1 ms
  output.snapshots.interval: 0.1 ms
axes:
  - seed: {key: packing.seed, values: [1, 1, 1, 2, 4]}
    V: {key: walls.lower.x.velocity, values: [1 m/s, 1.000001 m/s, 1.000002 m/s, 1 m/s, 1 m/s]}
