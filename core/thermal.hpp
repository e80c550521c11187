// Heat (docs/model.md §5): per-disk temperature, generation from the energy each contact dissipates,
// conduction through contacts (H^d), intact bonds (H^c) and damaged bonds (H^e), explicit or implicit Euler
// with thermal sub-cycling, fixed-temperature walls, and the heat budget.
//
// Design note. Every disk (particles and wall disks) has a temperature and a heat capacity
// C_i = rho c pi r_i^2 L_z. The mechanics deposits heat every step into `pending` (half of psi D_alpha to
// each disk of contact alpha); every `every` mechanical steps a thermal step of dt = every h conducts and
// takes the pending heat in. Conduction is evaluated on interaction lists built from the current contacts
// and bonds, as (a, b, H) triplets, so the two integrators share them:
//   explicit: T_i += (pending_i + dt sum_j H_ij (T_j - T_i)) / C_i, each pair's flux added to one disk and
//             subtracted from the other (heat conserved to round-off); stable for dt <= min_i C_i / sum_j H_ij,
//             otherwise the step is split into as many equal sub-steps as the bound needs;
//   implicit: (C + dt L) T^n+1 = C T^n + pending, L the conductance Laplacian (Eigen SimplicialLDLT; a
//             fixed disk is a Dirichlet row), unconditionally stable.
// Boundary domains (paper §4.4, docs/model.md §5) are more nodes of the same network: each is a periodic grid of
// finite-volume cells (capacity rho c dx dy L_z, conductance k L_z (face) / (distance) to each neighbour),
// attached to its wall's frame (the lower one moves with the lower wall), rows growing away from the wall.
// The near row exchanges heat with the wall's disks, each disk with the cells under its diameter in
// proportion to the overlap, across half a row (the wall disks' temperature is the near-edge condition);
// the far row is linked across half a row to one held node at T0 (the far edge). So the heat a domain
// takes is removed from the wall disks, what reaches the far edge is Q_out, and both integrators, the
// bound and the budget need nothing of their own.
// A scene without a thermal section has thermal.enabled false: nothing is allocated, no pass runs.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/bonds.hpp"
#include "core/contacts.hpp"
#include "core/scene.hpp"

namespace tribo::core {

struct State;

// Discrete contact conductance H^d = 2 k a (docs/model.md §5, eq. 7-8), W/K, for a contact force per unit
// depth F (N/m, cohesion included; <= 0: no contact). a = sqrt(4 F r* / (pi E*)) is the Hertz half-width of
// a line contact; 2 k a is the point-contact formula the paper and LMGC90 use for it, so it does not scale
// with L_z (the paper's value at L_z = 1 mm). Kept as written, on purpose.
double conductance_hertz(double F_per_depth, double r_star, double E_star, double k);

// Bond conductance (eq. 15-17): H^c = pi k L_z / nu intact; damaged to beta, H^e = beta H^c in tension
// (R_n < 0) and beta H^c + (1 - beta) H^d in compression.
double conductance_bond(double H_c, double beta, bool tension, double H_d);

// The heat's evolving part, per node of Scene::heat (the disks, then the boundary domains' cells and far-edge
// nodes: their capacities, held nodes and links are fixed at t = 0); empty unless scene.thermal.enabled.
struct ThermalState {
  std::vector<double> T;            // K, every node
  std::vector<double> pending;      // J, generated since the last thermal step, per node
  int since = 0;                    // mechanical steps since the last thermal step
  double Q_gen = 0.0;               // J, generated (psi x dissipated), accumulated
  double Q_out = 0.0;               // J, heat that left through fixed-temperature disks (in: negative)
  double deficit_lost = 0.0;        // J, <= 0: the carried deficits of the interactions that ended with one (heat
                                    // deposited ahead of a dissipation that never came; docs/model.md §5)
  double E_internal0 = 0.0;         // J, internal energy at t = 0 (relative to T0)
  double dt_bound = 0.0;            // s, explicit stability bound at the last thermal step
  std::int64_t thermal_steps = 0;   // thermal steps done
  std::int64_t substeps = 0;        // explicit sub-steps done (> thermal_steps when the bound split steps)

  bool enabled() const { return !T.empty(); }
  friend bool operator==(const ThermalState&, const ThermalState&) = default;
};

// The conduction network of the current thermal step, as (a, b, H) triplets, and the integrators' buffers:
// a per-step cache (core::Workspace::conduction), rebuilt from the step's contacts and bonds at each
// thermal step, never saved.
struct ConductionWork {
  std::vector<std::int32_t> ia, ib;
  std::vector<double> H;            // W/K
  std::vector<double> scratch;      // per node, reused by the integrators
  bool built = false;               // the list is there (with mechanics off it is built once)
  struct Solver;                    // implicit: the Eigen factorization, kept between thermal steps
  std::unique_ptr<Solver> solver;

  ConductionWork();
  ~ConductionWork();
  ConductionWork(ConductionWork&&) noexcept;
  ConductionWork& operator=(ConductionWork&&) noexcept;
  // A copy has the lists but no factorization (a cache: the next implicit step factorizes again).
  ConductionWork(const ConductionWork& o);
  ConductionWork& operator=(const ConductionWork& o);
};

// Builds the heat network (scene.heat: capacities, held disks, boundary domains) and the thermal state (T = T0,
// held disks at their temperature) when the scene has heat; else leaves both empty. Call after the bonds are
// created (core::assemble does). With scene.thermal.integrator_auto, sets scene.thermal.integrator: explicit
// when the thermal step is within 0.9 of the explicit bound at t = 0, else implicit.
void init_thermal(Scene& scene, State& state);

// Internal energy of the free (non-fixed) disks relative to T0, including heat pending deposit, J.
double internal_energy(const Scene& scene, const ThermalState& th);

// Relative defect of the heat balance Q_gen = (E_internal - E_internal0) + Q_out (0 when nothing moved).
double heat_residual(const Scene& scene, const ThermalState& th);

// Deposits the step's dissipation `d` (J) of the interaction of disks a and b, which carries the deficit `c`
// (<= 0; docs/model.md §5): x = c + d, psi max(0, x) / 2 on each disk, and c = min(0, x). A step in which the
// interaction hands energy back (d < 0: the constraints act at the position level) deposits nothing and
// leaves the interaction owing that much dissipation, repaid first by its later steps.
inline void deposit_heat(const Scene& scene, ThermalState& th, Index a, Index b, double d, double& c) {
  const double x = c + d;
  c = std::min(0.0, x);
  if (!(x > 0.0)) return;
  const double q = 0.5 * scene.thermal.psi * x;
  th.pending[static_cast<std::size_t>(a)] += q;
  th.pending[static_cast<std::size_t>(b)] += q;
  th.Q_gen += 2.0 * q;
}

// One thermal step of dt if `every` mechanical steps have passed since the last (call once per mechanical
// step, after it; with mechanics off, call with every = 1 and dt = h). Builds the conductances from the
// step's contacts and bonds, integrates, and updates the budget. Returns false when an explicit step
// would need more than scene.thermal.max_substeps sub-steps (the caller stops with a clear message).
bool thermal_step(const Scene& scene, State& state, const ContactRecords& contacts, const BondRecords& bonds,
                  ConductionWork& work);

// The explicit stability bound min_i C_i / sum_j H_ij over the free disks for the interactions in `work`, s
// (infinite when nothing conducts).
double explicit_bound(const ThermalNetwork& net, ConductionWork& work);

// Builds work.ia/ib/H from the step's contacts and the state's bonds with their step records (docs/model.md
// §5 conductances).
void build_conductances(const Scene& scene, const State& state, const ContactRecords& contacts,
                        const BondRecords& bonds, ConductionWork& work);

}  // namespace tribo::core
