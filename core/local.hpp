// The pieces every local problem shares (docs/model.md §2-4): the solver's body record, the relative velocity
// at a contact, applying an impulse to the two bodies, and the exact 2x2 Signorini-Coulomb solve.
// Templates over the record type (Contact, BondContact): no virtual call, everything inlines.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>

namespace tribo::core {

// The solver's record of one body: generalized velocity and inverse mass (zero for driven dofs). One cache line
// (64 bytes, two of them padding), so that the packed kernels load a body in one vector (core/pack.cpp).
struct alignas(64) SolverBody {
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

// Relative velocity (U_n, U_t) at a contact from the two bodies' current velocities (docs/model.md §2).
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

// One Gauss-Seidel pass over `records`: for each, `solve(record, U)` gives the new total impulse from the
// current relative velocity U; the increment goes to both bodies at once, and the impulse is stored.
template <class C, class Solve>
inline void gauss_seidel_sweep(std::span<C> records, std::span<SolverBody> bodies, Solve solve) {
  SolverBody* body = bodies.data();
  for (C& c : records) {
    SolverBody& bi = body[c.i];
    SolverBody& bj = body[c.j];
    const Impulse R = solve(c, relative_velocity(c, bi, bj));
    apply_impulse(c, R.n - c.R_n, R.t - c.R_t, bi, bj);
    c.R_n = R.n;
    c.R_t = R.t;
  }
}

// What an accelerated sweep (core/nlgs.hpp, Anderson) reads and writes beside its records. The history holds
// `depth` slots of (dF_n, dF_t, dG_n, dG_t) per record, in double precision: the bodies' correction -dV gamma
// must match the impulses' -dG gamma, and the coefficients grow large when the sweeps converge slowly (beyond
// 50 on the bonded lattice of tests/core/test_relaxation.cpp), so single precision left velocities that did
// not match the impulses (measured: a single contact ended at the wrong velocities). Before a record's local solve,
// its pending correction -sum_s gamma_s dG_s is added to its impulse (the bodies' velocities were corrected
// before the sweep); after it, the sweep's change f = R - R_in gives the new column, dF = f - f_prev and
// dG = G(x_k) - G(x_k-1) = f + c (c the correction just added, since x_k = G(x_k-1) + c), in slot `slot` (when
// `column`), and becomes f_prev (single precision: it only enters dF and the least-squares fit, which steer
// the extrapolation, not the velocities).
// Pointers at the span's first record.
struct SweepTap {
  double* hist = nullptr;
  const double* gamma = nullptr;  // nullptr: no correction
  float* f_prev = nullptr;        // 2 per record
  int depth = 0;
  int slot = 0;
  bool column = false;            // f_prev, g_prev hold the last sweep of this map: write the column
};

template <int D, class C, class Solve>
inline void tapped_sweep(std::span<C> records, std::span<SolverBody> bodies, const SweepTap& tap, Solve solve) {
  SolverBody* body = bodies.data();
  float* __restrict f_prev = tap.f_prev;
  double* __restrict hist = tap.hist;
  const std::size_t depth = static_cast<std::size_t>(tap.depth), slot = static_cast<std::size_t>(tap.slot);
  const bool column = tap.column;
  double gamma[D > 0 ? D : 1] = {};
  for (int s = 0; s < D; ++s) gamma[s] = tap.gamma[s];
  for (std::size_t q = 0; q < records.size(); ++q) {
    C& c = records[q];
    double* __restrict h = hist + q * depth * 4;
    double cn = 0.0, ct = 0.0;
    if constexpr (D > 0) {
      for (int s = 0; s < D; ++s) {
        cn += gamma[s] * h[4 * s + 2];
        ct += gamma[s] * h[4 * s + 3];
      }
      c.R_n -= cn;
      c.R_t -= ct;
    }
    SolverBody& bi = body[c.i];
    SolverBody& bj = body[c.j];
    const Impulse R = solve(c, relative_velocity(c, bi, bj));
    const double dn = R.n - c.R_n, dt = R.t - c.R_t;
    apply_impulse(c, dn, dt, bi, bj);
    c.R_n = R.n;
    c.R_t = R.t;
    if (column) {
      h[4 * slot] = dn - static_cast<double>(f_prev[2 * q]);
      h[4 * slot + 1] = dt - static_cast<double>(f_prev[2 * q + 1]);
      h[4 * slot + 2] = dn - cn;
      h[4 * slot + 3] = dt - ct;
    }
    f_prev[2 * q] = static_cast<float>(dn);
    f_prev[2 * q + 1] = static_cast<float>(dt);
  }
}

template <class C, class Solve>
inline void tapped_sweep(std::span<C> records, std::span<SolverBody> bodies, const SweepTap& tap, Solve solve) {
  switch (tap.gamma == nullptr ? 0 : tap.depth) {
    case 0: tapped_sweep<0>(records, bodies, tap, solve); break;
    case 1: tapped_sweep<1>(records, bodies, tap, solve); break;
    case 2: tapped_sweep<2>(records, bodies, tap, solve); break;
    case 3: tapped_sweep<3>(records, bodies, tap, solve); break;
    case 4: tapped_sweep<4>(records, bodies, tap, solve); break;
    case 5: tapped_sweep<5>(records, bodies, tap, solve); break;
    case 6: tapped_sweep<6>(records, bodies, tap, solve); break;
    case 7: tapped_sweep<7>(records, bodies, tap, solve); break;
    default: tapped_sweep<8>(records, bodies, tap, solve); break;
  }
}

// Apply the impulses stored in `records` to the bodies (warm start: v = v_free + M^-1 H R).
template <class C>
inline void apply_stored_impulses(std::span<const C> records, std::span<SolverBody> bodies) {
  for (const C& c : records) {
    if (c.R_n != 0.0 || c.R_t != 0.0) apply_impulse(c, c.R_n, c.R_t, bodies[c.i], bodies[c.j]);
  }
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

// Sums of LMGC90's Quad criterion over the contacts of a check pass (docs/model.md §3).
struct QuadSums {
  double WR2 = 0.0, RWR = 0.0, dv2 = 0.0, dv2r2 = 0.0, rdv = 0.0;
  int n = 0;
};

// Adds one contact with stored impulse rb and new impulse ra, local operator W, to the Quad sums.
inline void add_quad(QuadSums& q, double W_nn, double W_nt, double W_tt, const Impulse& rb, const Impulse& ra) {
  if (ra.n == 0.0 && ra.t == 0.0 && rb.n == 0.0 && rb.t == 0.0) return;
  ++q.n;
  const double Wrb_n = W_nn * rb.n + W_nt * rb.t, Wrb_t = W_nt * rb.n + W_tt * rb.t;
  const double Wra_n = W_nn * ra.n + W_nt * ra.t, Wra_t = W_nt * ra.n + W_tt * ra.t;
  q.WR2 += 0.5 * (Wrb_n * Wrb_n + Wrb_t * Wrb_t + Wra_n * Wra_n + Wra_t * Wra_t);
  q.RWR += 0.5 * (rb.n * Wrb_n + rb.t * Wrb_t + ra.n * Wra_n + ra.t * Wra_t);
  const double dv_n = Wrb_n - Wra_n, dv_t = Wrb_t - Wra_t;
  const double r_n = 0.5 * (ra.n + rb.n), r_t = 0.5 * (ra.t + rb.t);
  const double dv2 = dv_n * dv_n + dv_t * dv_t;
  q.dv2 += dv2;
  q.dv2r2 += dv2 * (r_n * r_n + r_t * r_t);
  q.rdv += r_n * dv_n + r_t * dv_t;
}

// Adds body `b`'s part H^T M^-1 H to the Delassus block (W_nn, W_nt, W_tt) of a contact with normal n and
// lever-arm cross products (cn, ct) for that body.
inline void add_delassus(double inv_mx, double inv_my, double inv_I, double nx, double ny, double cn, double ct,
                         double& W_nn, double& W_nt, double& W_tt) {
  const double tx = -ny, ty = nx;
  W_nn += inv_mx * nx * nx + inv_my * ny * ny + inv_I * cn * cn;
  W_nt += inv_mx * nx * tx + inv_my * ny * ty + inv_I * cn * ct;
  W_tt += inv_mx * tx * tx + inv_my * ty * ty + inv_I * ct * ct;
}

}  // namespace tribo::core
