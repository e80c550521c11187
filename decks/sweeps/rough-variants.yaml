# rough-variants.yaml: which rough wall reads the paper best? cell-medium (seed 1) to 2 ms with the walls cut
# 1, 2 (the decks') and 3 mean diameters deep from the compacted sample, a spaced row of 18 disks (gaps of
# 28.7 um, below the smallest sample diameter) and an irregular row (radii 19 um +- 40 %, centres +- 8 um),
# both walls alike, every law frictionless. docs/paper-reproduction.md ("Rough walls") compares them with
# the paper's (a)-(g); scripts/rough_walls.py reports them.
#
#   tribosim sweep decks/sweeps/rough-variants.yaml -o results/rough-variants
#   scripts/campaign run results/rough-variants --jobs 2 --threads 1
#   scripts/rough_walls.py report results/rough-variants --window 0.5
base: ../paper/cell-medium.yaml
set:
  time.duration: 2 ms
  preparation.max_time: 20 ms   # the irregular row's sample comes to rest after 10.3 ms of compaction
  output.snapshots.interval: 0.25 ms
axes:
  - variant: {key: title, values: [cut-1d, cut-2d, cut-3d, spaced-row, irregular-row]}
    wall: {key: walls.lower.cut_depth, values: [38 um, 76 um, 114 um, 0 um, 0 um]}
    upper_cut: {key: walls.upper.cut_depth, values: [38 um, 76 um, 114 um, 0 um, 0 um]}
    lower_count: {key: walls.lower.count, values: [32, 32, 32, 18, 32]}
    upper_count: {key: walls.upper.count, values: [32, 32, 32, 18, 32]}
    lower_r_spread: {key: walls.lower.r_spread, values: [0, 0, 0, 0, 0.4]}
    upper_r_spread: {key: walls.upper.r_spread, values: [0, 0, 0, 0, 0.4]}
    lower_y_spread: {key: walls.lower.y_spread, values: [0 um, 0 um, 0 um, 0 um, 8 um]}
    upper_y_spread: {key: walls.upper.y_spread, values: [0 um, 0 um, 0 um, 0 um, 8 um]}
