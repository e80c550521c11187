// Measures of a state for the time series and snapshots (docs/model.md §7-8): energies, wall forces, contact
// counts, and the damage measures of the tribological cell (beta_i, beta, third body, H_3c, I).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/bonds.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

namespace tribo::core {

// Kinetic energy of the free particles, J: sum m v^2 / 2 + I omega^2 / 2.
double kinetic_energy(const Scene& scene, const State& state);

// Mean force exerted on each wall by the sample over the last step, N: the impulses / h of the step's
// contacts and intact CZM bonds (core::Workspace::contacts, bonds) (a bond that broke during the last step is no longer counted).
struct WallForce {
  double fx = 0.0, fy = 0.0;  // N
};
void wall_forces(const Scene& scene, const ContactRecords& contacts, const BondRecords& bonds,
                 std::span<WallForce> out);


// --- rough walls (docs/model.md §2, §7) ---

// The rolling profile of a wall: the height of the centre of a probe disk of radius r_probe resting on the
// wall's disks from the sample's side (a lower wall from above, an upper wall from below), sampled at
// x_j = x0 + (j + 1/2) dx over the period (or the wall's span, not periodic). Where no disk is within
// reach of the probe (a gap wider than it), the profile is the deepest reached value.
struct WallProfileGrid {
  double x0 = 0.0, dx = 0.0;  // m
  int n = 0;                  // samples
};
WallProfileGrid profile_grid(const Scene& scene, Index wall, double r_probe, double dx_max);
void rolling_profile(const Scene& scene, const State& state, Index wall, double r_probe, const WallProfileGrid& grid,
                     std::span<double> out);

// How rough a wall is for a probe disk (check's description; the docs' wall table): the peak-to-valley
// height of its rolling profile and the profile's steepest slope.
struct WallRoughness {
  double peak_to_valley = 0.0;  // m
  double steepest_deg = 0.0;    // degrees
};
WallRoughness wall_roughness(const Scene& scene, const State& state, Index wall, double r_probe);

// The riding indicator (docs/model.md §7): the slip at the lower wall, s = (vx_lw - <vx>) / (vx_lw - vx_uw),
// <vx> the mean x velocity of the particles in an active contact (non-zero impulse) with the lower wall over
// the last step, one term per contact. About 1 when the sample rides the wall (it stays with the upper
// wall, all the sliding at the lower wall's surface); well below 1 when a third body is dragged along and
// shears. NaN without both walls, when the walls do not slide, or when no particle touches the lower wall.
double lower_wall_slip(const Scene& scene, const State& state, const ContactRecords& contacts);

// --- energy budget (docs/model.md §8, mechanical part) ---

// The terms of W_walls + W_gravity + E_regap = (E_kin - E_kin0) + (E_stored - E_stored0) + D_damage + D_contact
// + D_theta + E_coh, and with heat, of the heat generated: Q_gen = psi (D_damage + D_contact - D_deferred -
// D_unrepaid).
struct EnergyTerms {
  double W_walls = 0.0;    // J, work of the walls on the sample since t = 0 (State::energy)
  double W_gravity = 0.0;  // J, work of gravity on the sample since t = 0 (State::energy)
  double E_kin = 0.0;      // J, kinetic_energy() now
  double E_stored = 0.0;   // J, stored_energy() of the intact bonds now
  double D_damage = 0.0;   // J, BondSet::damage_dissipated
  double D_contact = 0.0;  // J, State::energy.D_contact
  double E_regap = 0.0;    // J, BondSet::regap_energy: stored in the bonds by re-measuring their openings
  double D_theta = 0.0;    // J, BondSet::theta_dissipated: a bond_theta > 0.5 spring's numerical damping
  double E_coh = 0.0;      // J, State::energy.E_coh: stored in the cohesive laws' pull inside d_w
  double D_deferred = 0.0; // J, <= 0, heat_deficit(): the live interactions' carried heat deficits (heat
                           // deposited ahead of their dissipation, repaid by their later steps)
  double D_unrepaid = 0.0; // J, <= 0, ThermalState::deficit_lost: the deficits of interactions that ended
  // -, relative defect of the balance: (W - Delta) / scale with W = W_walls + W_gravity + E_regap and
  // Delta = (E_kin - E_kin0) + (E_stored - E_stored0) + D_damage + D_contact + D_theta; the scale is
  // max(|W_walls| + |W_gravity| + |E_regap|, |E_kin - E_kin0| + |E_stored - E_stored0| + |D_damage| + |D_contact|), the
  // larger side of the balance in magnitude (the walls' work once the walls drive the sample, yet never 0
  // while anything moves); the residual is 0 when the scale is 0 (at t = 0, or nothing happened).
  double residual = 0.0;
  // -, the share of the balance that is numerical, not physical: (|E_regap| + |D_theta| + |D_unrepaid| +
  // |W - Delta|) / scale.
  // E_regap is energy the time discretization made or destroyed (the step's linearized kinematics), D_theta
  // what a bond_theta above 0.5 damps; the defect is what no term accounts for (a fault). E_regap vanishes
  // as h -> 0.
  double error = 0.0;
};
EnergyTerms energy_terms(const Scene& scene, const State& state);

// J, <= 0: the sum of the carried heat deficits of the candidates and the bonds (docs/model.md §5; 0 without heat).
double heat_deficit(const State& state);

// Records E_kin0 and E_stored0 of the balance into state.energy from the current state (call at t = 0).
void record_initial_energy(const Scene& scene, State& state);

// --- damage measures (docs/model.md §7, paper eqs. 18-21) ---

// The cell's damage figures of one state.
struct DamageMeasures {
  double beta = 1.0;               // -, eq. 19: mean beta over all bonds created at t = 0 (broken: 0)
  Index broken_bonds = 0;          // -, bonds broken so far
  Index third_body_particles = 0;  // -, particles with n0 > 0 whose bonds are all broken
  double H_3c = 0.0;               // m, third-body thickness (see DamageMeter)
  double H_3c_d = 0.0;             // -, H_3c in mean particle diameters
  double h = 0.0;                  // m, cell height: the distance between the walls' base lines, now
  double H_3c_over_h = 0.0;        // -
  double I = 0.0;                  // -, inertial number, eq. 21 (NaN when H_3c = 0 or without a pressure)
};

// Computes the damage measures of a state, with every buffer sized once (no allocation per call, except
// when the cell grows taller than ever before, which resizes the bins).
//
// Definitions and the choices made where the paper is silent:
// - beta_i (eq. 18) of a particle: the sum of the beta of its bonds (a broken bond counts 0) over n0, the
//   number of bonds it had at t = 0 (sample-sample and sample-wall bonds alike). A particle with n0 = 0
//   (never bonded: a rattler of the packing, or a scene without bonds) has beta_i = 0.
// - Third-body particle: n0 > 0 and all its bonds broken (beta_i = 0 after bonds existed). A particle with
//   n0 = 0 is not counted: it was never part of the bonded first body, and is not debris of it either.
// - beta (eq. 19): sum of beta over all bonds created at t = 0 / their number, sample-wall bonds included;
//   1 for a scene without bonds (nothing was damaged; the run writes no CZM column then).
// - H_3c: bins of height d = 2 r_mean (r_mean: the particles' mean radius) that follow the lower (moving)
//   wall's surface, so a rough wall's valleys are part of the first bins: a particle's height in the band is
//   u = y - c(x) + r_mean, c the wall's rolling profile for a probe of radius r_mean (rolling_profile: where
//   a mean particle resting on the wall at x has its centre), and its bin floor(u / d) (below 0: the first;
//   above the last: the last). A layer of debris lying in the valleys is the first bin. Only particles with
//   n0 > 0 enter a bin's mean beta_i (a never bonded particle says nothing about damage). Starting from the
//   lower wall, the contiguous run of bins whose mean beta_i is below 0.5 is the third body:
//   H_3c = (bins in the run) * d. A bin without any bonded particle ends the run. The bins reach the upper
//   wall's profile (its widest opening). Needs the walls of both roles (Scene::lower_wall, upper_wall:
//   has_cell()); otherwise H_3c, h and I are NaN.
// - h: the distance between the walls' base lines now (Wall::line_y: the rows' centre lines of the deck's
//   cell, followed as the walls move), so H_3c / h follows the dilation of the sample; for straight rows
//   it is the distance between the rows' centre lines.
// - I = V / H_3c sqrt(rho d^2 / P) (eq. 21): V = |vx_lower - vx_upper|, the sliding speed of the walls; d as
//   above; P = |applied y force of the upper wall| / (L L_z), L the period (or, not periodic, the span of
//   the upper wall's disks). NaN when H_3c = 0 (no third body yet) or when the upper wall's y is not
//   force-driven (no applied pressure).
class DamageMeter {
 public:
  explicit DamageMeter(const Scene& scene);

  const DamageMeasures& measure(const Scene& scene, const State& state);
  bool has_cell() const { return lower_ >= 0 && upper_ >= 0; }
  // Per particle, valid after measure(): beta_i (eq. 18) and whether it is a third-body particle.
  std::span<const double> beta_i() const { return beta_i_; }
  std::span<const std::uint8_t> third_body() const { return third_; }
  double d_mean() const { return d_; }  // m, mean particle diameter (the bin height)

 private:
  Index lower_ = -1, upper_ = -1;  // walls
  double d_ = 0.0;                 // m
  double P_ = 0.0;                 // Pa, applied pressure on the upper wall (0: none)
  std::vector<double> beta_i_;     // -, per particle
  std::vector<std::int32_t> intact_;  // per particle: intact bonds
  std::vector<std::uint8_t> third_;   // per particle: 1 third body
  WallProfileGrid grid_l_, grid_u_;      // the walls' rolling profiles' samples
  std::vector<double> floor_, ceiling_;  // m, the lower and upper walls' rolling profiles
  std::vector<double> bin_sum_;    // -, sum of beta_i per bin
  std::vector<std::int32_t> bin_count_;
  DamageMeasures m_;
};

}  // namespace tribo::core
