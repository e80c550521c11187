// The mutable state of a simulation: what evolves from step to step (docs/model.md §2-3).
#pragma once

#include <cstdint>
#include <vector>

#include "core/bonds.hpp"
#include "core/contacts.hpp"
#include "core/scene.hpp"
#include "core/thermal.hpp"

namespace tribo::core {

// Generalized velocity of one body at the end of a step (24 bytes); the solver works on its own
// SolverBody records (core/local.hpp) and update() writes the new velocities back here.
struct BodyVelocity {
  double vx = 0.0, vy = 0.0;  // m/s
  double omega = 0.0;         // rad/s
  friend bool operator==(const BodyVelocity&, const BodyVelocity&) = default;
};

// Mechanical energy budget of the sample (docs/model.md §8), J, accumulated from t = 0 when the workspace's
// track_energy is on. Balance: W_walls + W_gravity = (E_kin - E_kin0) + (E_stored - E_stored0)
// + D_damage + D_contact + E_coh, with E_kin = kinetic_energy(), E_stored = stored_energy(), D_damage =
// bonds.damage_dissipated; energy_residual() is its relative defect.
struct EnergyBudget {
  double W_walls = 0.0;    // work done on the sample by the walls (contact impulses on wall bodies)
  double W_gravity = 0.0;  // work of gravity on the sample
  double D_contact = 0.0;  // dissipated by contact impulses (unilateral, friction, bonds' contact part)
  double E_coh = 0.0;      // stored in the cohesive laws' constant pull inside d_w, V(g) = -gamma (d_w - g)+:
                           // the work of the shift gamma h, sum of gamma h U_mid,n (docs/model.md §8)
  double E_kin0 = 0.0, E_stored0 = 0.0;  // at t = 0
  friend bool operator==(const EnergyBudget&, const EnergyBudget&) = default;
};

// What the next step needs and nothing else: the integration state a checkpoint saves (io/checkpoint.hpp).
// The per-step caches (this step's contact and bond records, the conduction network, solver figures) live in
// core::Workspace and are rebuilt from it.
struct State {
  double t = 0.0;             // s
  std::int64_t step = 0;

  // Bodies (particles then walls). Particle x is kept in [0, period_x) when periodic; a wall's x is its
  // reference point, unwrapped (its disks are wrapped individually).
  std::vector<double> x, y;   // m
  std::vector<double> phi;    // rad
  std::vector<BodyVelocity> v;

  // Disk centres at the end of the last step (particles: their body's position; wall disks: derived).
  std::vector<double> disk_x, disk_y;  // m

  // Verlet candidate pairs with their warm-start impulses.
  ContactSet contacts;

  // Cohesive-zone bonds with their beta, springs and warm starts (empty when no law is czm).
  BondSet bonds;

  EnergyBudget energy;

  // Heat: temperatures, boundary domains, pending heat, budget (empty unless the scene has a thermal section).
  ThermalState heat;

  // Every field equal, bit for bit but for the sign of zero (a NaN is never equal: no state holds one).
  friend bool operator==(const State&, const State&) = default;
};

// Size the derived arrays and place the wall disks from the bodies' positions; call once after filling
// x, y, phi, v for every body.
void init_state(const Scene& scene, State& state);

// Recompute disk centres from body positions (wall disks rotate and translate with their wall).
void update_disk_positions(const Scene& scene, State& state);

}  // namespace tribo::core
