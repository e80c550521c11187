# plate-random.yaml: the paper's static thermal validation (§4.2, docs/model.md §6) on a random stack.
#
# The plate of plate-square.yaml (3.002 mm x 3.002 mm, 6241 disks) as a dense random polydisperse stack:
# the bottom row is the lower wall (79 disks of radius 0.019 mm, fixed: every degree of freedom at
# velocity 0, centres at y = 0), held at T_s = 1000 K (thermal.hold_below); above it 6162 disks of mean radius 0.019 mm (radii 0.019 mm +- 20 %,
# area fraction 0.80) start at T_0 = 300 K. Not periodic: the side edges are adiabatic.
#
# A random packing needs an upper wall: here it is a lid that takes no part in the heat transfer (79 more
# disks at y = 3.002 mm, frictionless unilateral contact without cohesion, never bonded: with the
# mechanics off their contact force, hence their conductance H^d = 2 k a, is 0), so the top edge is
# adiabatic too. The sample's touching pairs (and the sample disks resting on the heated row) are bonded
# at t = 0 (CZM), so their conductance is the continuous H^c = pi k L_z / nu (eq. 16), nu the mean
# coordination. The slab of the reference runs from the heated row's centre line (y = 0) to the sample's
# top (the lid's inner tangent, y = 2.983 mm, as on the square stack). The few disks left without a bond
# (rattlers) exchange no heat and stay at T_0; the script leaves them out of its probes.
#
# scripts/plate_validation.py runs this deck for several thermal time steps and both integrators and
# compares the temperatures at 0.75 mm and 2.25 mm from the heated edge with the 1D slab solution.

title: static thermal validation, random stack (6241 disks, T_s = 1000 K on the bottom row, 500 ms)

depth: 1 mm                 # L_z

# Table 1 of the paper (c in J/(kg K), docs/model.md §1): alpha = k / (rho c) = 3.81e-6 m^2/s.
material:
  rho: 1750 kg/m^3
  E: 3000 MPa
  nu: 0.25
  k_th: 10 W/(m K)
  c: 1500 J/(kg K)

# 6162 disks + the 79 of the heated row = 6241; the band between the walls' inner tangents is
# 3.002 mm x 2.964 mm (area fraction 0.80).
packing:
  kind: random
  count: 6162
  r_mean: 0.019 mm
  r_spread: 0.2
  width: 3.002 mm           # 79 x 2 r: the square stack's width, 79 wall disks at its columns
  height: 3.002 mm          # centre line of the lower wall (y = 0) to the lid's (y = 3.002 mm)
  seed: 1
  periodic: false           # adiabatic side edges

walls:
  # The heated bottom row: held still (x, y, rotation at velocity 0, the default), bonded to the sample.
  lower:
    disk_radius: 0.019 mm
    law:
      kind: czm
      C_n: 1e5 MPa/mm
      C_t: 1e5 MPa/mm
      w: 0.1 mJ/mm^2
      bond_distance: 0.0095 mm  # 0.5 r_mean: the sample's first layer sits in the row's hollows at gaps
                                # up to ~0.2 r; at 0.1 r only 29 of the 79 heated disks bond and the
                                # contact resistance costs -40 K at 0.75 mm (scripts/plate_validation.py)
  # The lid the random packing needs: no bond, no cohesion, so no conduction.
  upper:
    disk_radius: 0.019 mm
    law:
      kind: coulomb
      mu: 0

# Sample-sample: intact CZM bonds between the touching pairs (never loaded: the mechanics is off).
laws:
  sample:
    kind: czm
    C_n: 1e5 MPa/mm
    C_t: 1e5 MPa/mm
    w: 0.1 mJ/mm^2
    bond_distance: 0.0038 mm  # 0.2 r_mean: the packing's touching pairs. It is relaxed to overlaps below
                              # 1e-4 r, not jammed, so neighbours sit at gaps of 0 to ~0.2 r: 0.2 r gives a
                              # mean coordination of 4.42 with 6 disks left unbonded (0.1 r: 4.09 and 12)

thermal:
  T0: 300 K                 # initial temperature of every disk
  integrator: auto          # explicit within its stability bound, implicit above it
  psi: 1
  coordination: mean        # nu of H^c = pi k L_z / nu: the packing's mean coordination (about 4.4 here)
  hold_below: 0.01 mm       # the lower wall's disks (centres at y = 0; the sample's lowest is at 0.034 mm) ...
  hold_T: 1000 K            # ... held at T_s

# Mechanics off: each step is one thermal step of time.h.
time:
  mechanics: false
  h: 2e-5 s
  duration: 500 ms

output:
  snapshots:
    interval: 25 ms         # 21 snapshots with T: the probes' histories
  contacts: true            # the bond network (coordination, unbonded disks) in each snapshot
