// Nonlinear Gauss-Seidel: local 2x2 Signorini-Coulomb solves, sweeps and the Quad convergence check.
#include "core/nlgs.hpp"

#include <algorithm>
#include <cmath>

namespace tribo::core {
namespace {

// Local problem of a contact (docs/model.md §3, §4.1, §4.2). With the other contacts frozen, the auxiliary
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

void nlgs_sweep(std::span<Contact> contacts, std::span<SolverBody> bodies, double omega) {
  // (a lambda, not a function pointer, so that the local solve inlines into the loop)
  if (omega == 1.0) {
    gauss_seidel_sweep(contacts, bodies, [](const Contact& c, const LocalVelocity& U) { return solve_local(c, U); });
    return;
  }
  // Relaxed: rho = R + shift moved omega of the way to the local solution, then projected back onto the
  // cone (rho_n >= 0, |rho_t| <= mu rho_n), so that every iterate is admissible.
  gauss_seidel_sweep(contacts, bodies, [omega](const Contact& c, const LocalVelocity& U) {
    const Impulse r = solve_local(c, U);
    const double rho_n = std::max(0.0, c.R_n + omega * (r.n - c.R_n) + c.shift);
    const double lim = c.mu * rho_n;
    const double rho_t = std::min(std::max(c.R_t + omega * (r.t - c.R_t), -lim), lim);
    return Impulse{rho_n - c.shift, rho_t};
  });
}

void apply_impulses(std::span<const Contact> contacts, std::span<SolverBody> bodies) {
  apply_stored_impulses(contacts, bodies);
}

void apply_impulses(std::span<const BondContact> bonds, std::span<SolverBody> bodies) {
  apply_stored_impulses(bonds, bodies);
}

// Quad criterion (docs/model.md §3): with dv = W (r_b - r_a), r = (r_a + r_b)/2 over the N contacts with r != 0,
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
    if (!bonds.empty()) bond_sweep(bonds, bodies, settings.relaxation);
    nlgs_sweep(contacts, bodies, settings.relaxation);
    stats.sweeps = sweep;
    if (sweep % settings.check_every != 0 && sweep != settings.max_sweeps) continue;
    const QuadCheck q = nlgs_check(contacts, bonds, bodies);
    ++stats.checks;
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
