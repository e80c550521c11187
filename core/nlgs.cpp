// Nonlinear Gauss-Seidel: local 2x2 Signorini-Coulomb solves, sweeps and the Quad convergence check.
#include "core/nlgs.hpp"

#include <algorithm>
#include <cmath>

namespace tribo::core {
namespace {

// Relative velocity (U_n, U_t) at contact c from the two bodies' current velocities (MODEL.md §2).
struct LocalVelocity {
  double n, t;  // m/s
};

inline LocalVelocity relative_velocity(const Contact& c, const SolverBody& bi, const SolverBody& bj) {
  const double tx = -c.ny, ty = c.nx;
  const double dvx = bj.vx - bi.vx, dvy = bj.vy - bi.vy;
  return {c.nx * dvx + c.ny * dvy + c.cnj * bj.omega - c.cni * bi.omega,
          tx * dvx + ty * dvy + c.ctj * bj.omega - c.cti * bi.omega};
}

// Local problem (MODEL.md §3, §4.1, §4.2). With the other contacts frozen, the auxiliary velocity is
//   u = b + W rho,   b = U - W rho_old + (max(0, g_TT)/h) e_n,   rho = R + gamma h e_n,
// and rho solves  0 <= rho_n  perp  u_n >= 0,  |rho_t| <= mu rho_n  with sliding opposed to u_t.
// Cases, in order: no impulse (b_n >= 0); stick (rho = -W^-1 b inside the cone); slide on the cone edge
// sigma = sign(stick rho_t): rho_n = -b_n / (W_nn + sigma mu W_nt), rho_t = sigma mu rho_n.
struct Impulse {
  double n, t;  // N s
};

inline Impulse solve_local(const Contact& c, const LocalVelocity& U) {
  const double rho_n_old = c.R_n + c.shift;
  const double b_n = U.n - (c.W_nn * rho_n_old + c.W_nt * c.R_t) + c.gap_rate;
  if (b_n >= 0.0) return {-c.shift, 0.0};
  const double b_t = U.t - (c.W_nt * rho_n_old + c.W_tt * c.R_t);
  if (c.mu == 0.0) return {-b_n * c.inv_W_nn - c.shift, 0.0};
  // Stick: rho = -W^-1 b.
  const double det = c.W_nn * c.W_tt - c.W_nt * c.W_nt;
  const double rho_n = (-c.W_tt * b_n + c.W_nt * b_t) / det;
  const double rho_t = (c.W_nt * b_n - c.W_nn * b_t) / det;
  if (rho_n > 0.0 && std::abs(rho_t) <= c.mu * rho_n) return {rho_n - c.shift, rho_t};
  // Slide on the edge of the cone.
  const double sigma = rho_t >= 0.0 ? 1.0 : -1.0;
  const double rn = std::max(0.0, -b_n / (c.W_nn + sigma * c.mu * c.W_nt));
  return {rn - c.shift, sigma * c.mu * rn};
}

// Apply the impulse increment (dR_n, dR_t) of contact c: -H_i^T dR on body i, +H_j^T dR on body j.
inline void apply(const Contact& c, double dRn, double dRt, SolverBody& bi, SolverBody& bj) {
  const double tx = -c.ny, ty = c.nx;
  const double px = dRn * c.nx + dRt * tx, py = dRn * c.ny + dRt * ty;
  bi.vx -= bi.inv_mx * px;
  bi.vy -= bi.inv_my * py;
  bi.omega -= bi.inv_I * (c.cni * dRn + c.cti * dRt);
  bj.vx += bj.inv_mx * px;
  bj.vy += bj.inv_my * py;
  bj.omega += bj.inv_I * (c.cnj * dRn + c.ctj * dRt);
}

}  // namespace

namespace {
inline void update_contact(Contact& c, SolverBody* body) {
  SolverBody& bi = body[c.i];
  SolverBody& bj = body[c.j];
  const Impulse R = solve_local(c, relative_velocity(c, bi, bj));
  apply(c, R.n - c.R_n, R.t - c.R_t, bi, bj);
  c.R_n = R.n;
  c.R_t = R.t;
}
}  // namespace

void nlgs_sweep(std::span<Contact> contacts, std::span<SolverBody> bodies) {
  SolverBody* body = bodies.data();
  for (Contact& c : contacts) update_contact(c, body);
}

void nlgs_sweep_backward(std::span<Contact> contacts, std::span<SolverBody> bodies) {
  SolverBody* body = bodies.data();
  for (auto it = contacts.rbegin(); it != contacts.rend(); ++it) update_contact(*it, body);
}

void apply_impulses(std::span<const Contact> contacts, std::span<SolverBody> bodies) {
  for (const Contact& c : contacts) {
    if (c.R_n != 0.0 || c.R_t != 0.0) apply(c, c.R_n, c.R_t, bodies[c.i], bodies[c.j]);
  }
}

// Quad criterion (MODEL.md §3): with dv = W (r_b - r_a), r = (r_a + r_b)/2 over the N contacts with r != 0,
//   QuadWR  = sqrt(sum (|W r_b|^2 + |W r_a|^2)/2 / N),   MeanWRR = sum (r_b.W r_b + r_a.W r_a)/2 / N,
//   converged <=> sqrt(sum|dv|^2/N) < tol QuadWR, sqrt(sum |dv|^2 |r|^2/N) < tol MeanWRR,
//                 |sum r.dv| < tol N MeanWRR.
// The residual returned is the largest of the three left sides divided by its bound / tol.
QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const SolverBody> bodies) {
  double sum_WR2 = 0.0, sum_RWR = 0.0, sum_dv2 = 0.0, sum_dv2r2 = 0.0, sum_rdv = 0.0;
  int n = 0;
  for (const Contact& c : contacts) {
    const Impulse ra = solve_local(c, relative_velocity(c, bodies[c.i], bodies[c.j]));
    const double rbn = c.R_n, rbt = c.R_t;
    if (ra.n == 0.0 && ra.t == 0.0 && rbn == 0.0 && rbt == 0.0) continue;
    ++n;
    const double Wrb_n = c.W_nn * rbn + c.W_nt * rbt, Wrb_t = c.W_nt * rbn + c.W_tt * rbt;
    const double Wra_n = c.W_nn * ra.n + c.W_nt * ra.t, Wra_t = c.W_nt * ra.n + c.W_tt * ra.t;
    sum_WR2 += 0.5 * (Wrb_n * Wrb_n + Wrb_t * Wrb_t + Wra_n * Wra_n + Wra_t * Wra_t);
    sum_RWR += 0.5 * (rbn * Wrb_n + rbt * Wrb_t + ra.n * Wra_n + ra.t * Wra_t);
    const double dv_n = Wrb_n - Wra_n, dv_t = Wrb_t - Wra_t;
    const double r_n = 0.5 * (ra.n + rbn), r_t = 0.5 * (ra.t + rbt);
    const double dv2 = dv_n * dv_n + dv_t * dv_t;
    sum_dv2 += dv2;
    sum_dv2r2 += dv2 * (r_n * r_n + r_t * r_t);
    sum_rdv += r_n * dv_n + r_t * dv_t;
  }
  QuadCheck q;
  q.n_active = n;
  if (n == 0) return q;
  const double N = n;
  const double QuadWR = std::sqrt(sum_WR2 / N);
  const double MeanWRR = sum_RWR / N;
  if (QuadWR <= 0.0 || MeanWRR <= 0.0) {
    q.residual = 0.0;  // every active impulse is in a null direction of W: nothing can move
    return q;
  }
  const double e1 = std::sqrt(sum_dv2 / N) / QuadWR;
  const double e2 = std::sqrt(sum_dv2r2 / N) / MeanWRR;
  const double e3 = std::abs(sum_rdv) / (N * MeanWRR);
  q.residual = std::max({e1, e2, e3});
  return q;
}

StepStats nlgs_solve(std::span<Contact> contacts, std::span<SolverBody> bodies,
                     const SolverSettings& settings) {
  StepStats stats;
  stats.n_contacts = static_cast<Index>(contacts.size());
  stats.converged = false;
  if (contacts.empty()) {
    stats.converged = true;
    return stats;
  }
  for (int sweep = 1; sweep <= settings.max_sweeps; ++sweep) {
    nlgs_sweep(contacts, bodies);
    stats.sweeps = sweep;
    if (sweep % settings.check_every != 0 && sweep != settings.max_sweeps) continue;
    const QuadCheck q = nlgs_check(contacts, bodies);
    stats.residual = q.residual;
    stats.n_active = q.n_active;
    if (q.residual < settings.tol) {
      stats.converged = true;
      return stats;
    }
  }
  stats.hit_cap = true;
  return stats;
}

}  // namespace tribo::core
