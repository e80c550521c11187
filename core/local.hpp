// The pieces every local problem shares (MODEL.md §2-4): the solver's body record, the relative velocity
// at a contact, applying an impulse to the two bodies, and the exact 2x2 Signorini-Coulomb solve.
// Templates over the record type (Contact, BondContact): no virtual call, everything inlines.
#pragma once

#include <algorithm>
#include <cmath>

namespace tribo::core {

// The solver's record of one body: generalized velocity and inverse mass (zero for driven dofs).
struct SolverBody {
  double vx = 0.0, vy = 0.0, omega = 0.0;   // m/s, m/s, rad/s
  double inv_mx = 0.0, inv_my = 0.0;        // 1/kg
  double inv_I = 0.0;                       // 1/(kg m^2)
};

struct LocalVelocity {
  double n, t;  // m/s
};

struct Impulse {
  double n, t;  // N s
};

// Relative velocity (U_n, U_t) at a contact from the two bodies' current velocities (MODEL.md §2).
template <class C>
inline LocalVelocity relative_velocity(const C& c, const SolverBody& bi, const SolverBody& bj) {
  const double tx = -c.ny, ty = c.nx;
  const double dvx = bj.vx - bi.vx, dvy = bj.vy - bi.vy;
  return {c.nx * dvx + c.ny * dvy + c.cnj * bj.omega - c.cni * bi.omega,
          tx * dvx + ty * dvy + c.ctj * bj.omega - c.cti * bi.omega};
}

// Apply the impulse increment (dR_n, dR_t): -H_i^T dR on body i, +H_j^T dR on body j.
template <class C>
inline void apply_impulse(const C& c, double dRn, double dRt, SolverBody& bi, SolverBody& bj) {
  const double tx = -c.ny, ty = c.nx;
  const double px = dRn * c.nx + dRt * tx, py = dRn * c.ny + dRt * ty;
  bi.vx -= bi.inv_mx * px;
  bi.vy -= bi.inv_my * py;
  bi.omega -= bi.inv_I * (c.cni * dRn + c.cti * dRt);
  bj.vx += bj.inv_mx * px;
  bj.vy += bj.inv_my * py;
  bj.omega += bj.inv_I * (c.cnj * dRn + c.ctj * dRt);
}

// rho solving  u = b + W rho,  0 <= rho_n  perp  u_n >= 0,  |rho_t| <= mu rho_n, sliding opposed to u_t.
// Cases, in order: frictionless; no impulse (b_n >= 0); stick (rho = -W^-1 b inside the cone); slide on
// the cone edge sigma = sign(stick rho_t): rho_n = -b_n / (W_nn + sigma mu W_nt), rho_t = sigma mu rho_n.
inline Impulse signorini_coulomb(double b_n, double b_t, double W_nn, double W_nt, double W_tt, double inv_W_nn,
                                 double mu) {
  // Frictionless: branch-free (whether a contact pushes is unpredictable; mu == 0 is not).
  if (mu == 0.0) return {std::max(0.0, -b_n * inv_W_nn), 0.0};
  if (b_n >= 0.0) return {0.0, 0.0};
  const double det = W_nn * W_tt - W_nt * W_nt;
  const double rho_n = (-W_tt * b_n + W_nt * b_t) / det;
  const double rho_t = (W_nt * b_n - W_nn * b_t) / det;
  if (rho_n > 0.0 && std::abs(rho_t) <= mu * rho_n) return {rho_n, rho_t};
  const double sigma = rho_t >= 0.0 ? 1.0 : -1.0;
  const double rn = std::max(0.0, -b_n / (W_nn + sigma * mu * W_nt));
  return {rn, sigma * mu * rn};
}

}  // namespace tribo::core
