# plate-square.yaml: the paper's static thermal validation (§4.2, docs/model.md §6) on a square stack.
#
# A 3 mm plate of 6241 disks of radius 0.019 mm stacked as a 79 x 79 square lattice (pitch 2r, bottom row
# centres at y = r). The bottom row is the heat source: its 79 disks are held at T_s = 1000 K
# (thermal.hold_below); the other 78 rows start at T_0 = 300 K. The other edges are adiabatic (a lattice
# has no walls and is not periodic). No mechanics: each step is one thermal step of length time.h, so a
# time-step sweep is `--set "time.h=..."` (and `--set thermal.integrator=explicit`).
#
# Every pair of lattice neighbours is bonded at t = 0 (CZM, gap 0 up to round-off; the diagonal neighbours,
# at a gap of 0.83 r, are not), so the conductance between them is the continuous H^c = pi k L_z / nu
# (eq. 16). With nu = 4 the network is the 5-point finite-difference scheme of eq. (13) with spacing
# 2r = 0.038 mm and diffusivity alpha = k / (rho c) = 3.81e-6 m^2/s: the heated row's centre line is the
# Dirichlet line, and the adiabatic top is half a spacing above the top row's centre, so the equivalent slab
# is L = 157 r = 2.983 mm long. This deck therefore gives nu = 4, the lattice's own coordination (of every
# disk off its edges). The paper's (LMGC90's) nu is the packing's mean bond count, which the lattice's
# edges lower to 24648 / 6241 = 3.949: the conductance is then 1.3 % high and the plate 3.85 K off the
# exact slab at 2.25 mm after 500 ms (`--set thermal.coordination=mean` without thermal.nu shows it); with
# nu = 4 it is within 0.14 K at both probes and every time (scripts/plate_validation.py; a test holds it
# within 1 K at 0.05, 0.1, 0.2 and 0.5 s).
#
# scripts/plate_validation.py runs this deck for several thermal time steps and both integrators and
# compares the temperatures at 0.75 mm and 2.25 mm from the heated edge with the 1D slab solution.

title: static thermal validation, square stack (6241 disks, T_s = 1000 K on the bottom row, 500 ms)

depth: 1 mm                 # L_z

# Table 1 of the paper (c in J/(kg K), docs/model.md §1): alpha = k / (rho c) = 3.81e-6 m^2/s.
material:
  rho: 1750 kg/m^3
  E: 3000 MPa
  nu: 0.25
  k_th: 10 W/(m K)
  c: 1500 J/(kg K)

# 79 columns x 79 rows, pitch 2r, from (r, r): the bottom row (centres at y = 0.019 mm) is the heated one.
packing:
  kind: lattice
  nx: 79
  ny: 79
  radius: 0.019 mm

# Intact CZM bonds between the lattice neighbours (never loaded: the mechanics is off).
laws:
  sample:
    kind: czm
    C_n: 1e5 MPa/mm
    C_t: 1e5 MPa/mm
    w: 0.1 mJ/mm^2
    bond_distance: 0.0019 mm  # 0.1 r: lattice neighbours (gap 0) bond, diagonals (gap 0.83 r) do not

thermal:
  T0: 300 K                 # initial temperature of every disk
  integrator: auto          # explicit within its stability bound, implicit above it
  psi: 1
  nu: 4                     # nu of H^c = pi k L_z / nu: the lattice's coordination (above)
  hold_below: 0.038 mm      # the bottom row (centres at 0.019 mm; the next row's at 0.057 mm) ...
  hold_T: 1000 K            # ... held at T_s

# Mechanics off: each step is one thermal step of time.h. The explicit bound is
# rho c V / sum H = rho c r^2 nu / (4 k) = 94.8 us on the lattice (nu = 4); above 0.9 of it tribosim
# splits an explicit step into sub-steps.
time:
  mechanics: false
  h: 5e-5 s
  duration: 500 ms

output:
  snapshots:
    interval: 25 ms         # 21 snapshots with T: the probes' histories
