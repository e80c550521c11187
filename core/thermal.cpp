// Heat: conductances, explicit and implicit Euler with sub-cycling, fixed-temperature walls, budget.
#include "core/thermal.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/measure.hpp"
#include "core/state.hpp"

namespace tribo::core {

struct ConductionWork::Solver {
  bool stale = true;  // the matrix needs assembling and factorizing (conductances changed)
  Eigen::SparseMatrix<double> A;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd rhs, x;
};

double conductance_hertz(double F_per_depth, double r_star, double E_star, double k) {
  if (!(F_per_depth > 0.0)) return 0.0;
  const double a = std::sqrt(4.0 * F_per_depth * r_star / (std::numbers::pi * E_star));
  return 2.0 * k * a;
}

double conductance_bond(double H_c, double beta, bool tension, double H_d) {
  return tension ? beta * H_c : beta * H_c + (1.0 - beta) * H_d;
}

namespace {

// Appends a node of capacity C at temperature T (held: a far edge).
Index add_node(ThermalNetwork& net, ThermalState& th, double C, double T, bool held) {
  th.T.push_back(T);
  net.C.push_back(C);
  th.pending.push_back(0.0);
  net.fixed.push_back(held ? 1 : 0);
  return static_cast<Index>(th.T.size() - 1);
}

void add_link(ThermalNetwork& net, Index a, Index b, double H) {
  net.link_a.push_back(a);
  net.link_b.push_back(b);
  net.link_H.push_back(H);
}

// Length of [a0, a1] inside [b0, b1], the first interval shifted by whole periods L (0: not periodic).
double overlap(double a0, double a1, double b0, double b1, double L) {
  double sum = 0.0;
  for (int shift = L > 0.0 ? -1 : 0; shift <= (L > 0.0 ? 1 : 0); ++shift) {
    sum += std::max(0.0, std::min(a1 + shift * L, b1) - std::max(a0 + shift * L, b0));
  }
  return sum;
}

// The boundary domain of wall w on side +1 (above) or -1 (below); see the design note in thermal.hpp.
// The grid is laid out in the wall's frame (disk offsets), so a sliding wall carries it; wall rotation
// is not followed (the cell's walls do not rotate).
void add_domain(const Scene& scene, Index w, double side, ThermalNetwork& net, ThermalState& th) {
  const ThermalSettings& ts = scene.thermal;
  const Material& m = scene.material;
  const Wall& wall = scene.walls[static_cast<std::size_t>(w)];
  const double k = m.k_th, Lz = scene.depth, L = scene.period_x;
  if (wall.disk_count == 0) return;
  // The wall's outer disks: those whose far side (towards the domain) is the wall's outermost point at
  // their own centre's x. Every disk of a straight row; of a rough wall, the row under its glued particles.
  std::vector<Index> outer;
  for (Index d = wall.first_disk; d < wall.first_disk + wall.disk_count; ++d) {
    const auto dd = static_cast<std::size_t>(d);
    const double u = scene.offset_x[dd], far = scene.offset_y[dd] + side * scene.r[dd];
    bool is_outer = true;
    for (Index e = wall.first_disk; e < wall.first_disk + wall.disk_count && is_outer; ++e) {
      const auto ee = static_cast<std::size_t>(e);
      if (e == d) continue;
      double dx = scene.offset_x[ee] - u;
      if (L > 0.0) dx -= L * std::round(dx / L);
      const double q = scene.r[ee] * scene.r[ee] - dx * dx;
      if (q > 0.0 && side * (scene.offset_y[ee] + side * std::sqrt(q) - far) > 0.0) is_outer = false;
    }
    if (is_outer) outer.push_back(d);
  }
  double lo = HUGE_VAL, hi = -HUGE_VAL, r_sum = 0.0;
  for (const Index d : outer) {
    const double u = scene.offset_x[static_cast<std::size_t>(d)], r = scene.r[static_cast<std::size_t>(d)];
    lo = std::min(lo, u - r);
    hi = std::max(hi, u + r);
    r_sum += r;
  }
  // Cells of about one outer-disk diameter across, whatever the wall's disk count.
  const double d_outer = 2.0 * r_sum / static_cast<double>(outer.size());
  const double span = L > 0.0 ? L : hi - lo;
  ThermalDomain dom;
  dom.wall = w;
  dom.side = side;
  dom.nx = ts.domain_cells_x > 0 ? ts.domain_cells_x : std::max(1, static_cast<int>(std::lround(span / d_outer)));
  dom.x0 = lo;
  dom.dx = span / dom.nx;
  const double dy0 = ts.domain_first_dy > 0.0 ? ts.domain_first_dy : d_outer;
  for (double total = 0.0, dy = dy0; total < ts.domain_height * (1.0 - 1e-12); dy *= ts.domain_growth) {
    dom.dy.push_back(std::min(dy, ts.domain_height - total));
    total += dom.dy.back();
  }
  dom.ny = static_cast<int>(dom.dy.size());
  const double rho_c = m.rho * m.c;
  dom.first = static_cast<Index>(th.T.size());
  for (int j = 0; j < dom.ny; ++j) {
    for (int i = 0; i < dom.nx; ++i) add_node(net, th, rho_c * dom.dx * dom.dy[static_cast<std::size_t>(j)] * Lz, ts.T0, false);
  }
  const Index far = add_node(net, th, 0.0, ts.T0, true);
  auto cell = [&](int i, int j) { return dom.first + j * dom.nx + i; };
  const bool periodic = L > 0.0;
  for (int j = 0; j < dom.ny; ++j) {
    const double dy = dom.dy[static_cast<std::size_t>(j)];
    for (int i = 0; i < dom.nx; ++i) {
      if (i + 1 < dom.nx || (periodic && dom.nx > 1)) add_link(net, cell(i, j), cell((i + 1) % dom.nx, j), k * Lz * dy / dom.dx);
      if (j + 1 < dom.ny) {
        add_link(net, cell(i, j), cell(i, j + 1), k * Lz * dom.dx / (0.5 * (dy + dom.dy[static_cast<std::size_t>(j) + 1])));
      } else {
        add_link(net, cell(i, j), far, k * Lz * dom.dx / (0.5 * dy));  // far edge at T0
      }
    }
  }
  // Near edge: each outer disk to the cells under its diameter, across half the first row.
  for (const Index d : outer) {
    const double u = scene.offset_x[static_cast<std::size_t>(d)], r = scene.r[static_cast<std::size_t>(d)];
    for (int i = 0; i < dom.nx; ++i) {
      const double c0 = dom.x0 + i * dom.dx;
      const double w_ov = overlap(u - r, u + r, c0, c0 + dom.dx, L);
      if (w_ov > 0.0) add_link(net, d, cell(i, 0), k * Lz * w_ov / (0.5 * dom.dy[0]));
    }
  }
  net.domains.push_back(std::move(dom));
}

}  // namespace

ConductionWork::ConductionWork() = default;
ConductionWork::~ConductionWork() = default;
ConductionWork::ConductionWork(ConductionWork&&) noexcept = default;
ConductionWork& ConductionWork::operator=(ConductionWork&&) noexcept = default;
ConductionWork::ConductionWork(const ConductionWork& o)
    : ia(o.ia), ib(o.ib), H(o.H), scratch(o.scratch), built(o.built) {}
ConductionWork& ConductionWork::operator=(const ConductionWork& o) {
  if (this != &o) *this = ConductionWork(o);
  return *this;
}

void init_thermal(Scene& scene, State& state) {
  ThermalNetwork& net = scene.heat;
  ThermalState& th = state.heat;
  net = ThermalNetwork{};
  th = ThermalState{};
  state.bonds.deficit.clear();
  if (!scene.thermal.enabled) return;
  state.bonds.deficit.assign(state.bonds.size(), 0.0);
  if (state.contacts.cand_deficit.size() != state.contacts.cand_a.size())
    state.contacts.cand_deficit.assign(state.contacts.cand_a.size(), 0.0);
  const std::size_t n = scene.r.size();
  const Material& m = scene.material;
  net.n_disks = static_cast<Index>(n);
  th.T.assign(n, scene.thermal.T0);
  net.C.resize(n);
  th.pending.assign(n, 0.0);
  net.fixed.assign(n, 0);
  for (std::size_t d = 0; d < n; ++d) {
    net.C[d] = m.rho * m.c * std::numbers::pi * scene.r[d] * scene.r[d] * scene.depth;
    const Index w = scene.wall_of[d];
    if (w != sample_group && w < static_cast<Index>(scene.thermal.wall_T.size()) &&
        !std::isnan(scene.thermal.wall_T[static_cast<std::size_t>(w)])) {
      net.fixed[d] = 1;
      th.T[d] = scene.thermal.wall_T[static_cast<std::size_t>(w)];
    }
    if (state.disk_y[d] < scene.thermal.hold_below) {
      net.fixed[d] = 1;
      th.T[d] = scene.thermal.hold_T;
    }
  }
  if (scene.thermal.domains) {
    const Index lower = scene.lower_wall, upper = scene.upper_wall;
    if (lower >= 0) add_domain(scene, lower, -1.0, net, th);
    if (upper >= 0) add_domain(scene, upper, +1.0, net, th);
  }
  // Mean coordination at t = 0 from the particles' bond counts (docs/model.md §5: LMGC90 takes the packing's).
  double sum = 0.0;
  for (const std::int32_t n0 : scene.bonds.n0) sum += n0;
  net.nu_mean = scene.n_particles > 0 && sum > 0.0 ? sum / scene.n_particles : 4.0;
  th.E_internal0 = internal_energy(scene, th);
  // The network at t = 0 (bonds at rest, no contacts yet): the bound the first step starts from.
  ConductionWork work;
  build_conductances(scene, state, ContactRecords{}, BondRecords{}, work);
  th.dt_bound = explicit_bound(net, work);
  if (!scene.thermal.integrator_auto) return;
  const double dt = (scene.mechanics ? std::max(1, scene.thermal.every) : 1) * scene.h;
  scene.thermal.integrator = dt <= 0.9 * th.dt_bound ? ThermalIntegrator::explicit_euler : ThermalIntegrator::implicit_euler;
}

double internal_energy(const Scene& scene, const ThermalState& th) {
  const ThermalNetwork& net = scene.heat;
  double e = 0.0;
  for (std::size_t d = 0; d < th.T.size(); ++d) {
    if (!net.fixed[d]) e += net.C[d] * (th.T[d] - scene.thermal.T0) + th.pending[d];
  }
  return e;
}

double heat_residual(const Scene& scene, const ThermalState& th) {
  const double dE = internal_energy(scene, th) - th.E_internal0;
  // Scale: the heat that moved, or the heat content itself (a closed sample that only conducts).
  const ThermalNetwork& net = scene.heat;
  double content = 0.0;
  for (std::size_t d = 0; d < th.T.size(); ++d) {
    if (!net.fixed[d]) content += net.C[d] * std::abs(th.T[d] - scene.thermal.T0);
  }
  const double scale = std::max({std::abs(th.Q_gen), std::abs(th.Q_out), std::abs(dE), content});
  return scale > 0.0 ? (th.Q_gen - dE - th.Q_out) / scale : 0.0;
}

void build_conductances(const Scene& scene, const State& state, const ContactRecords& contacts,
                        const BondRecords& records, ConductionWork& work) {
  const ThermalNetwork& net = scene.heat;
  work.ia.clear();
  work.ib.clear();
  work.H.clear();
  work.built = true;
  const Material& m = scene.material;
  const double k = m.k_th, Lz = scene.depth, h = scene.h;
  const double E_star = m.E / (2.0 * (1.0 - m.nu * m.nu));  // two disks of one material
  auto r_star = [&](Index a, Index b) {
    const double ra = scene.r[static_cast<std::size_t>(a)], rb = scene.r[static_cast<std::size_t>(b)];
    return ra * rb / (ra + rb);
  };
  auto add = [&](Index a, Index b, double H) {
    if (!(H > 0.0)) return;
    work.ia.push_back(a);
    work.ib.push_back(b);
    work.H.push_back(H);
  };
  // Contacts (third body, broken bonds, walls): H^d with the force per unit depth, cohesion included.
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    const Contact& ct = contacts.hot[c];
    const Index a = contacts.disk_a[c], b = contacts.disk_b[c];
    const double F = (ct.R_n + ct.shift) / h / Lz;
    add(a, b, conductance_hertz(F, r_star(a, b), E_star, k));
  }
  // Intact bonds: H^e from beta and the bond's normal impulse (this step's record, none with mechanics off).
  const BondTopology& topo = scene.bonds;
  const BondSet& bonds = state.bonds;
  std::size_t q = 0;
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (bonds.broken[b]) continue;
    while (q < records.size() && static_cast<std::size_t>(records.bond[q]) < b) ++q;
    const double R_n = q < records.size() && static_cast<std::size_t>(records.bond[q]) == b ? records.hot[q].R_n : 0.0;
    const Index da = topo.disk_a[b], db = topo.disk_b[b];
    double nu = scene.thermal.nu > 0.0 ? scene.thermal.nu : net.nu_mean;
    if (scene.thermal.nu <= 0.0 && scene.thermal.nu_pair) {  // the particles' own counts (a < b: a is one)
      const double na = topo.n0[static_cast<std::size_t>(da)];
      nu = db < scene.n_particles ? 0.5 * (na + topo.n0[static_cast<std::size_t>(db)]) : na;
    }
    const double H_c = std::numbers::pi * k * Lz / nu;
    const double F = R_n / h / Lz;
    const double H_d = conductance_hertz(F, r_star(da, db), E_star, k);
    add(da, db, conductance_bond(H_c, bonds.beta[b], R_n < 0.0, H_d));
  }
  // The boundary domains' links (constant: the grids move with their walls).
  work.ia.insert(work.ia.end(), net.link_a.begin(), net.link_a.end());
  work.ib.insert(work.ib.end(), net.link_b.begin(), net.link_b.end());
  work.H.insert(work.H.end(), net.link_H.begin(), net.link_H.end());
}

double explicit_bound(const ThermalNetwork& net, ConductionWork& work) {
  std::vector<double>& sum = work.scratch;  // sum_j H_ij per node
  sum.assign(net.nodes(), 0.0);
  for (std::size_t p = 0; p < work.H.size(); ++p) {
    sum[static_cast<std::size_t>(work.ia[p])] += work.H[p];
    sum[static_cast<std::size_t>(work.ib[p])] += work.H[p];
  }
  double bound = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d < sum.size(); ++d) {
    if (!net.fixed[d] && sum[d] > 0.0) bound = std::min(bound, net.C[d] / sum[d]);
  }
  return bound;
}

namespace {

// Explicit Euler over dt with the pending heat deposited in the first sub-step.
void explicit_steps(const ThermalNetwork& net, ThermalState& th, ConductionWork& work, double dt, int n_sub) {
  const double ds = dt / n_sub;
  std::vector<double>& dQ = work.scratch;
  dQ.resize(th.T.size());
  for (int s = 0; s < n_sub; ++s) {
    std::fill(dQ.begin(), dQ.end(), 0.0);
    if (s == 0) std::copy(th.pending.begin(), th.pending.end(), dQ.begin());
    for (std::size_t p = 0; p < work.H.size(); ++p) {
      const std::size_t a = static_cast<std::size_t>(work.ia[p]), b = static_cast<std::size_t>(work.ib[p]);
      const double q = ds * work.H[p] * (th.T[b] - th.T[a]);  // J, from b to a
      dQ[a] += q;
      dQ[b] -= q;
    }
    for (std::size_t d = 0; d < th.T.size(); ++d) {
      if (net.fixed[d]) {
        th.Q_out += dQ[d];  // what reached a held disk leaves the sample
      } else {
        th.T[d] += dQ[d] / net.C[d];
      }
    }
  }
  th.substeps += n_sub;
}

// Backward Euler over dt: (C/dt + L) T' = C/dt T + pending/dt on the free disks, held disks Dirichlet.
void implicit_step(const ThermalNetwork& net, ThermalState& th, ConductionWork& work, double dt) {
  if (!work.solver) work.solver = std::make_unique<ConductionWork::Solver>();
  ConductionWork::Solver& sv = *work.solver;
  const Eigen::Index n = static_cast<Eigen::Index>(th.T.size());
  if (sv.stale) {  // C + dt L on the free disks, identity rows for the held ones
    sv.triplets.clear();
    for (Eigen::Index d = 0; d < n; ++d) {
      const std::size_t u = static_cast<std::size_t>(d);
      sv.triplets.emplace_back(d, d, net.fixed[u] ? 1.0 : net.C[u]);
    }
    for (std::size_t p = 0; p < work.H.size(); ++p) {
      const Eigen::Index a = work.ia[p], b = work.ib[p];
      const bool fa = net.fixed[static_cast<std::size_t>(a)], fb = net.fixed[static_cast<std::size_t>(b)];
      const double g = dt * work.H[p];
      if (!fa) sv.triplets.emplace_back(a, a, g);
      if (!fb) sv.triplets.emplace_back(b, b, g);
      if (!fa && !fb) {
        sv.triplets.emplace_back(a, b, -g);
        sv.triplets.emplace_back(b, a, -g);
      }
    }
    sv.A.resize(n, n);
    sv.A.setFromTriplets(sv.triplets.begin(), sv.triplets.end());
    sv.ldlt.compute(sv.A);
    sv.stale = false;
  }
  // Right-hand side; symmetric: a held disk's coupling moves to the free disk's side.
  sv.rhs.resize(n);
  for (Eigen::Index d = 0; d < n; ++d) {
    const std::size_t u = static_cast<std::size_t>(d);
    sv.rhs[d] = net.fixed[u] ? th.T[u] : net.C[u] * th.T[u] + th.pending[u];
  }
  for (std::size_t p = 0; p < work.H.size(); ++p) {
    const Eigen::Index a = work.ia[p], b = work.ib[p];
    const bool fa = net.fixed[static_cast<std::size_t>(a)], fb = net.fixed[static_cast<std::size_t>(b)];
    const double g = dt * work.H[p];
    if (fb && !fa) sv.rhs[a] += g * th.T[static_cast<std::size_t>(b)];
    if (fa && !fb) sv.rhs[b] += g * th.T[static_cast<std::size_t>(a)];
  }
  sv.x = sv.ldlt.solve(sv.rhs);
  // Heat into the held disks over the step, from the new temperatures, and their own pending heat.
  for (std::size_t p = 0; p < work.H.size(); ++p) {
    const std::size_t a = static_cast<std::size_t>(work.ia[p]), b = static_cast<std::size_t>(work.ib[p]);
    const double flow = dt * work.H[p] * (sv.x[static_cast<Eigen::Index>(b)] - sv.x[static_cast<Eigen::Index>(a)]);
    if (net.fixed[a] && !net.fixed[b]) th.Q_out += flow;
    if (net.fixed[b] && !net.fixed[a]) th.Q_out -= flow;
  }
  for (std::size_t d = 0; d < th.T.size(); ++d) {
    if (net.fixed[d]) {
      th.Q_out += th.pending[d];
    } else {
      th.T[d] = sv.x[static_cast<Eigen::Index>(d)];
    }
  }
  th.substeps += 1;
}

}  // namespace

bool thermal_step(const Scene& scene, State& state, const ContactRecords& contacts, const BondRecords& bonds,
                  ConductionWork& work) {
  ThermalState& th = state.heat;
  const int every = scene.mechanics ? std::max(1, scene.thermal.every) : 1;
  if (++th.since < every) return true;
  th.since = 0;
  const double dt = every * scene.h;
  // With mechanics off nothing a conductance depends on moves: the first step's list, bound and (implicit)
  // factorization serve every step.
  if (scene.mechanics || !work.built) {
    build_conductances(scene, state, contacts, bonds, work);
    th.dt_bound = explicit_bound(scene.heat, work);
    if (work.solver) work.solver->stale = true;
  }
  if (scene.thermal.integrator == ThermalIntegrator::implicit_euler) {
    implicit_step(scene.heat, th, work, dt);
  } else {
    // Sub-cycled to 0.9 of the bound, so that the explicit scheme stays stable as conductances grow.
    const double n = std::ceil(dt / (0.9 * th.dt_bound));
    if (n > scene.thermal.max_substeps) return false;
    explicit_steps(scene.heat, th, work, dt, std::max(1, static_cast<int>(n)));
  }
  std::fill(th.pending.begin(), th.pending.end(), 0.0);
  ++th.thermal_steps;
  return true;
}

}  // namespace tribo::core
