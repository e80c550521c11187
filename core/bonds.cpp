// Cohesive-zone bonds: creation at t = 0, per-step records, the implicit-spring local solve, damage.
#include "core/bonds.hpp"

#include <algorithm>
#include <cmath>

#include "core/detection.hpp"
#include "core/local.hpp"
#include "core/state.hpp"
#include "core/thermal.hpp"

namespace tribo::core {
namespace {

// Total impulse (spring + unilateral part) of a bond with the other contacts frozen, U its current
// relative velocity.
inline Impulse solve_bond(const BondContact& c, const LocalVelocity& U) {
  // Condensed free velocity b' = A U - W' R + d; the unilateral condition is on U_n + u_n / h.
  // (A W K u* = W' K u*, so b' = A U + W' (K u* - R).)
  const double q_n = c.Ku_n - c.R_n, q_t = c.Ku_t - c.R_t;
  const double bp_n = c.A_nn * U.n + c.A_nt * U.t + (c.Wp_nn * q_n + c.Wp_nt * q_t);
  const double bp_t = c.A_tn * U.n + c.A_tt * U.t + (c.Wp_nt * q_n + c.Wp_tt * q_t);
  const Impulse ru = signorini_coulomb(bp_n + c.gap_rate, bp_t, c.Wp_nn, c.Wp_nt, c.Wp_tt, c.inv_Wp_nn, c.mu);
  const double Un = bp_n + c.Wp_nn * ru.n + c.Wp_nt * ru.t;
  const double Ut = bp_t + c.Wp_nt * ru.n + c.Wp_tt * ru.t;
  return {c.Ku_n + c.hK_n * Un + ru.n, c.Ku_t + c.hK_t * Ut + ru.t};
}

// End-of-step jumps of a bond at the bodies' current velocities.
struct Jumps {
  double n, t;  // m
};
inline Jumps end_jumps(const BondContact& c, const BondGeometry& g, const SolverBody& bi, const SolverBody& bj,
                       double h, double theta) {
  const LocalVelocity U = relative_velocity(c, bi, bj);
  return {g.u_n + h * ((1.0 - theta) * g.U0_n + theta * U.n), g.u_t + h * ((1.0 - theta) * g.U0_t + theta * U.t)};
}

// Energy of a bond spring of surface S at damage beta and openings (n, t), n of either sign: what
// stored_energy() sums, and what a bond that breaks releases.
inline double spring_energy(const Law& law, double S, double beta, double n, double t) {
  return 0.5 * S * beta * beta * (law.C_n * n * n + law.C_t * t * t);
}

// Damage from beta at t_n (docs/model.md §4.3): b = 0: min(beta_n, w / Y); b > 0: implicit Euler of
// b dbeta/dt = -(w - beta Y)_-, accepted when beta_n Y >= w and the result does not heal.
inline double damaged_beta(const Law& law, double beta_n, const Jumps& e, double h) {
  const double open = std::max(0.0, e.n);
  const double Y = law.C_n * open * open + law.C_t * e.t * e.t;
  if (!(beta_n * Y >= law.w)) return beta_n;
  if (law.b == 0.0) return std::min(beta_n, law.w / Y);
  const double b_star = (h * law.w + law.b * beta_n) / (law.b + h * Y);
  return std::min(beta_n, b_star);
}

}  // namespace

Index BondTopology::find(Index a, Index b) const {
  if (a > b) std::swap(a, b);
  const PairKey key = pair_key(a, b);
  const auto it = std::lower_bound(sorted_keys.begin(), sorted_keys.end(), key);
  if (it == sorted_keys.end() || *it != key) return -1;
  return sorted_bond[static_cast<std::size_t>(it - sorted_keys.begin())];
}

void create_bonds(Scene& scene, State& state) {
  BondTopology& topo = scene.bonds;
  BondSet& bonds = state.bonds;
  topo = BondTopology{};
  bonds = BondSet{};
  double reach = 0.0;
  bool any = false;
  for (const Law& law : scene.laws) {
    if (law.kind != LawKind::czm) continue;
    any = true;
    reach = std::max(reach, law.bond_distance);
  }
  topo.n0.assign(static_cast<std::size_t>(scene.n_particles), 0);
  if (!any || scene.r.size() < 2) return;
  // Candidate pairs within the largest bonding distance: the Verlet builder with alert = reach, no skin.
  Scene probe_scene;
  probe_scene.r = scene.r;
  probe_scene.wall_of = scene.wall_of;
  probe_scene.n_particles = scene.n_particles;
  probe_scene.walls = scene.walls;
  probe_scene.period_x = scene.period_x;
  probe_scene.alert = reach;
  probe_scene.skin = 0.0;
  ContactSet probe;
  CellGrid grid;
  build_verlet_list(probe_scene, state.disk_x, state.disk_y, probe, grid);
  for (std::size_t k = 0; k < probe.cand_a.size(); ++k) {
    Index a = probe.cand_a[k], b = probe.cand_b[k];
    if (a > b) std::swap(a, b);
    const Index li = scene.law_between(a, b);
    const Law& law = scene.laws[static_cast<std::size_t>(li)];
    if (law.kind != LawKind::czm) continue;
    const double dx = min_image(state.disk_x[b] - state.disk_x[a], scene.period_x);
    const double dy = state.disk_y[b] - state.disk_y[a];
    const double g = std::sqrt(dx * dx + dy * dy) - scene.r[a] - scene.r[b];
    if (!(g < law.bond_distance)) continue;
    topo.disk_a.push_back(a);
    topo.disk_b.push_back(b);
    topo.law.push_back(li);
    topo.S.push_back(scene.depth * scene.r[a] * scene.r[b] / (scene.r[a] + scene.r[b]));
    topo.g0.push_back(std::max(0.0, g));
    bonds.beta.push_back(1.0);
    bonds.u_t.push_back(0.0);
    bonds.open_n.push_back(0.0);
    bonds.open_t.push_back(0.0);
    bonds.broken.push_back(0);
    bonds.R_n.push_back(0.0);
    bonds.R_t.push_back(0.0);
    if (a < scene.n_particles) ++topo.n0[static_cast<std::size_t>(a)];
    if (b < scene.n_particles) ++topo.n0[static_cast<std::size_t>(b)];
  }
  const std::size_t n = topo.size();
  std::vector<std::pair<PairKey, Index>> keyed(n);
  for (std::size_t k = 0; k < n; ++k) keyed[k] = {pair_key(topo.disk_a[k], topo.disk_b[k]), static_cast<Index>(k)};
  std::sort(keyed.begin(), keyed.end());
  topo.sorted_keys.resize(n);
  topo.sorted_bond.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    topo.sorted_keys[k] = keyed[k].first;
    topo.sorted_bond[k] = keyed[k].second;
  }
}

void set_bond_operator(BondContact& c, const BondGeometry& g, const Law& law, double S, double beta, double h,
                       double theta) {
  const double k_n = -S * beta * beta * law.C_n * h, k_t = -S * beta * beta * law.C_t * h;  // K = h kappa
  const double ks_n = theta * theta * k_n, ks_t = theta * theta * k_t;                        // K*
  // u* = e^n + h theta (1 - theta) U^n
  const double us_n = g.u_n + h * theta * (1.0 - theta) * g.U0_n;
  const double us_t = g.u_t + h * theta * (1.0 - theta) * g.U0_t;
  c.mu = law.mu * (1.0 - beta);
  // M = I - h W K*, A = M^-1.
  const double m_nn = 1.0 - h * g.W_nn * ks_n, m_nt = -h * g.W_nt * ks_t;
  const double m_tn = -h * g.W_nt * ks_n, m_tt = 1.0 - h * g.W_tt * ks_t;
  const double det = m_nn * m_tt - m_nt * m_tn;
  c.A_nn = m_tt / det;
  c.A_nt = -m_nt / det;
  c.A_tn = -m_tn / det;
  c.A_tt = m_nn / det;
  // W' = A W (symmetric: (W^-1 - h K)^-1); symmetrize against round-off.
  c.Wp_nn = c.A_nn * g.W_nn + c.A_nt * g.W_nt;
  c.Wp_tt = c.A_tn * g.W_nt + c.A_tt * g.W_tt;
  c.Wp_nt = 0.5 * ((c.A_nn * g.W_nt + c.A_nt * g.W_tt) + (c.A_tn * g.W_nn + c.A_tt * g.W_nt));
  c.inv_Wp_nn = 1.0 / c.Wp_nn;
  c.Ku_n = k_n * us_n;
  c.Ku_t = k_t * us_t;
  c.hK_n = h * ks_n;
  c.hK_t = h * ks_t;
  // Unilateral part on the spring's own end-of-step opening, e^n+1 = u* ... >= 0:
  // U_n^n+1 >= -(u_n + h (1 - theta) U^n_n) / (h theta), so the spring never pushes (docs/model.md §4.3).
  c.gap_rate = std::max(0.0, g.u_n + h * (1.0 - theta) * g.U0_n) / (h * theta);
}

Impulse bond_contact_part(const BondContact& c, const LocalVelocity& U) {
  return {c.R_n - (c.Ku_n + c.hK_n * U.n), c.R_t - (c.Ku_t + c.hK_t * U.t)};
}

void list_bond_records(const Scene& scene, const BondSet& bonds, BondRecords& rec) {
  const BondTopology& topo = scene.bonds;
  // (the same list as the last step's while no bond broke: bonds break only at a step's end, collect_bonds)
  if (rec.listed_broken == bonds.n_broken && rec.listed_size == bonds.size() &&
      rec.bond.size() == bonds.size() - static_cast<std::size_t>(bonds.n_broken)) {
    return;
  }
  rec.listed_broken = bonds.n_broken;
  rec.listed_size = bonds.size();
  rec.bond.clear();
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (!bonds.broken[k]) rec.bond.push_back(static_cast<Index>(k));
  }
  const std::size_t n = rec.bond.size();
  // Resized in place: the storage stays from step to step.
  rec.hot.resize(n);
  rec.geometry.resize(n);
  rec.beta.resize(n);
  rec.released.resize(n);
  rec.regap.resize(n);
  rec.theta_loss.resize(n);
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t k = static_cast<std::size_t>(rec.bond[q]);
    rec.hot[q].i = scene.body_of(topo.disk_a[k]);
    rec.hot[q].j = scene.body_of(topo.disk_b[k]);
  }
}

void build_bond_contacts(const Scene& scene, const BondSet& bonds, BondRecords& rec, std::span<const BodyVelocity> v_n,
                         std::span<const double> x_n, std::span<const double> y_n, std::span<const double> pred_x,
                         std::span<const double> pred_y, std::span<const double> off_x, std::span<const double> off_y,
                         std::size_t begin, std::size_t end) {
  const BondTopology& topo = scene.bonds;
  const double L = scene.period_x, h = scene.h;
  for (std::size_t q = begin; q < end; ++q) {
    const std::size_t k = static_cast<std::size_t>(rec.bond[q]);
    const Index a = topo.disk_a[k], b = topo.disk_b[k];
    // (built in place: a local copied in whole after set_bond_operator's stores stalled on store forwarding,
    // a fifth of the step's time on the paper's cell)
    BondContact& c = rec.hot[q];
    BondGeometry& geo = rec.geometry[q];
    geo.W_nn = geo.W_nt = geo.W_tt = 0.0;
    const double dx = min_image(pred_x[b] - pred_x[a], L);
    const double dy = pred_y[b] - pred_y[a];
    const double dist = std::sqrt(dx * dx + dy * dy);
    c.i = scene.body_of(a);
    c.j = scene.body_of(b);
    c.nx = dx / dist;
    c.ny = dy / dist;
    c.cni = off_x[a] * c.ny - off_y[a] * c.nx;
    c.cti = off_x[a] * c.nx + off_y[a] * c.ny + scene.r[a];
    c.cnj = off_x[b] * c.ny - off_y[b] * c.nx;
    c.ctj = off_x[b] * c.nx + off_y[b] * c.ny - scene.r[b];
    add_delassus(scene.inv_mx[c.i], scene.inv_my[c.i], scene.inv_I[c.i], c.nx, c.ny, c.cni, c.cti, geo.W_nn,
                 geo.W_nt, geo.W_tt);
    add_delassus(scene.inv_mx[c.j], scene.inv_my[c.j], scene.inv_I[c.j], c.nx, c.ny, c.cnj, c.ctj, geo.W_nn,
                 geo.W_nt, geo.W_tt);
    // Opening at t_n from the stress-free gap g0, so that u_n + h U_n is the implicit-Euler opening at t_n+1
    // (as u_t + h U_t).
    const double dx_n = min_image(x_n[b] - x_n[a], L), dy_n = y_n[b] - y_n[a];
    geo.u_n = std::max(0.0, std::sqrt(dx_n * dx_n + dy_n * dy_n) - scene.r[a] - scene.r[b] - topo.g0[k]);
    geo.u_t = bonds.u_t[k];
    const Law& law = scene.laws[static_cast<std::size_t>(topo.law[k])];
    {
      // The opening measured now against the one the last step ended with (BondSet::regap_energy).
      const double e_n = bonds.open_n[k];
      rec.regap[q] = 0.5 * topo.S[k] * bonds.beta[k] * bonds.beta[k] * law.C_n * (geo.u_n - e_n) * (geo.u_n + e_n);
    }
    {
      const BodyVelocity& vi = v_n[static_cast<std::size_t>(c.i)];
      const BodyVelocity& vj = v_n[static_cast<std::size_t>(c.j)];
      const SolverBody bi{vi.vx, vi.vy, vi.omega, 0.0, 0.0, 0.0}, bj{vj.vx, vj.vy, vj.omega, 0.0, 0.0, 0.0};
      const LocalVelocity U0 = relative_velocity(c, bi, bj);
      geo.U0_n = U0.n;
      geo.U0_t = U0.t;
    }
    // Warm start: the bond's impulse of the last step (BondSet::R_n, R_t, kept by settle_bonds).
    c.R_n = bonds.R_n[k];
    c.R_t = bonds.R_t[k];
    set_bond_operator(c, geo, law, topo.S[k], bonds.beta[k], h, scene.bond_theta);
    rec.beta[q] = bonds.beta[k];
  }
}

namespace {
// Calls sweep(solve) with the bond's local solve, relaxed by omega.
template <class Sweep>
inline void with_bond_solve(double omega, Sweep sweep) {
  if (omega == 1.0) {
    sweep([](const BondContact& c, const LocalVelocity& U) { return solve_bond(c, U); });
    return;
  }
  // Relaxed as a whole, unprojected: the spring part has no constraint, and projecting the unilateral part
  // of the relaxed impulse back onto its cone costs 60 % more per bond than the sweeps it saves (measured
  // on the paper's cell). An iterate may so leave the cone on the way; the converged one does not: the
  // check pass judges the exact local solutions.
  sweep([omega](const BondContact& c, const LocalVelocity& U) {
    const Impulse r = solve_bond(c, U);
    return Impulse{c.R_n + omega * (r.n - c.R_n), c.R_t + omega * (r.t - c.R_t)};
  });
}
}  // namespace

void bond_sweep(std::span<BondContact> bonds, std::span<SolverBody> bodies, double omega) {
  with_bond_solve(omega, [&](auto solve) { gauss_seidel_sweep(bonds, bodies, solve); });
}

void bond_sweep(std::span<BondContact> bonds, std::span<SolverBody> bodies, double omega, const SweepTap& tap) {
  with_bond_solve(omega, [&](auto solve) { tapped_sweep(bonds, bodies, tap, solve); });
}

void bond_check(std::span<const BondContact> bonds, std::span<const SolverBody> bodies, QuadSums& q) {
  for (const BondContact& c : bonds) {
    const Impulse ra = solve_bond(c, relative_velocity(c, bodies[c.i], bodies[c.j]));
    // The bond's local operator is the condensed W' (the spring is part of the local problem).
    add_quad(q, c.Wp_nn, c.Wp_nt, c.Wp_tt, {c.R_n, c.R_t}, {ra.n, ra.t});
  }
}

int update_damage(const Scene& scene, const BondSet& bonds, BondRecords& rec, std::span<const SolverBody> bodies,
                  double rel_change, std::size_t begin, std::size_t end) {
  const BondTopology& topo = scene.bonds;
  std::vector<double>& beta_iter = rec.beta;
  int changed = 0;
  for (std::size_t q = begin; q < std::min(end, rec.hot.size()); ++q) {
    BondContact& c = rec.hot[q];
    const std::size_t k = static_cast<std::size_t>(rec.bond[q]);
    const Law& law = scene.laws[static_cast<std::size_t>(topo.law[k])];
    const BondGeometry& geo = rec.geometry[q];
    const Jumps e = end_jumps(c, geo, bodies[c.i], bodies[c.j], scene.h, scene.bond_theta);
    const double beta = damaged_beta(law, bonds.beta[k], e, scene.h);
    if (std::abs(beta - beta_iter[q]) > rel_change * beta_iter[q]) {
      beta_iter[q] = beta;
      set_bond_operator(c, geo, law, topo.S[k], beta, scene.h, scene.bond_theta);
      ++changed;
    }
  }
  return changed;
}

void settle_bonds(const Scene& scene, BondSet& bonds, BondRecords& rec, std::span<const SolverBody> bodies,
                  std::size_t begin, std::size_t end) {
  const BondTopology& topo = scene.bonds;
  const std::vector<double>& beta_iter = rec.beta;
  for (std::size_t q = begin; q < end; ++q) {
    const BondContact& c = rec.hot[q];
    const std::size_t k = static_cast<std::size_t>(rec.bond[q]);
    const Law& law = scene.laws[static_cast<std::size_t>(topo.law[k])];
    const BondGeometry& geo = rec.geometry[q];
    const Jumps e = end_jumps(c, geo, bodies[c.i], bodies[c.j], scene.h, scene.bond_theta);
    rec.theta_loss[q] = 0.0;
    if (scene.bond_theta != 0.5) {
      // BondSet::theta_dissipated: the spring's work minus its energy change, both at this step's beta, per
      // axis k h [u (U_mid - U_theta) + h U_theta (theta U_mid - U_theta / 2)].
      const double h = scene.h, th = scene.bond_theta, b2 = topo.S[k] * beta_iter[q] * beta_iter[q];
      const LocalVelocity U1 = relative_velocity(c, bodies[c.i], bodies[c.j]);
      auto loss = [&](double C, double u, double U0, double Ue) {
        const double Ut = (1.0 - th) * U0 + th * Ue, Um = 0.5 * (U0 + Ue);
        return b2 * C * h * (u * (Um - Ut) + h * Ut * (th * Um - 0.5 * Ut));
      };
      rec.theta_loss[q] = loss(law.C_n, geo.u_n, geo.U0_n, U1.n) + loss(law.C_t, geo.u_t, geo.U0_t, U1.t);
    }
    const double beta_old = bonds.beta[k], beta = beta_iter[q];
    // Energy released by the drop of beta: the spring worked over the step with beta at t_n+1, so the
    // balance is exact with the drop taken at the start-of-step jumps.
    const double Y0 = law.C_n * geo.u_n * geo.u_n + law.C_t * geo.u_t * geo.u_t;
    double released = 0.5 * topo.S[k] * (beta_old * beta_old - beta * beta) * Y0;
    bonds.beta[k] = beta;
    bonds.R_n[k] = c.R_n;
    bonds.R_t[k] = c.R_t;
    bonds.u_t[k] = e.t;
    bonds.open_n[k] = e.n;
    bonds.open_t[k] = e.t;
    // Broken: beta below beta_break, or (LMGC90's loss of a bond leaving the alert distance) opened past loss_gap.
    if (beta < law.beta_break || e.n + topo.g0[k] > law.loss_gap) {
      bonds.broken[k] = 1;
      released += spring_energy(law, topo.S[k], beta, e.n, e.t);  // what was still stored
      bonds.beta[k] = 0.0;
    }
    rec.released[q] = released;
  }
}

int collect_bonds(BondSet& bonds, BondRecords& rec) {
  int broken_now = 0;
  for (std::size_t q = 0; q < rec.hot.size(); ++q) {
    const std::size_t k = static_cast<std::size_t>(rec.bond[q]);
    if (bonds.broken[k]) ++broken_now;
    bonds.regap_energy += rec.regap[q];
    bonds.theta_dissipated += rec.theta_loss[q];
    const double released = rec.released[q];
    if (released != 0.0) bonds.damage_dissipated += released;  // (adding 0 would change nothing)
  }
  bonds.n_broken += broken_now;
  if (broken_now > 0) {  // keep the records to the intact bonds, in order
    std::size_t out = 0;
    for (std::size_t q = 0; q < rec.hot.size(); ++q) {
      if (bonds.broken[static_cast<std::size_t>(rec.bond[q])]) continue;
      rec.hot[out] = rec.hot[q];
      rec.geometry[out] = rec.geometry[q];
      rec.bond[out] = rec.bond[q];
      rec.beta[out] = rec.beta[q];
      ++out;
    }
    rec.hot.resize(out);
    rec.bond.resize(out);
    rec.geometry.resize(out);
    rec.beta.resize(out);
    rec.released.resize(out);
    rec.regap.resize(out);
    rec.theta_loss.resize(out);
  }
  return broken_now;
}

double stored_energy(const Scene& scene, const BondSet& bonds) {
  const BondTopology& topo = scene.bonds;
  double e = 0.0;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (bonds.broken[k]) continue;
    e += spring_energy(scene.laws[static_cast<std::size_t>(topo.law[k])], topo.S[k], bonds.beta[k], bonds.open_n[k],
                       bonds.open_t[k]);
  }
  return e;
}

}  // namespace tribo::core
