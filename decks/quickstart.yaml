# quickstart.yaml: a small sheared tribological cell that runs in well under a minute.
#
# A dense random packing of disks between two rough walls (rows of glued disks), periodic in x. First the
# packing is compacted under the upper wall's 10 MPa with bonds off (the preparation, docs/model.md §6);
# the particles next to each wall are glued into it (rough walls), the rest bonded by the cohesive-zone model
# with damage (Table 1 of the paper), to the upper wall too, and the lower wall slides at 1 m/s. Its rough
# surface drags the sample (no friction anywhere, as the paper's): the bonds next to it break, and the freed
# particles form a third body (cohesive, gamma) within the run. Copy this deck to start your own: `tribosim schema` (or docs/deck.md) lists every key with its unit,
# default and range, and `tribosim check my.yaml` validates a deck and prints what it would run without
# running it; scripts/run_overview.py RESULTS_DIR draws the run.
#
# Every dimensional value needs its unit ("3 mm", "10 MPa", "1e-8 s"); dimensionless ones (mu, theta) do not.

title: quickstart sheared cell (the paper's laws on 232 disks)

depth: 1 mm                 # L_z, thickness of the 2D slice: forces are per this depth

# Table 1 of the paper (Riviere, Renouf, Berthier); these are also the defaults.
material:
  rho: 1750 kg/m^3
  E: 3000 MPa
  nu: 0.25

# The sample: a dense random polydisperse packing (radii uniform in r_mean (1 +- r_spread)).
# Area fraction here: 232 disks in 0.6 mm x 0.562 mm (the band between the walls' disks) = 0.79.
packing:
  kind: random
  count: 232
  r_mean: 0.019 mm
  r_spread: 0.2
  width: 0.6 mm             # L, the period in x
  height: 0.6 mm            # distance between the centre lines of the two wall rows
  seed: 1                   # same seed, same packing

# Rough walls: rows of disks of radius 0.019 mm (the default is packing.r_mean), each a rigid body, with
# the particles within cut_depth of the row glued into it after the preparation (docs/model.md §2): a
# bonded sample interlocks with their valleys and wears; on a bare row it would ride the bumps.
# Each degree of freedom (x, y, rotation) is driven by a velocity (default: 0) or a force; y may also be
# driven by a pressure, which presses the wall onto the sample.
walls:
  lower:
    disk_radius: 0.019 mm
    cut_depth: 76 um        # two mean diameters
    x: {velocity: 1 m/s}    # the sliding wall
    law: {kind: cohesive, gamma: 0.038 N, mu: 0}     # the third-body law, frictionless as the paper's
  upper:
    disk_radius: 0.019 mm
    cut_depth: 76 um
    y: {pressure: 10 MPa}   # a force of 10 MPa * width * depth = 6 N downwards; x and rotation held
    # bonded to the sample it was compacted against, every wall disk (bond_distance 0.5 r_mean)
    law: {kind: czm, C_n: 1e5 MPa/mm, C_t: 1e5 MPa/mm, w: 0.1 mJ/mm^2, gamma: 0.038 N, bond_distance: 9.5 um}

# Sample-sample: cohesive-zone bonds with damage (C_n, C_t, w; b = 0, mu = 0 by default), and the
# cohesive law (gamma) once a bond is broken (docs/model.md §4.2-4.3).
laws:
  sample:
    kind: czm
    C_n: 1e5 MPa/mm         # sigma_c = sqrt(w C_n) = 100 MPa at an opening u_c = sqrt(w / C_n) = 1 um
    C_t: 1e5 MPa/mm
    w: 0.1 mJ/mm^2
    gamma: 0.038 N

# The preparation: compaction with bonds off, at 10 times the shear's time step, until at rest.
preparation:
  h: 1e-7 s
  max_time: 5 ms

# Moreau-Jean time stepping: 20000 steps of 10 ns.
time:
  h: 1e-8 s
  duration: 2e-4 s
  theta: 0.5

solver:
  tol: 1.666e-4             # LMGC90's Quad tolerance
  max_sweeps: 1000
  on_cap: warn              # a step reaching max_sweeps is counted and reported
  acceleration: anderson    # each sweep starts from the extrapolation of the last 3: about half the sweeps (README)

# What to write (into the run's output directory).
output:
  series:
    interval: 1e-7 s        # one time-series row every 10 steps
  snapshots:
    interval: 2e-5 s        # one snapshot every 2000 steps
