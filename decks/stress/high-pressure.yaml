# Stress deck (issue 3): decks/paper/cell-small.yaml with one parameter pushed far; must run to the end
# without NaN, or stop with exit code 3 and a clear message, keeping the last good state.
# cell-small.yaml: the tribological cell of the paper (decks/paper/cell.yaml) scaled down for a quick look and CI.
#
# The same physics as cell.yaml (Table 1, the same laws and law assignment, P = 10 MPa, V = 1 m/s,
# gamma = 0.038 N, h = 1e-8 s) on 294 disks in L = h = 0.66 mm (the paper's area fraction, 0.82) for
# 5000 steps (50 us): the lower wall slides by 50 um, 1.3 disk diameters. Long enough to see the bonds
# next to the sliding wall damage and break, short enough for CI (a few seconds in Release).
#
# Every dimensional value needs its unit; dimensionless ones (mu, theta, r_spread) do not.

title: "stress test, P = 100 MPa (cell-small otherwise)"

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

# Rough walls: rows of disks of radius r_mean (17 disks each), each a rigid body.
walls:
  lower:
    x: {velocity: 1 m/s}    # V, the sliding (moving) wall; y and rotation held
    # Sample-lower wall: the cohesive unilateral law (docs/model.md §4.2), never bonded.
    law:
      kind: cohesive
      gamma: 0.038 N        # cohesion force on the 1 mm slice (eta = gamma / (P d L_z) = 0.1)
      mu: 0
  upper:
    y: {pressure: 100 MPa}
    # Sample-upper wall: bonded like the sample (CZM, then the cohesive law once broken).
    law:
      kind: czm
      C_n: 1e5 MPa/mm       # normal stiffness per unit bond surface (1e14 Pa/m)
      C_t: 1e5 MPa/mm       # tangential stiffness, = C_n in the paper
      w: 0.1 mJ/mm^2        # decohesion energy (100 J/m^2): sigma_c = sqrt(w C_n) = 100 MPa at u_c = 1 um
      b: 0 N ms/mm          # no damage viscosity: beta = min(beta, w / Y)
      mu: 0                 # friction of a damaged bond, mu (1 - beta); the third body is frictionless
      gamma: 0.038 N        # cohesion once broken

# Sample-sample contacts: the cohesive zone model with damage (docs/model.md §4.3), bonds created at t = 0 for
# every pair closer than bond_distance (default 0.01 r_mean); a bond breaks when beta < beta_break (0.01)
# and the pair then follows the cohesive law with gamma for good.
laws:
  sample:
    kind: czm
    C_n: 1e5 MPa/mm
    C_t: 1e5 MPa/mm
    w: 0.1 mJ/mm^2
    b: 0 N ms/mm
    mu: 0
    gamma: 0.038 N

# Moreau-Jean time stepping: 5000 steps of 10 ns.
time:
  h: 1e-8 s
  duration: 50 us
  theta: 0.5

solver:
  tol: 1.666e-4             # LMGC90's Quad tolerance
  max_sweeps: 1000
  on_cap: warn              # a step reaching max_sweeps is counted and reported
  acceleration: anderson    # each sweep starts from the extrapolation of the last 3: about half the sweeps (README)

# What to write (into the run's output directory): mu, beta, broken bonds, H_3c, I, the energy budget...
output:
  series:
    interval: 1e-7 s        # one time-series row every 10 steps (501 rows)
  snapshots:
    interval: 1e-5 s        # one snapshot every 1000 steps (6 snapshots), with beta_i and kind
  contacts: true            # and the contact network (pairs, forces, beta, law) in each snapshot

# The energy balance closes to round-off (energy_residual); energy_error is its numerical share, the energy
# the bonds gain or lose when each step re-measures their openings (E_regap, docs/model.md §8): 0.06 % on
# this deck. A run above the bound warns (tests/app/test_stress.cpp holds the deck to it, shortened).
checks:
  energy_error: 0.01
