// The immutable scene the core consumes: particle constants, walls, laws, solver settings, and what t = 0 fixes
// (the bonds' pairs, the heat network) (docs/model.md §1-5).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

namespace tribo::core {

using Index = std::int32_t;

// Lengths whose default is a fraction of the mean particle radius r_mean (the deck's derived defaults,
// docs/deck.md; io/schema.cpp declares them from these, core::assemble and the deck apply them).
inline constexpr double alert_per_r_mean = 0.05;           // detection.alert
inline constexpr double skin_per_r_mean = 0.5;             // detection.skin
inline constexpr double d_w_per_r_mean = 0.005;            // a cohesive law's d_w
inline constexpr double bond_distance_per_r_mean = 0.01;   // a czm law's bond_distance

// How one wall degree of freedom is driven (docs/model.md §2): the drive kinds and their hooks, all here. A
// held dof (velocity, oscillation) has zero inverse mass and its velocity imposed at each step's end; a free dof
// (force) moves under its applied force, the contacts and gravity. The deck's keys of each kind are declared in
// io/drive_params.hpp.
enum class DofMode : std::uint8_t {
  velocity,     // imposed velocity: `value` in m/s (x, y) or rad/s (rotation)
  force,        // free under an applied force: `value` in N (x, y) or N m (rotation), plus gravity
  oscillation,  // imposed reciprocating motion (fretting): displacement `value` sin(2 pi frequency t) from the
                // start, `value` the amplitude in m (x, y) or rad (rotation)
};

struct WallDof {
  DofMode mode = DofMode::velocity;
  double value = 0.0;      // m/s | rad/s (velocity), N | N m (force) or m | rad (oscillation), see DofMode
  double ramp = 0.0;       // s, force only: the force rises linearly from 0 to `value` over [0, ramp] (0: at once)
  double frequency = 0.0;  // Hz, oscillation only

  // Free under a force (a nonzero inverse mass), or held at an imposed velocity.
  bool free() const { return mode == DofMode::force; }

  // The imposed velocity at time t, m/s or rad/s (a held dof).
  double velocity_at(double t) const {
    if (mode != DofMode::oscillation) return value;
    const double omega = 2.0 * std::numbers::pi * frequency;
    return value * omega * std::cos(omega * t);
  }

  // The applied force at time t, N or N m (force mode): value min(1, t / ramp).
  double force_at(double t) const { return ramp > 0.0 && t < ramp ? value * (t / ramp) : value; }

  // The velocity at the end of a step [t, t + h] before the contacts' impulses: the imposed one (held), or the
  // velocity v at t plus the step's impulse of the applied force, integrated by the theta-method
  // ((1 - theta) F(t) + theta F(t + h)) when ramped, and of gravity g, on `inertia` (mass or moment).
  double free_velocity(double v, double t, double h, double theta, double inertia, double g) const {
    if (!free()) return velocity_at(t + h);
    const double F = ramp > 0.0 ? (1.0 - theta) * force_at(t) + theta * force_at(t + h) : value;
    return v + h * (F / inertia + g);
  }
};

// Interaction laws (docs/model.md §4). Each contact group uses exactly one, fixed when the scene is built.
enum class LawKind : std::uint8_t {
  coulomb,   // §4.1 unilateral contact with Coulomb friction (IQS_CLB)
  cohesive,  // §4.2 cohesive unilateral law (IQS_WET_DS_CLB)
  czm,       // §4.3 cohesive zone model with damage, cohesive law once broken (IQS_WET_CZM)
};

struct Law {
  LawKind kind = LawKind::coulomb;
  double mu = 0.0;            // -, Coulomb friction coefficient
  double e = 0.0;             // -, coulomb: Newton's normal restitution coefficient (§4.1); 0: the inelastic
                              // quasi-shock, a pair kept from penetrating from its predicted gap
  double gamma = 0.0;         // N, cohesion force on the slice (§4.2)
  double d_w = 0.0;           // m, attraction distance (§4.2)
  double C_n = 0.0;           // Pa/m, CZM normal stiffness (§4.3)
  double C_t = 0.0;           // Pa/m, CZM tangential stiffness
  double w = 0.0;             // J/m^2, decohesion energy
  double b = 0.0;             // N s/m (= J s/m^2), damage viscosity
  double beta_break = 0.01;   // -, a bond with beta below this is broken
  double loss_gap = HUGE_VAL; // m, a bond whose gap exceeds this is lost (LMGC90's alert distance;
                              // docs/model.md §4.3); infinite: bonds are persistent
  double bond_distance = 0.0; // m, pairs with gap below this are bonded at t = 0
};

// A rigid wall: a cluster of glued disks moving as one body (docs/model.md §2, "rough walls").
struct Wall {
  std::string name;                // deck name, e.g. "lower", "upper"
  std::array<WallDof, 3> dof{};    // x, y, rotation
  double mass = 0.0;               // kg
  double inertia = 0.0;            // kg m^2, about the wall's reference point
  Index first_disk = 0;            // the wall's disks are [first_disk, first_disk + disk_count)
  Index disk_count = 0;
  Index law = 0;                   // index into Scene::laws for sample-wall contacts
  double line_y = 0.0;             // m, the wall's base line (its row's centre line in the deck's cell
                                   // frame: y = 0 lower, y = packing.height upper) relative to its reference
                                   // point; rough walls have disks on both sides of it (docs/model.md §2)
};

// Nonlinear Gauss-Seidel settings (docs/model.md §3).
// How the sweeps are accelerated (core/nlgs.hpp, docs/model.md §3): plain sweeps; Anderson acceleration of the
// sweep's fixed-point map (Walker and Ni 2011, type II); the nonsmooth nonlinear conjugate gradient (NNCG,
// Silcowitz, Niebe and Erleben 2010).
enum class Acceleration : std::uint8_t { none, anderson, nncg };
// How the implicit damage closes a step's solve (core/nlgs.hpp, docs/model.md §4.3). Both re-evaluate beta at
// a converged check and apply only moves larger than damage_tol. recheck: when that changed a bond, the Quad
// residual is taken again at once on the new operators, and the solve ends if it is still below tol (else the
// sweeps go on). fixed_point: the sweeps go on after every change, until a converged check changes no bond.
enum class DamageScheme : std::uint8_t { recheck, fixed_point };

struct SolverSettings {
  double tol = 1.666e-4;       // -, LMGC90 `Quad` tolerance
  int max_sweeps = 1000;       // sweep cap per step
  int check_every = 10;        // sweeps between convergence checks
  double relaxation = 1.0;     // -, omega of the sweep: R <- R + omega (R_local - R), projected (LMGC90's RELAX)
  bool cap_is_error = false;   // a step reaching the cap stops the run (else: counted, warned)
  double damage_tol = 1e-6;    // -, a move of a bond's beta smaller than this share of itself is not applied
  DamageScheme damage_scheme = DamageScheme::recheck;
  Acceleration acceleration = Acceleration::anderson;
  int depth = 3;               // Anderson: sweeps remembered (1-8)
  bool predict_checks = true;  // accelerated: check also when the sweep's own Quad residual predicts convergence
  int stall_after = 0;         // Anderson: sweeps past which a step whose change has not fallen by a tenth in 50
                               // has stalled and goes on with plain sweeps relaxed at stall_relaxation (0: never)
  double stall_relaxation = 1.5;  // -, their omega (0: the history is kept; 1: plain)
};

struct Material {
  double rho = 1750.0;   // kg/m^3
  double E = 3.0e9;      // Pa, Young's modulus
  double nu = 0.25;      // -, Poisson's ratio
  double k_th = 10.0;    // W/(m K), thermal conductivity
  double c = 1500.0;     // J/(kg K), specific heat
};

// Heat (docs/model.md §5, core/thermal.hpp); off unless the deck has a thermal section.
enum class ThermalIntegrator : std::uint8_t { explicit_euler, implicit_euler };
struct ThermalSettings {
  bool enabled = false;
  double T0 = 300.0;             // K, initial and reference temperature
  double psi = 1.0;              // -, share of the dissipated energy that becomes heat
  ThermalIntegrator integrator = ThermalIntegrator::explicit_euler;
  bool integrator_auto = false;  // pick at t = 0: explicit if its step is within the bound, else implicit
  int every = 100;               // mechanical steps per thermal step (dt_th = every h)
  double nu = 0.0;               // -, coordination of H^c = pi k L_z / nu; 0: the sample's mean at t = 0
  bool nu_pair = false;          // nu: the mean of the two particles' own bond counts at t = 0
  int max_substeps = 1000;       // explicit: a thermal step split into more sub-steps than this stops the run
  std::vector<double> wall_T;    // K, per wall: its disks held at this temperature; NaN: free
  double hold_below = -1e300;    // m, disks with centre y below this are held at hold_T
  double hold_T = 0.0;           // K
  // Boundary domains (paper §4.4): continuum grids below wall "lower" and above wall "upper".
  bool domains = false;
  double domain_height = 0.0;    // m, H_dom: near edge (the wall's disk centres) to far edge (held at T0)
  int domain_cells_x = 0;        // cells across the period (0: one per wall disk)
  double domain_first_dy = 0.0;  // m, height of the row next to the wall (0: the wall disks' mean diameter)
  double domain_growth = 1.0;    // -, each row this much taller than the one before it (>= 1)
};

// Key of an unordered disk pair (a < b): (a << 32) | b.
using PairKey = std::uint64_t;
inline PairKey pair_key(Index a, Index b) {
  return (static_cast<PairKey>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// The bonds as created at t = 0 (docs/model.md §4.3, core::create_bonds): which pairs, their law, surface and
// stress-free gap, fixed for the run. Their evolving part (beta, jumps, broken, impulses) is State::bonds, in
// the same bond order. Empty when no law is czm.
struct BondTopology {
  std::vector<Index> disk_a, disk_b;      // a < b
  std::vector<Index> law;                 // index into Scene::laws
  std::vector<double> S;                  // m^2, bond surface L_z r_a r_b / (r_a + r_b)
  std::vector<double> g0;                 // m, max(0, gap) when bonded: the bond is stress-free there, and its
                                          // normal opening is u_n = max(0, g - g0) (docs/model.md §4.3)
  std::vector<PairKey> sorted_keys;       // keys of all bonds, sorted, and the bond of each
  std::vector<Index> sorted_bond;
  std::vector<std::int32_t> n0;           // per particle: bonds at t = 0 (beta_i, eq. 18)

  std::size_t size() const { return disk_a.size(); }
  bool empty() const { return disk_a.empty(); }
  // The bond of the pair (a, b), or -1.
  Index find(Index a, Index b) const;
  friend bool operator==(const BondTopology&, const BondTopology&) = default;
};

// One boundary domain's grid (docs/model.md §5; cell (i, j) is node first + j nx + i; row 0 next to the wall).
struct ThermalDomain {
  Index wall = 0;
  Index first = 0;                  // node of cell (0, 0)
  int nx = 0, ny = 0;
  double x0 = 0.0, dx = 0.0;        // m, cell columns in the wall's frame: [x0 + i dx, x0 + (i + 1) dx)
  double side = 1.0;                // +1: above the wall (upper), -1: below (lower)
  std::vector<double> dy;           // m, row heights, from the wall outwards
  friend bool operator==(const ThermalDomain&, const ThermalDomain&) = default;
};

// The heat network's constant part, built at t = 0 (core::init_thermal): its nodes (the disks, then the
// boundary domains' cells and far-edge nodes) with their capacities and which are held, the domains' grids
// and links. The temperatures and the budget are State::heat. Empty unless the scene has heat.
struct ThermalNetwork {
  std::vector<double> C;            // J/K, heat capacity of every node
  std::vector<std::uint8_t> fixed;  // 1: held at its fixed temperature
  Index n_disks = 0;                // nodes [0, n_disks) are the disks
  double nu_mean = 4.0;             // -, mean coordination of the sample at t = 0 (Scene::bonds.n0)
  std::vector<ThermalDomain> domains;
  std::vector<std::int32_t> link_a, link_b;  // the domains' links
  std::vector<double> link_H;       // W/K

  std::size_t nodes() const { return C.size(); }
  friend bool operator==(const ThermalNetwork&, const ThermalNetwork&) = default;
};

// Which disk group a disk belongs to: the sample (free particles) or a wall.
inline constexpr Index sample_group = -1;

// Disks are numbered: free particles first ([0, n_particles)), then the walls' disks in wall order.
// Bodies are numbered: free particles first (body i = disk i), then walls (body n_particles + w).
struct Scene {
  // --- disks (all, particles and wall disks) ---
  Index n_particles = 0;                 // free disks; also the number of particle bodies
  std::vector<double> r;                 // m, radius of each disk
  std::vector<Index> wall_of;            // sample_group for particles, wall index for wall disks
  std::vector<double> offset_x, offset_y; // m, wall disks: centre in the wall frame (0 for particles)

  // --- bodies (particles then walls); velocity-driven wall dofs have zero inverse mass ---
  std::vector<double> mass;              // kg (walls: Wall::mass)
  std::vector<double> inv_mx, inv_my;    // 1/kg, per translational dof
  std::vector<double> inv_I;             // 1/(kg m^2)

  std::vector<Wall> walls;
  // The walls by role (-1 when the scene has none): the sliding wall of a cell (the lower row) and the
  // loading one (the upper row, under pressure), named "lower" and "upper" in the deck. The friction,
  // the damage measures, the boundary domains and the preparation read them.
  Index lower_wall = -1, upper_wall = -1;
  std::vector<Law> laws;                 // referenced by sample_law and Wall::law
  Index sample_law = 0;                  // law for sample-sample contacts

  // --- geometry and fields ---
  double depth = 1.0e-3;                 // m, L_z: the 2D slice's thickness (docs/model.md §1)
  double period_x = 0.0;                 // m, period L in x; 0 = not periodic
  double gravity_x = 0.0, gravity_y = 0.0; // m/s^2
  Material material;

  // --- time stepping and solver ---
  double h = 1.0e-8;                     // s, time step
  double theta = 0.5;                    // -, Moreau-Jean theta in [0.5, 1]
  double bond_theta = 0.5;               // -, theta of the CZM bond springs (bonds.hpp), in [0.5, 1]
  std::int64_t n_steps = 0;              // steps to run
  double alert = 0.0;                    // m, a pair with predicted gap below this is a contact
  double skin = 0.0;                     // m, extra distance of the Verlet list (rebuild at skin/2)
  SolverSettings solver;
  bool mechanics = true;                 // false: bodies stay put, each step is one thermal step of h
  ThermalSettings thermal;

  // --- fixed at t = 0 from the initial configuration (core::assemble) ---
  BondTopology bonds;                    // the CZM bonds (their evolving part: State::bonds)
  ThermalNetwork heat;                   // the heat network's nodes and links (their temperatures: State::heat)

  Index n_disks() const { return static_cast<Index>(r.size()); }
  Index n_bodies() const { return n_particles + static_cast<Index>(walls.size()); }
  Index body_of(Index disk) const {
    return wall_of[disk] == sample_group ? disk : n_particles + wall_of[disk];
  }
  // The law (index into laws) between disks a and b: the sample law, or the wall's for a sample-wall pair.
  Index law_between(Index a, Index b) const {
    const Index wa = wall_of[a], wb = wall_of[b];
    if (wa == sample_group && wb == sample_group) return sample_law;
    return walls[wa == sample_group ? wb : wa].law;
  }
};

}  // namespace tribo::core
