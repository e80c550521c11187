// Nonlinear Gauss-Seidel: local 2x2 Signorini-Coulomb solves, sweeps and the Quad convergence check.
#include "core/nlgs.hpp"

#include <algorithm>
#include <cmath>

namespace tribo::core {
namespace {

// Local problem of a contact (MODEL.md §3, §4.1, §4.2). With the other contacts frozen, the auxiliary
// velocity is u = b + W rho, b = U - W rho_old + (max(0, g_TT)/h) e_n, rho = R + gamma h e_n (the
// cohesive shift), and rho solves the Signorini-Coulomb problem.
inline Impulse solve_local(const Contact& c, const LocalVelocity& U) {
  const double rho_n_old = c.R_n + c.shift;
  const double b_n = U.n - (c.W_nn * rho_n_old + c.W_nt * c.R_t) + c.gap_rate;
  const double b_t = U.t - (c.W_nt * rho_n_old + c.W_tt * c.R_t);
  const Impulse rho = signorini_coulomb(b_n, b_t, c.W_nn, c.W_nt, c.W_tt, c.inv_W_nn, c.mu);
  return {rho.n - c.shift, rho.t};
}

}  // namespace

void nlgs_sweep(std::span<Contact> contacts, std::span<SolverBody> bodies) {
  // (a lambda, not a function pointer, so that the local solve inlines into the loop)
  gauss_seidel_sweep(contacts, bodies, [](const Contact& c, const LocalVelocity& U) { return solve_local(c, U); });
}

void apply_impulses(std::span<const Contact> contacts, std::span<SolverBody> bodies) {
  apply_stored_impulses(contacts, bodies);
}

void apply_impulses(std::span<const BondContact> bonds, std::span<SolverBody> bodies) {
  apply_stored_impulses(bonds, bodies);
}

// Quad criterion (MODEL.md §3): with dv = W (r_b - r_a), r = (r_a + r_b)/2 over the N contacts with r != 0,
//   QuadWR  = sqrt(sum (|W r_b|^2 + |W r_a|^2)/2 / N),   MeanWRR = sum (r_b.W r_b + r_a.W r_a)/2 / N,
//   converged <=> sqrt(sum|dv|^2/N) < tol QuadWR, sqrt(sum |dv|^2 |r|^2/N) < tol MeanWRR,
//                 |sum r.dv| < tol N MeanWRR.
// The residual returned is the largest of the three left sides divided by its bound / tol.
QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const BondContact> bonds,
                     std::span<const SolverBody> bodies) {
  QuadSums q;
  for (const Contact& c : contacts) {
    const Impulse ra = solve_local(c, relative_velocity(c, bodies[c.i], bodies[c.j]));
    add_quad(q, c.W_nn, c.W_nt, c.W_tt, {c.R_n, c.R_t}, ra);
  }
  if (!bonds.empty()) bond_check(bonds, bodies, q);
  QuadCheck out;
  out.n_active = q.n;
  if (q.n == 0) return out;
  const double N = q.n;
  const double QuadWR = std::sqrt(q.WR2 / N);
  const double MeanWRR = q.RWR / N;
  if (QuadWR <= 0.0 || MeanWRR <= 0.0) {
    out.residual = 0.0;  // every active impulse is in a null direction of W: nothing can move
    return out;
  }
  const double e1 = std::sqrt(q.dv2 / N) / QuadWR;
  const double e2 = std::sqrt(q.dv2r2 / N) / MeanWRR;
  const double e3 = std::abs(q.rdv) / (N * MeanWRR);
  out.residual = std::max({e1, e2, e3});
  return out;
}

QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const SolverBody> bodies) {
  return nlgs_check(contacts, {}, bodies);
}

StepStats nlgs_solve(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                     const SolverSettings& settings) {
  StepStats stats;
  stats.n_contacts = static_cast<Index>(contacts.size() + bonds.size());
  stats.converged = false;
  if (contacts.empty() && bonds.empty()) {
    stats.converged = true;
    return stats;
  }
  for (int sweep = 1; sweep <= settings.max_sweeps; ++sweep) {
    if (!bonds.empty()) bond_sweep(bonds, bodies);
    nlgs_sweep(contacts, bodies);
    stats.sweeps = sweep;
    if (sweep % settings.check_every != 0 && sweep != settings.max_sweeps) continue;
    const QuadCheck q = nlgs_check(contacts, bonds, bodies);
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
