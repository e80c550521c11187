# fretting.yaml: reciprocating sliding (fretting) of the small tribological cell (decks/paper/cell-small.yaml).
#
# The same sample, laws, rough walls, preparation and pressure as cell-small.yaml; the lower wall, instead of
# sliding at V, oscillates in x: its displacement is A sin(2 pi f t) from the start (docs/model.md §2), A = 76 um
# (2 mean diameters) at f = 2 kHz, so its peak speed 2 pi A f = 0.96 m/s is the paper's V and a half cycle
# sweeps 4 diameters. The series' F_t against lower_wall_x is the fretting loop (its area: the energy a cycle
# dissipates), mu = F_t / F_n changes sign at each stroke's end, and beta, H_3c and dT_max show whether the
# reciprocating motion wears the interface into a third body as the one-way shear does.
#
#   tribosim run decks/fretting.yaml -o results/fretting       # about 2 min on one core
#   /usr/bin/python3 scripts/run_overview.py results/fretting --out fretting.png
#

title: fretting of the small cell (294 disks; Table 1, P = 10 MPa, gamma = 0.038 N; lower wall +-76 um at 2 kHz)

depth: 1 mm                 # L_z, thickness of the 2D slice: forces (gamma, P L L_z) are per this depth

# Table 1 of the paper. c is 1500 J/(kg K), not J/(g K) (docs/model.md §1).
material:
  rho: 1750 kg/m^3
  E: 3000 MPa
  nu: 0.25
  k_th: 10 W/(m K)
  c: 1500 J/(kg K)

# The first body: a dense random polydisperse packing, radii uniform in r_mean (1 +- r_spread).
# L = h = 0.66 mm; area fraction 294 disks in 0.66 mm x 0.622 mm (the band between the walls' disks) = 0.82.
packing:
  kind: random
  count: 294
  r_mean: 0.019 mm
  r_spread: 0.2
  width: 0.66 mm            # L, the period in x
  height: 0.66 mm           # h, distance between the centre lines of the two wall rows
  seed: 1                   # same seed, same packing

# Rough walls, as the paper's (§2, §5.1): each wall is a row of disks of radius r_mean plus the compacted
# sample's particles whose centre lies within cut_depth = 2 mean diameters of the row's centre line, glued
# into it after the preparation and before the bonds are made (docs/model.md §2). Their valleys are
# 0.9-1.2 d deep for a mean particle, so a bonded sample interlocks with them and wears; on a bare touching
# row (valleys 0.13 d) it rides the bumps instead (docs/paper-reproduction.md, "Rough walls").
walls:
  lower:
    cut_depth: 76 um        # 2 d_mean
    x: {amplitude: 76 um, frequency: 2 kHz}  # +-2 d_mean at 2 kHz: peak speed 2 pi A f = 0.96 m/s, the paper's V
    # Sample-lower wall: the cohesive unilateral law (docs/model.md §4.2), never bonded, no friction: the
    # paper's laws are frictionless; the rough wall drags the sample.
    law:
      kind: cohesive
      # cohesion: the deck's cohesion section (below)
      mu: 0
  upper:
    cut_depth: 76 um        # 2 d_mean
    y: {pressure: 10 MPa}   # P: a force of 10 MPa * 0.66 mm * 1 mm = 6.6 N downwards; x and rotation held
    # Sample-upper wall: bonded like the sample (CZM, then the cohesive law once broken).
    law:
      kind: czm
      C_n: 1e5 MPa/mm       # normal stiffness per unit bond surface (1e14 Pa/m)
      C_t: 1e5 MPa/mm       # tangential stiffness, = C_n in the paper
      w: 0.1 mJ/mm^2        # decohesion energy (100 J/m^2): sigma_c = sqrt(w C_n) = 100 MPa at u_c = 1 um
      b: 0 N ms/mm          # no damage viscosity: beta = min(beta, w / Y)
      mu: 0                 # friction of a damaged bond, mu (1 - beta), and of the pair once broken
      bond_distance: 9.5 um # 0.5 r_mean: every upper-wall disk is bonded to the sample compacted against it

# Sample-sample contacts: the cohesive zone model with damage (docs/model.md §4.3), bonds created at t = 0
# (after the preparation) for every pair closer than bond_distance (default 0.01 r_mean), stress-free; a bond
# breaks when beta < beta_break (0.01) and the pair then follows the cohesive law with gamma for good.
laws:
  sample:
    kind: czm
    C_n: 1e5 MPa/mm
    C_t: 1e5 MPa/mm
    w: 0.1 mJ/mm^2
    b: 0 N ms/mm
    mu: 0                   # friction of a damaged bond, mu (1 - beta), and of the third body

# The third body's cohesion (paper §5.3), one key for the three laws that have one: the sample's, and the
# two walls' (the sample's and the upper wall's once a bond is broken, the lower wall's always).
# eta = gamma / (P d L_z) = 0.038 N / (10 MPa x 0.038 mm x 1 mm) = 0.1; `cohesion.eta` gives it directly.
cohesion:
  gamma: 0.038 N

# Preparation (docs/model.md §6): before the shear, the packing is compacted under the upper wall's
# pressure with bonds off (frictionless contacts, lower wall at rest) until its kinetic energy is below
# 1e-10 of the load's energy scale; then the bonds are made and the shear starts from that state.
preparation:
  h: 1e-7 s
  max_time: 5 ms

# Moreau-Jean time stepping: 5000 steps of 10 ns.
time:
  h: 1e-8 s
  duration: 1.5 ms          # three cycles: 150000 steps
  theta: 0.5

solver:
  tol: 1.666e-4             # LMGC90's Quad tolerance
  max_sweeps: 1000
  on_cap: warn              # a step reaching max_sweeps is counted and reported
  acceleration: anderson    # each sweep starts from the extrapolation of the last 3: about half the sweeps (README)

# Heat (docs/model.md §5): generation from each contact's dissipation, conduction through bonds (H^c, H^e) and
# contacts (H^d), explicit Euler every 100 steps (dt_th = 1 us, far below the ~1e-4 s stability bound).
# Boundary domains (paper §4.4): continuum grids below the lower and above the upper wall, H = 10 h deep,
# rows from one wall-disk diameter growing by 1.1, far edges at T0 (Q_out: what reaches them).
thermal:
  T0: 300 K
  every: 100
  domains:
    height: 6.6 mm

# What to write (into the run's output directory): mu, beta, broken bonds, H_3c, I, the energy budget...
output:
  series:
    interval: 1e-6 s        # one time-series row every 100 steps (1501 rows, 500 a cycle)
  snapshots:
    interval: 1.25e-4 s     # four snapshots a cycle (13), at the cycle's turning points and centre passes
  contacts: true            # and the contact network (pairs, forces, beta, law) in each snapshot
