// Cohesive-zone bonds with damage (docs/model.md §4.3): the persistent bond set, the per-step bond records the
// NLGS sweep works on, and the damage update.
//
// Design note. Bonds are created once, at t = 0, for every pair whose law is `czm` and whose gap is below
// the law's bonding distance. A bond is tracked by its two disks whatever its opening (it is not lost by
// leaving the detection range). While it is intact, the pair is solved by the bond kernel below and is
// skipped by the ordinary contact list; once broken, for good, the pair is an ordinary contact under the
// cohesive law of §4.2 (the czm law's gamma, d_w, mu). A scene without czm laws has an empty bond set and
// pays nothing: no records, no sweep, no damage pass.
//
// Local problem of a bond (implicit spring, docs/model.md §4.3). With U = b + W R the relative velocity, the
// impulse is R = R_c + R_u: the spring impulse, integrated by the same theta-method as the bodies,
//   R_c = h [(1 - theta) kappa e^n + theta kappa e^n+1],  e^n+1 = e^n + h [(1 - theta) U^n + theta U^n+1],
// with kappa = -S beta^2 diag(C_n, C_t) and beta at t_n+1 (theta = 1 is docs/model.md's R_c = K (u + h U) with
// K = h kappa; the default theta = 1/2 is the trapezoidal rule, whose work equals the change of stored
// energy exactly, so the energy budget closes), and the unilateral part R_u (Signorini on u_n + h U_n >= 0, Coulomb with
// mu (1 - beta)). Writing R_c = K u* + h K* U^n+1 (K = h kappa, u* = e^n + h theta (1 - theta) U^n,
// K* = theta^2 K) and eliminating it: U = b' + W' R_u with A = (I - h W K*)^-1, b' = A b + A W K u*,
// W' = A W = (W^-1 - h K*)^-1 (symmetric positive definite for any stiffness). So the unilateral problem is
// the ordinary 2x2 one with W' and b', and the spring is added back. Stable for any C_n, C_t.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/contacts.hpp"
#include "core/local.hpp"
#include "core/scene.hpp"

namespace tribo::core {

struct State;
struct ThermalState;

// One intact bond as the sweep sees it this step (hot data, 184 bytes: the sweep streams these).
// In the sweep, with U the current relative velocity and R the stored total impulse:
//   b' = A U + W' (K u - R)   (= A (U - W R) + A W K u),   R_u = Signorini-Coulomb(b' + u_n/h e_n; W', mu),
//   U+ = b' + W' R_u,     R = K u + h K U+ + R_u.
struct BondContact {
  Index i = 0, j = 0;                          // bodies
  double nx = 0.0, ny = 0.0;                   // -, normal from i to j at q_TT
  double cni = 0.0, cti = 0.0, cnj = 0.0, ctj = 0.0;  // m, lever-arm cross products (as Contact)
  double A_nn = 0.0, A_nt = 0.0, A_tn = 0.0, A_tt = 0.0;  // -, A = (I - h W K)^-1
  double Wp_nn = 0.0, Wp_nt = 0.0, Wp_tt = 0.0;  // 1/kg, condensed operator W' = A W
  double inv_Wp_nn = 0.0;                      // kg
  double Ku_n = 0.0, Ku_t = 0.0;               // N s, K u (spring impulse of the start-of-step jumps)
  double hK_n = 0.0, hK_t = 0.0;               // kg, h K
  double gap_rate = 0.0;                       // m/s, u_n / h
  double mu = 0.0;                             // -, mu (1 - beta)
  double R_n = 0.0, R_t = 0.0;                 // N s, total impulse (spring + unilateral)
};

// Cold data of a bond record (set with it, read outside the sweep).
struct BondGeometry {
  double W_nn = 0.0, W_nt = 0.0, W_tt = 0.0;   // 1/kg, Delassus block
  double u_n = 0.0, u_t = 0.0;                 // m, jumps at t_n (u_n = max(0, g^n))
  double U0_n = 0.0, U0_t = 0.0;               // m/s, relative velocity at t_n
};

// The bonds' evolving part, in the order of Scene::bonds (which pairs, their law, surface and gap: fixed at
// t = 0).
struct BondSet {
  std::vector<double> beta;               // -, 1 intact, damage 1 - beta
  std::vector<double> u_t;                // m, accumulated tangential jump
  std::vector<double> open_n, open_t;     // m, end-of-step jumps of the last step (energy, damage)
  std::vector<std::uint8_t> broken;       // 1 once broken, for good
  std::vector<double> R_n, R_t;           // N s, total impulse of the last step: the next step's warm start
  std::vector<double> deficit;            // J, each bond's carried heat deficit (<= 0; docs/model.md §5), handed to
                                          // the pair's contact when it breaks (empty without heat)
  Index n_broken = 0;
  double damage_dissipated = 0.0;         // J, accumulated
  // J, accumulated: energy the bonds gained when their openings were re-measured at the start of a step.
  // A step moves a bond's opening linearly, to e^n+1 = u^n + h U_theta, and the spring's work over the step is
  // exactly the change of its energy from u^n to e^n+1 (theta = 0.5); the next step measures u^n+1 again from
  // the moved disks' distance, which differs from e^n+1 by the step's geometric nonlinearity (the normal
  // turning, the tangential motion lengthening the distance). That jump, 0.5 S beta^2 C_n (u^2 - e^2), is
  // stored without any work done: a term of the energy budget of its own (docs/model.md §8).
  double regap_energy = 0.0;
  // J, accumulated: what a bond_theta above 0.5 dissipates numerically. The spring's impulse acts at the
  // opening u + h theta U_theta, so its work over the step, h k (u + h theta U_theta) U_mid, is the change of
  // its energy from u to e = u + h U_theta only at theta = 0.5; the difference is this (0 at theta = 0.5,
  // and then not computed).
  double theta_dissipated = 0.0;

  std::size_t size() const { return beta.size(); }
  bool empty() const { return beta.empty(); }
  friend bool operator==(const BondSet&, const BondSet&) = default;
};

// This step's records of the intact bonds, in bond order: a per-step cache (core::Workspace::bonds), rebuilt
// every step by build_bond_contacts from the BondSet, never saved.
struct BondRecords {
  std::vector<BondContact> hot;
  std::vector<Index> bond;                // bond of each record
  std::vector<double> beta;               // beta of each record at the current iterate
  std::vector<BondGeometry> geometry;     // cold part of each record
  std::vector<double> released;           // J, energy each record's bond released this step (settle_bonds)
  std::vector<double> regap;              // J, energy each record's bond gained at its re-measured opening
  std::vector<double> theta_loss;         // J, what each record's spring dissipated numerically (theta > 0.5)
  Index listed_broken = -1;               // BondSet::n_broken and size when the records were last listed
  std::size_t listed_size = 0;

  std::size_t size() const { return hot.size(); }
  bool empty() const { return hot.empty(); }
};

// Bonds at t = 0: every pair of disks (not two of one wall) whose law is czm and whose gap is below the
// law's bond_distance. Fills scene.bonds (the pairs) and state.bonds (intact, at rest); leaves both empty when
// no law is czm (core::assemble calls it).
void create_bonds(Scene& scene, State& state);

// Lists this step's records into `rec`: one per intact bond, in bond order (rec.bond), with its two bodies
// (hot[q].i, j) set, which is all plan_sweeps needs; build_bond_contacts makes the rest.
void list_bond_records(const Scene& scene, const BondSet& bonds, BondRecords& rec);

// Builds the listed records [begin, end) (each alone, so parts can be built in parallel): normal and lever
// arms at the predicted configuration (pred_x/y, off_x/y as the narrow phase uses them), opening
// u_n = max(0, g - g0) at t_n (disk centres x_n, y_n), relative velocity at t_n (body velocities v_n).
// Warm-started from the bond's last impulse.
struct BodyVelocity;
void build_bond_contacts(const Scene& scene, const BondSet& bonds, BondRecords& rec, std::span<const BodyVelocity> v_n,
                         std::span<const double> x_n, std::span<const double> y_n, std::span<const double> pred_x,
                         std::span<const double> pred_y, std::span<const double> off_x, std::span<const double> off_y,
                         std::size_t begin, std::size_t end);

// Sets the spring and condensed operator of a bond record for damage beta (docs/model.md §4.3).
void set_bond_operator(BondContact& c, const BondGeometry& g, const Law& law, double S, double beta, double h,
                       double theta);

// The unilateral part of a record's impulse at end-of-step velocities (U: relative velocity): R - K (u + h U).
Impulse bond_contact_part(const BondContact& c, const LocalVelocity& U);

// One Gauss-Seidel pass over the bond records (impulses and body velocities in place), relaxed by omega
// as nlgs_sweep (the spring part is unconstrained; the check pass judges the exact local solution).
void bond_sweep(std::span<BondContact> bonds, std::span<SolverBody> bodies, double omega = 1.0);
// The same, tapped for an accelerated solve (core/local.hpp's SweepTap).
void bond_sweep(std::span<BondContact> bonds, std::span<SolverBody> bodies, double omega, const SweepTap& tap);

// Quad sums of the bonds for a check pass (added to the contacts' sums).
void bond_check(std::span<const BondContact> bonds, std::span<const SolverBody> bodies, QuadSums& sums);

// Damage at the current iterate (end-of-step jumps from the bodies' velocities): for each intact bond,
// implicit Euler of b dbeta/dt = -(w - beta Y)_- from beta at t_n (`bonds.beta`) into `rec.beta`.
// Updates the records' operators where beta moved by more than `rel_change` and returns how many did. Only
// the records [begin, end) (each record is updated alone, so parts can be updated in parallel).
int update_damage(const Scene& scene, const BondSet& bonds, BondRecords& rec, std::span<const SolverBody> bodies,
                  double rel_change, std::size_t begin = 0, std::size_t end = SIZE_MAX);

// After the step's solve, in two parts. settle_bonds, for records [begin, end) (parts can run in parallel:
// each writes only its bond and its rec.released): accept beta, accumulate u_t, store the end-of-step jumps,
// break bonds whose beta fell below beta_break (their stored energy goes to damage dissipation).
// collect_bonds, on one thread, over all records: adds the released energy in record order (its heat is
// deposited with the bond's other dissipation, core::step_energy), counts the broken bonds and drops their
// records (so the wall forces of the step count only intact bonds). Returns bonds broken now.
void settle_bonds(const Scene& scene, BondSet& bonds, BondRecords& rec, std::span<const SolverBody> bodies,
                  std::size_t begin, std::size_t end);
int collect_bonds(BondSet& bonds, BondRecords& rec);

// Elastic energy stored in the intact bonds at the last step's end-of-step jumps, J.
double stored_energy(const Scene& scene, const BondSet& bonds);

}  // namespace tribo::core
