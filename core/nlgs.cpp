// Nonlinear Gauss-Seidel: local 2x2 Signorini-Coulomb solves, sweeps and the Quad convergence check.
#include "core/nlgs.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <type_traits>

// GCC 12 reports a false -Wmaybe-uninitialized inside its own AVX-512 intrinsics (_mm256_undefined_pd, GCC bug
// 105593) when Eigen's small dense kernels are built with -march=native.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Cholesky>
#include <Eigen/Core>
#pragma GCC diagnostic pop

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

namespace {
// Calls sweep(solve) with the contact's local solve, relaxed by omega.
template <class Sweep>
inline void with_contact_solve(double omega, Sweep sweep) {
  // (a lambda, not a function pointer, so that the local solve inlines into the loop)
  if (omega == 1.0) {
    sweep([](const Contact& c, const LocalVelocity& U) { return solve_local(c, U); });
    return;
  }
  // Relaxed: rho = R + shift moved omega of the way to the local solution, then projected back onto the
  // cone (rho_n >= 0, |rho_t| <= mu rho_n), so that every iterate is admissible.
  sweep([omega](const Contact& c, const LocalVelocity& U) {
    const Impulse r = solve_local(c, U);
    const double rho_n = std::max(0.0, c.R_n + omega * (r.n - c.R_n) + c.shift);
    const double lim = c.mu * rho_n;
    const double rho_t = std::min(std::max(c.R_t + omega * (r.t - c.R_t), -lim), lim);
    return Impulse{rho_n - c.shift, rho_t};
  });
}
}  // namespace

// The kernels below are never inlined: with -march=native the compiler fuses multiplies and adds (FMA) as each
// inlined copy allows, and a copy inlined into the one-thread path could round differently from the team's
// (measured: the bonded cell of tests/core/test_threads.cpp parted after 6 steps). One compiled body each
// keeps the result independent of the team.
[[gnu::noinline]] void nlgs_sweep(std::span<Contact> contacts, std::span<SolverBody> bodies, double omega) {
  with_contact_solve(omega, [&](auto solve) { gauss_seidel_sweep(contacts, bodies, solve); });
}

[[gnu::noinline]] void nlgs_sweep(std::span<Contact> contacts, std::span<SolverBody> bodies, double omega,
                                  const SweepTap& tap) {
  with_contact_solve(omega, [&](auto solve) { tapped_sweep(contacts, bodies, tap, solve); });
}

void apply_impulses(std::span<const Contact> contacts, std::span<SolverBody> bodies) {
  apply_stored_impulses(contacts, bodies);
}

[[gnu::noinline]] void apply_impulses(std::span<const BondContact> bonds, std::span<SolverBody> bodies) {
  apply_stored_impulses(bonds, bodies);
}

// Quad criterion (docs/model.md §3): with dv = W (r_b - r_a), r = (r_a + r_b)/2 over the N contacts with r != 0,
//   QuadWR  = sqrt(sum (|W r_b|^2 + |W r_a|^2)/2 / N),   MeanWRR = sum (r_b.W r_b + r_a.W r_a)/2 / N,
//   converged <=> sqrt(sum|dv|^2/N) < tol QuadWR, sqrt(sum |dv|^2 |r|^2/N) < tol MeanWRR,
//                 |sum r.dv| < tol N MeanWRR.
// The residual returned is the largest of the three left sides divided by its bound / tol.
namespace {

// Chunk c of a check pass: c < quad_chunks is a chunk of the contacts, else of the bonds.
template <class C>
std::span<C> chunk_of(std::span<C> records, int c) {
  const std::size_t n = records.size();
  const std::size_t b = n * static_cast<std::size_t>(c) / quad_chunks;
  const std::size_t e = n * static_cast<std::size_t>(c + 1) / quad_chunks;
  return records.subspan(b, e - b);
}

QuadSums quad_chunk(std::span<const Contact> contacts, std::span<const BondContact> bonds,
                    std::span<const SolverBody> bodies, int c) {
  QuadSums q;
  if (c < quad_chunks) {
    for (const Contact& ct : chunk_of(contacts, c)) {
      const Impulse ra = solve_local(ct, relative_velocity(ct, bodies[ct.i], bodies[ct.j]));
      add_quad(q, ct.W_nn, ct.W_nt, ct.W_tt, {ct.R_n, ct.R_t}, ra);
    }
  } else {
    bond_check(chunk_of(bonds, c - quad_chunks), bodies, q);
  }
  return q;
}

void add_sums(QuadSums& q, const QuadSums& c) {
  q.WR2 += c.WR2;
  q.RWR += c.RWR;
  q.dv2 += c.dv2;
  q.dv2r2 += c.dv2r2;
  q.rdv += c.rdv;
  q.n += c.n;
}

QuadCheck residual_of(const QuadSums& q) {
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

QuadCheck quad_residual(const std::array<QuadSums, 2 * quad_chunks>& chunks) {
  QuadSums q;
  for (const QuadSums& c : chunks) add_sums(q, c);
  return residual_of(q);
}

}  // namespace

QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const BondContact> bonds,
                     std::span<const SolverBody> bodies) {
  std::array<QuadSums, 2 * quad_chunks> chunks{};
  for (int c = 0; c < 2 * quad_chunks; ++c) chunks[static_cast<std::size_t>(c)] = quad_chunk(contacts, bonds, bodies, c);
  return quad_residual(chunks);
}

QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const SolverBody> bodies) {
  return nlgs_check(contacts, {}, bodies);
}

// --- The packed solve (core/pack.hpp) ---
//
// The unknowns are the lanes of the plan's blocks in its unknowns' order (SweepPlan::blocks), 2 lanes-vectors a
// block (normal, tangential), cut into 2 quad_chunks fixed chunks, and the bodies into as many; member `rank`
// works on a contiguous range of chunks (the blocks come band by band and the particles are numbered in
// spatial order, so its chunks hold the records and bodies it sweeps). Every pass over them is elementwise or
// summed per chunk, the chunks' sums added in chunk order by member 0: the numbers do not depend on the team.
// The passes that write the bodies from the records (sweeps, impulses applied) are ordered passes
// (core/pack.hpp): each body gets its changes in the sweep's order, whatever the team.
namespace {

constexpr int accel_chunks = 2 * quad_chunks;
// Anderson's safeguard: the history is dropped when the change |G(x) - x|^2 is this many times the smallest
// since the history began (the extrapolation diverges). Not every growth: the residual of an accelerated
// iteration is not monotone, and dropping the history at every growth (3 sweeps in 4 on the bonded lattice of
// tests/core/test_relaxation.cpp) loses nearly all of the gain there (35,753 plain sweeps: 32,791 against
// 18,255); on cell-medium the two differ by 7 %.
constexpr double growth_limit = 100.0;
// ... and when a coefficient exceeds this in magnitude (a sanity bound: the coefficients of a slowly
// converging bonded lattice pass 50, those of a least-squares problem at round-off reach 1e7).
constexpr double gamma_limit = 1e6;
// ... and while the change is below this share of the impulses (round-off: nothing left to accelerate). At
// round-off the least-squares problem fits noise: its coefficients (8e4 on a converged single contact, under
// gamma_limit) multiplied the rounding of the bodies' velocities, which carry the same corrections as the
// impulses but rounded at their own magnitude, until the two parted: the rolling disk of
// tests/core/test_drives.cpp ended a step with its friction saturated and the check "converged" on it.
constexpr double roundoff_change = 1e-12;

struct Range {
  std::size_t begin = 0, end = 0;
};
inline Range chunk_range(std::size_t n, int c) {
  return {n * static_cast<std::size_t>(c) / accel_chunks, n * static_cast<std::size_t>(c + 1) / accel_chunks};
}
// Member rank's chunks.
inline Range member_chunks(int rank, int size) {
  return {static_cast<std::size_t>(accel_chunks * rank / size), static_cast<std::size_t>(accel_chunks * (rank + 1) / size)};
}

constexpr std::size_t per_block = 2 * lanes;  // doubles a block of unknowns takes in a per-unknown array

// Calls on_bonds(blocks, first) and on_contacts(blocks, first) for the blocks of unknowns [begin, end) of the
// plan, in order (first: the unknowns' index of the span's first block).
template <class B, class C>
void for_blocks(SweepPlan& plan, Range r, B&& on_bonds, C&& on_contacts) {
  for (const SweepGroup& g : plan.groups()) {
    const std::size_t g0 = static_cast<std::size_t>(g.first);
    const std::size_t nb = static_cast<std::size_t>(g.bond_end - g.bond_begin);
    const std::size_t g1 = g0 + nb + static_cast<std::size_t>(g.contact_end - g.contact_begin);
    if (g1 <= r.begin) continue;
    if (g0 >= r.end) break;
    std::size_t b = std::max(r.begin, g0), e = std::min(r.end, g0 + nb);
    if (b < e) on_bonds(std::span<BondLanes>(plan.bond_blocks).subspan(static_cast<std::size_t>(g.bond_begin) + (b - g0), e - b), b);
    b = std::max(r.begin, g0 + nb);
    e = std::min(r.end, g1);
    if (b < e) {
      on_contacts(std::span<ContactLanes>(plan.contact_blocks).subspan(static_cast<std::size_t>(g.contact_begin) + (b - g0 - nb), e - b), b);
    }
  }
}

inline std::span<BondLanes> bond_span(SweepPlan& plan, const SweepGroup& g) {
  return std::span<BondLanes>(plan.bond_blocks).subspan(static_cast<std::size_t>(g.bond_begin),
                                                        static_cast<std::size_t>(g.bond_end - g.bond_begin));
}
inline std::span<ContactLanes> contact_span(SweepPlan& plan, const SweepGroup& g) {
  return std::span<ContactLanes>(plan.contact_blocks).subspan(static_cast<std::size_t>(g.contact_begin),
                                                              static_cast<std::size_t>(g.contact_end - g.contact_begin));
}
inline std::size_t contact_first(const SweepGroup& g) {
  return static_cast<std::size_t>(g.first + (g.bond_end - g.bond_begin));
}
inline bool owns(const SweepGroup& g, int rank, int size) { return size == 1 || g.owner == rank; }

// The ordered passes of a solve, counted on each member (every member makes the same ones).
struct Passes {
  SweepPlan& plan;
  int rank, size;
  std::uint32_t next = 0;
  template <class Fn>
  void run(Fn&& fn) {
    ordered_pass(plan, rank, size, next++, fn);
  }
};

// The start of a solve, on every member: its groups packed from the records (the warm starts with them), then
// the warm starts applied to the bodies (v = v_free + M^-1 H R, in the sweep's order).
void pack_and_warm_start(SweepPlan& plan, std::span<const Contact> contacts, std::span<const BondContact> bonds,
                         SolverBody* bodies, Passes& passes) {
  for (const SweepGroup& g : plan.groups()) {
    if (owns(g, passes.rank, passes.size)) pack_group(plan, g, contacts, bonds);
  }
  passes.run([&](const SweepGroup& g) {
    apply_blocks(bond_span(plan, g), bodies, nullptr);
    apply_blocks(contact_span(plan, g), bodies, nullptr);
  });
}

void unpack_owned(SweepPlan& plan, std::span<Contact> contacts, std::span<BondContact> bonds, int rank, int size) {
  for (const SweepGroup& g : plan.groups()) {
    if (owns(g, rank, size)) unpack_group(plan, g, contacts, bonds);
  }
}

// One plain sweep (bonds, then contacts, group by group).
void plain_sweep(Passes& passes, SolverBody* bodies, double omega) {
  passes.run([&](const SweepGroup& g) {
    sweep_blocks(bond_span(passes.plan, g), bodies, omega);
    sweep_blocks(contact_span(passes.plan, g), bodies, omega);
  });
}

// A check pass and, at a converged check, the refresh: what both solves do at a check. Every member of the
// team calls run(); it returns true when the solve is done. When the refresh changed records, they are packed
// again (their operators) and the recheck scheme takes the Quad residual again at once on them, done if it is
// still below tol; otherwise (and always with fixed_point) member 0 calls moved() (the accelerated solve drops
// its history there) and the sweeps go on. So every state returned below the cap meets Quad on its final
// operators.
struct CheckPass {
  std::array<QuadSums, 2 * quad_chunks> chunks{};
  std::atomic<int> changed{0};  // records the members' refresh changed at this check (nothing allocated per solve)
  bool converged = false;       // written by member 0 between two barriers, read by all after the second
  bool stale = false;           // member 0: the records changed after the last measure (the state returned then
                                // is not known to meet Quad: StepStats::quad_unmet)

  // The Quad residual of the blocks into stats (member 0) and `converged` (all members); with `sync_first`, once
  // every member has finished what it was doing.
  void measure(SweepPlan& plan, const SolverBody* bodies, double tol, StepStats& stats, int rank, int size, Team* team,
               bool sync_first) {
    if (size > 1 && sync_first) team->barrier();
    const Range mine = member_chunks(rank, size);
    const std::size_t n = plan.blocks.size();
    for (std::size_t c = mine.begin; c < mine.end; ++c) {
      QuadSums q;
      for_blocks(plan, chunk_range(n, static_cast<int>(c)),
                 [&](std::span<BondLanes> b, std::size_t) { check_blocks(std::span<const BondLanes>(b), bodies, q); },
                 [&](std::span<ContactLanes> b, std::size_t) { check_blocks(std::span<const ContactLanes>(b), bodies, q); });
      chunks[c] = q;
    }
    if (size > 1) team->barrier();
    if (rank == 0) {
      const QuadCheck q = quad_residual(chunks);
      ++stats.checks;
      stats.residual = q.residual;
      stats.n_active = q.n_active;
      converged = q.residual < tol;
      stats.converged = converged;
      stale = false;
    }
    if (size > 1) team->barrier();
  }

  template <class Moved>
  bool run(SweepPlan& plan, std::span<const BondContact> bonds, const SolverBody* bodies, const SolverSettings& settings,
           const Refresh* refresh, StepStats& stats, int sweep, int rank, int size, Team* team, bool sync_first,
           Moved moved) {
    auto sync = [&]() {
      if (size > 1) team->barrier();
    };
    if (rank == 0) stats.sweeps = sweep;
    measure(plan, bodies, settings.tol, stats, rank, size, team, sync_first);
    if (!converged) return false;
    if (rank == 0 && stats.first_converged == 0) stats.first_converged = sweep;
    // Converged on these records: refresh them (the sums above are taken, so the records may change).
    if (refresh == nullptr) return true;
    if (stats.damage_passes >= max_refreshes) {
      if (rank == 0) stats.refresh_limited = true;
      return true;
    }
    changed.fetch_add((*refresh)(rank, size), std::memory_order_relaxed);
    sync();
    const bool refreshed = changed.load(std::memory_order_relaxed) > 0;
    sync();  // (every member has read it)
    if (!refreshed) return true;
    if (rank == 0) {
      changed.store(0, std::memory_order_relaxed);
      ++stats.damage_passes;
      stale = true;
    }
    for (const SweepGroup& g : plan.groups()) {
      if (owns(g, rank, size)) repack_bond_operators(plan, g, bonds);
    }
    if (settings.damage_scheme == DamageScheme::recheck) {
      measure(plan, bodies, settings.tol, stats, rank, size, team, true);
      if (converged) return true;
    }
    if (rank == 0) {
      stats.converged = false;
      converged = false;
      moved();
    }
    sync();
    return false;
  }
};

// Plain sweeps, checked every check_every.
StepStats plain_solve(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                      const SolverSettings& settings, SweepPlan& plan, Team* team, const Refresh* refresh) {
  StepStats stats;
  stats.n_contacts = static_cast<Index>(contacts.size() + bonds.size());
  stats.converged = false;
  const int size = plan.members;
  const double omega = settings.relaxation;
  const int every = std::max(1, settings.check_every);
  CheckPass check;
  plan.done.reset(plan.group_count);
  auto member = [&](int rank) {
    Passes passes{plan, rank, size};
    pack_and_warm_start(plan, contacts, bonds, bodies.data(), passes);
    for (int sweep = 1; sweep <= settings.max_sweeps; ++sweep) {
      plain_sweep(passes, bodies.data(), omega);
      if (sweep % every != 0 && sweep != settings.max_sweeps) continue;
      if (check.run(plan, bonds, bodies.data(), settings, refresh, stats, sweep, rank, size, team, true, [] {})) break;
    }
    unpack_owned(plan, contacts, bonds, rank, size);
  };
  on_team(size > 1 ? team : nullptr, member);
  if (!stats.converged) {
    stats.sweeps = settings.max_sweeps;
    stats.hit_cap = true;
  }
  stats.quad_unmet = !stats.hit_cap && check.stale;
  return stats;
}

// --- Accelerated solve (nlgs.hpp's SolveWork), on the packed unknowns ---

using simd::vdouble;
using vfloat = float __attribute__((vector_size(4 * lanes)));

inline vdouble load_float(const float* p) {
  vfloat f;
  __builtin_memcpy(&f, p, sizeof f);
  return __builtin_convertvector(f, vdouble);
}

// Calls f(std::integral_constant<int, depth>{}): the passes are compiled for each depth.
template <class F>
inline void with_depth(int depth, F&& f) {
  switch (depth) {
    case 1: f(std::integral_constant<int, 1>{}); break;
    case 2: f(std::integral_constant<int, 2>{}); break;
    case 3: f(std::integral_constant<int, 3>{}); break;
    case 4: f(std::integral_constant<int, 4>{}); break;
    case 5: f(std::integral_constant<int, 5>{}); break;
    case 6: f(std::integral_constant<int, 6>{}); break;
    case 7: f(std::integral_constant<int, 7>{}); break;
    default: f(std::integral_constant<int, 8>{}); break;
  }
}

inline void load_velocity(const SolverBody& b, double* v) {
  v[0] = b.vx;
  v[1] = b.vy;
  v[2] = b.omega;
}

// Start of a solve, the blocks of one chunk: the impulses the solve starts from (NNCG also takes them as its
// first sweep's start). Returns their |x|^2.
template <class L>
double start_blocks(std::span<L> blocks, std::size_t first, bool nncg, SolveWork& w) {
  vdouble xx = simd::splat(0.0);
  for (std::size_t q = 0; q < blocks.size(); ++q) {
    const vdouble rn = simd::load(blocks[q].R_n), rt = simd::load(blocks[q].R_t);
    double* r0 = w.R0.data() + (first + q) * per_block;
    simd::store(r0, rn);
    simd::store(r0 + lanes, rt);
    xx += rn * rn + rt * rt;
    if (nncg) {
      double* x = w.x_in.data() + (first + q) * per_block;
      simd::store(x, rn);
      simd::store(x + lanes, rt);
    }
  }
  return simd::sum(xx);
}

// NNCG after sweep k, the blocks of one chunk: f = g - x_in into f_prev.
template <class L>
void nncg_collect(std::span<L> blocks, std::size_t first, SolveWork& w, SolveWork::Dots& d) {
  vdouble ff = simd::splat(0.0);
  for (std::size_t q = 0; q < blocks.size(); ++q) {
    const std::size_t u = (first + q) * per_block;
    const vdouble fn = simd::load(blocks[q].R_n) - simd::load(&w.x_in[u]);
    const vdouble ft = simd::load(blocks[q].R_t) - simd::load(&w.x_in[u + lanes]);
    ff += fn * fn + ft * ft;
    simd::store(&w.f_prev[u], fn);
    simd::store(&w.f_prev[u + lanes], ft);
  }
  d.ff += simd::sum(ff);
}

// NNCG before sweep k + 1, the blocks of one chunk: the extrapolated impulses x = g + beta p, then p = f + beta p
// (the step from x_k to x_k+1), x stored as the sweep's input. (Anderson's corrections are made by the tapped
// sweep.)
template <class L>
void nncg_extrapolate(std::span<L> blocks, std::size_t first, SolveWork& w) {
  const double beta = w.beta;
  for (std::size_t q = 0; q < blocks.size(); ++q) {
    const std::size_t u = (first + q) * per_block;
    L& b = blocks[q];
    for (int a = 0; a < 2; ++a) {
      double* R = a == 0 ? b.R_n : b.R_t;
      double* p = &w.p[u + static_cast<std::size_t>(a) * lanes];
      const vdouble c = beta * simd::load(p);
      const vdouble r = simd::load(R) + c;
      simd::store(R, r);
      simd::store(p, simd::load(&w.f_prev[u + static_cast<std::size_t>(a) * lanes]) + c);
      simd::store(&w.x_in[u + static_cast<std::size_t>(a) * lanes], r);
    }
  }
}

// Anderson, the bodies [b, e) after a sweep and its coefficients: the sweep's velocity change as the new column
// of the bodies' history (in the slot its records wrote theirs to, when they did), then the next sweep's start,
// v -= dV gamma (the records' corrections are made by the next sweep, each before its local solve).
template <int D>
void anderson_bodies(std::span<SolverBody> bodies, Range br, SolveWork& w) {
  const int slot = w.column_slot;
  double* __restrict v_prev = w.v_prev.data();
  double* __restrict vhist = w.vhist.data();
  std::array<double, D> gamma;
  for (int s = 0; s < D; ++s) gamma[static_cast<std::size_t>(s)] = w.gamma[static_cast<std::size_t>(s)];
  const bool correct = w.m > 0;
  for (std::size_t k = br.begin; k < br.end; ++k) {
    const double v[3] = {bodies[k].vx, bodies[k].vy, bodies[k].omega};
    double* __restrict vp = v_prev + 3 * k;
    double* __restrict h = vhist + k * D * 3;
    if (slot >= 0) {
      for (int a = 0; a < 3; ++a) h[3 * slot + a] = v[a] - vp[a];
    }
    for (int a = 0; a < 3; ++a) vp[a] = v[a];
    if (!correct) continue;
    double c[3] = {0.0, 0.0, 0.0};
    for (int s = 0; s < D; ++s) {
      for (int a = 0; a < 3; ++a) c[a] += gamma[static_cast<std::size_t>(s)] * h[3 * s + a];
    }
    bodies[k].vx -= c[0];
    bodies[k].vy -= c[1];
    bodies[k].omega -= c[2];
  }
}

// NNCG: v_prev = the sweep's velocity change; then v += beta V(p), V(p) = change + beta V(p), v_in = v.
void nncg_collect_bodies(std::span<const SolverBody> bodies, Range br, SolveWork& w) {
  for (std::size_t k = br.begin; k < br.end; ++k) {
    double v[3];
    load_velocity(bodies[k], v);
    for (int a = 0; a < 3; ++a) w.v_prev[3 * k + a] = v[a] - w.v_in[3 * k + a];
  }
}

void nncg_extrapolate_bodies(std::span<SolverBody> bodies, Range br, SolveWork& w) {
  const double beta = w.beta;
  for (std::size_t k = br.begin; k < br.end; ++k) {
    double* vp = &w.vp[3 * k];
    double c[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = beta * vp[a];
      vp[a] = w.v_prev[3 * k + a] + c[a];
    }
    bodies[k].vx += c[0];
    bodies[k].vy += c[1];
    bodies[k].omega += c[2];
    load_velocity(bodies[k], &w.v_in[3 * k]);
  }
}

// Member 0, after a collect: the new Anderson coefficients (or NNCG's beta) from the chunks' sums; returns
// |f|^2. Drops the history (restarts) when |f| grew, or when the least-squares problem is singular.
double accelerate_coefficients(Acceleration kind, const SolveWork::Dots& sums, SolveWork& w, StepStats& stats) {
  const int D = w.depth;
  const double ff = sums.ff;
  auto restart = [&]() {
    w.ff_min = ff;
    w.m = 0;
    w.gamma.fill(0.0);
    w.beta = 0.0;
    ++stats.restarts;
  };
  if (!w.has_prev) {
    w.has_prev = true;
    w.m = 0;
    w.gamma.fill(0.0);
    w.beta = 0.0;
    w.ff_prev = ff;
    w.ff_min = ff;
    double xx = 0.0;
    for (const double s : w.start_sq) xx += s;
    w.scale_sq = (std::sqrt(xx) + std::sqrt(ff)) * (std::sqrt(xx) + std::sqrt(ff));
    return ff;
  }
  const double ff_old = w.ff_prev;
  w.ff_prev = ff;
  if (kind == Acceleration::nncg) {
    // Fletcher-Reeves on the change; beta > 1 (the change grew) restarts.
    if (ff > ff_old || !(ff_old > 0.0)) {
      restart();
    } else {
      w.beta = ff / ff_old;
    }
    return ff;
  }
  // The new column's products with every slot (row and column `head` of the ring's Gram matrix).
  const int h = w.head;
  for (int t = 0; t < D; ++t) {
    const double g = sums.gram[static_cast<std::size_t>(t)];
    w.gram[static_cast<std::size_t>(h * D + t)] = g;
    w.gram[static_cast<std::size_t>(t * D + h)] = g;
  }
  w.m = std::min(w.m + 1, D);
  w.head = (h + 1) % D;
  const bool grew = ff > growth_limit * w.ff_min;
  w.ff_min = std::min(w.ff_min, ff);
  if (grew || ff <= roundoff_change * roundoff_change * w.scale_sq) {
    restart();
    return ff;
  }
  // min |f - dF gamma| over the m newest slots: (dF^T dF + eps tr I) gamma = dF^T f.
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, SolveWork::max_depth, SolveWork::max_depth>;
  using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, SolveWork::max_depth, 1>;
  const int m = w.m;
  std::array<int, SolveWork::max_depth> slot{};
  for (int j = 0; j < m; ++j) slot[static_cast<std::size_t>(j)] = ((h - j) % D + D) % D;
  Small A(m, m);
  SmallVec b(m);
  double trace = 0.0;
  for (int j = 0; j < m; ++j) {
    const int sj = slot[static_cast<std::size_t>(j)];
    b(j) = sums.rhs[static_cast<std::size_t>(sj)];
    for (int l = 0; l < m; ++l) A(j, l) = w.gram[static_cast<std::size_t>(sj * D + slot[static_cast<std::size_t>(l)])];
    trace += A(j, j);
  }
  for (int j = 0; j < m; ++j) A(j, j) += 1e-12 * trace;
  const Eigen::LDLT<Small> ldlt(A);
  const SmallVec x = ldlt.solve(b);
  if (ldlt.info() != Eigen::Success || !(trace > 0.0) || !x.allFinite() || x.cwiseAbs().maxCoeff() > gamma_limit) {
    restart();
    return ff;
  }
  w.gamma.fill(0.0);
  for (int j = 0; j < m; ++j) w.gamma[static_cast<std::size_t>(slot[static_cast<std::size_t>(j)])] = x(j);
  return ff;
}

// One tapped sweep (Anderson): each group's blocks with their history.
void tapped_sweep(Passes& passes, SolverBody* bodies, double omega, SolveWork& w) {
  const std::size_t hist_block = static_cast<std::size_t>(w.depth) * 4 * lanes;
  auto tap_at = [&](std::size_t u, SweepSums* sums) {
    LaneTap t;
    t.hist = w.hist.data() + u * hist_block;
    t.gamma = w.m > 0 ? w.gamma.data() : nullptr;
    t.f_prev = w.f_last.data() + u * per_block;
    t.sums = sums;
    t.depth = w.depth;
    t.slot = w.head;
    t.column = w.has_prev;
    return t;
  };
  const SweepGroup* first = passes.plan.group_store.data();
  passes.run([&](const SweepGroup& g) {
    // The bodies it is the first to touch: their history column and the extrapolation (before their records).
    for (Index r = g.new_begin; r < g.new_end; ++r) {
      const std::pair<Index, Index> b = passes.plan.new_bodies[static_cast<std::size_t>(r)];
      const Range br{static_cast<std::size_t>(b.first), static_cast<std::size_t>(b.second)};
      with_depth(w.depth, [&](auto D) { anderson_bodies<decltype(D)::value>(std::span<SolverBody>(bodies, br.end), br, w); });
    }
    // (the group's sums: its owner's, added in its order, so that they do not depend on the team)
    SweepSums* sums = &w.group_sums[static_cast<std::size_t>(&g - first)];
    *sums = SweepSums{};
    sweep_blocks(bond_span(passes.plan, g), bodies, omega, tap_at(static_cast<std::size_t>(g.first), sums));
    sweep_blocks(contact_span(passes.plan, g), bodies, omega, tap_at(contact_first(g), sums));
  });
}

StepStats accelerated_solve(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                            const SolverSettings& settings, SweepPlan& plan, Team* team, const Refresh* refresh,
                            SolveWork& w) {
  StepStats stats;
  stats.n_contacts = static_cast<Index>(contacts.size() + bonds.size());
  stats.converged = false;
  const Acceleration kind = settings.acceleration;
  const bool nncg = kind == Acceleration::nncg;
  const int size = plan.members;
  const double omega = settings.relaxation;
  const int every = std::max(1, settings.check_every);
  // Sizing (the vectors keep their capacity from solve to solve).
  w.depth = nncg ? 1 : std::clamp(settings.depth, 1, SolveWork::max_depth);
  const std::size_t n = plan.blocks.size() * per_block, nbody = bodies.size();
  w.R0.resize(n);
  for (std::vector<double>* v : {&w.v0, &w.v_prev}) v->resize(3 * nbody);
  if (nncg) {
    w.v_in.resize(3 * nbody);
    w.x_in.resize(n);
    w.f_prev.resize(n);
    w.p.assign(n, 0.0);
    w.vp.assign(3 * nbody, 0.0);
  } else {
    w.f_last.resize(n);
    w.hist.resize(2 * n * static_cast<std::size_t>(w.depth));
    w.vhist.resize(3 * nbody * static_cast<std::size_t>(w.depth));
    w.group_sums.resize(plan.group_count);
  }
  w.column_slot = -1;
  w.m = 0;
  w.head = 0;
  w.has_prev = false;
  w.gamma.fill(0.0);
  w.beta = 0.0;
  plan.done.reset(plan.group_count);

  CheckPass checker;
  bool check = false;                     // written by member 0 between two barriers
  double calibration = 0.0;               // the last check's residual over its sweep's change
  double theta = 1.0;                     // NNCG's predicted checks: below theta tol (0.1 once damage changed)
  double own_ratio = 1.0;                 // Anderson: the last check's residual over its sweep's own residual
  double own_at_check = 0.0;
  int last_check = 0;
  const std::size_t nblocks = plan.blocks.size();
  // Anderson can stall on a hard step: its sweeps keep changing the impulses by the same amount, a cycle its short
  // history does not break, where over-relaxed plain sweeps still converge. Stalled: past stall_after sweeps, the
  // change |f| has not fallen by a tenth in the last stall_window sweeps (a converging solve's falls
  // geometrically, Anderson's with rises); then plain sweeps over-relaxed at stall_relaxation to the end of the
  // step. Off by default (docs/model.md §3): at 400 it saves 3 of 6 capped steps on cell-small at 1 MPa, 10 m/s,
  // gamma 0.38 N (8 members of 30,000 steps) but caps 2 steps of the paper's cell that converge in 712 sweeps
  // without it. (member 0 decides, between two barriers)
  constexpr int stall_window = 50;
  bool stall = false;
  double stall_mark = 0.0;  // the change to fall below 0.9 of
  int stall_at = 0;         // the sweep it was set at
  auto member = [&](int rank) {
    auto sync = [&]() {
      if (size > 1) team->barrier();
    };
    Passes passes{plan, rank, size};
    const Range mine = member_chunks(rank, size);
    pack_and_warm_start(plan, contacts, bonds, bodies.data(), passes);
    sync();
    for (std::size_t c = mine.begin; c < mine.end; ++c) {
      double& xx = w.start_sq[c];
      xx = 0.0;
      for_blocks(plan, chunk_range(nblocks, static_cast<int>(c)),
                 [&](std::span<BondLanes> b, std::size_t first) { xx += start_blocks(b, first, nncg, w); },
                 [&](std::span<ContactLanes> b, std::size_t first) { xx += start_blocks(b, first, nncg, w); });
      const Range br = chunk_range(nbody, static_cast<int>(c));
      for (std::size_t k = br.begin; k < br.end; ++k) {
        load_velocity(bodies[k], &w.v0[3 * k]);
        if (nncg) load_velocity(bodies[k], &w.v_in[3 * k]);
      }
    }
    sync();
    for (int sweep = 1; sweep <= settings.max_sweeps; ++sweep) {
      if (nncg) {
        plain_sweep(passes, bodies.data(), omega);
      } else {
        // (past stall_after, plain over-relaxed sweeps: the history is dropped after each, below)
        tapped_sweep(passes, bodies.data(), stall ? settings.stall_relaxation : omega, w);
      }
      sync();
      if (nncg) {
        // The sweep's change, per chunk.
        for (std::size_t c = mine.begin; c < mine.end; ++c) {
          SolveWork::Dots& d = w.dots[c];
          d = SolveWork::Dots{};
          for_blocks(plan, chunk_range(nblocks, static_cast<int>(c)),
                     [&](std::span<BondLanes> b, std::size_t first) { nncg_collect(b, first, w, d); },
                     [&](std::span<ContactLanes> b, std::size_t first) { nncg_collect(b, first, w, d); });
          nncg_collect_bodies(bodies, chunk_range(nbody, static_cast<int>(c)), w);
        }
        sync();
      }
      if (rank == 0) {
        SolveWork::Dots total;
        QuadSums own;  // (Anderson: the sweep's Quad sums of its own changes)
        if (nncg) {
          for (const SolveWork::Dots& d : w.dots) total.ff += d.ff;
        } else {
          for (std::size_t k = 0; k < plan.group_count; ++k) {
            const SweepSums& g = w.group_sums[k];
            total.ff += g.ff;
            for (int t = 0; t < w.depth; ++t) {
              total.gram[static_cast<std::size_t>(t)] += g.gram[static_cast<std::size_t>(t)];
              total.rhs[static_cast<std::size_t>(t)] += g.rhs[static_cast<std::size_t>(t)];
            }
            add_sums(own, g.quad);
          }
          w.column_slot = w.has_prev ? w.head : -1;
        }
        const double change = std::sqrt(accelerate_coefficients(kind, total, w, stats));
        if (!nncg && settings.stall_after > 0 && !stall) {
          if (stall_at == 0 || change < 0.9 * stall_mark) {
            stall_mark = change;
            stall_at = sweep;
          } else if (sweep - stall_at >= stall_window && sweep > settings.stall_after) {
            stall = true;
          }
        }
        if (stall) {
          w.m = 0;
          w.gamma.fill(0.0);
        }
        // Predicted: Anderson, the sweep's own Quad residual times the last check's ratio of the two; NNCG, the
        // change times the last check's residual over its change.
        const double own_residual = nncg ? 0.0 : residual_of(own).residual;
        // (Anderson: only once a check has measured the ratio: a solve that stops at its first sweeps, just below
        // tol, leaves a kinetic energy that a quiet sample never loses; measured: cell-small's preparation at
        // 1 MPa stalled at 6.7e-11 J against its rest bound 2.5e-15 J)
        const bool predicted = settings.predict_checks &&
                               (nncg ? calibration > 0.0 && calibration * change < theta * settings.tol
                                     : last_check > 0 && own_ratio * own_residual < settings.tol);
        check = sweep - last_check >= every || sweep == settings.max_sweeps || predicted;
        if (check) {
          last_check = sweep;
          calibration = change > 0.0 ? 1.0 / change : 0.0;  // times the residual, below
          own_at_check = own_residual;
        }
      }
      sync();
      if (check) {
        // A refresh that changed records changed the map: its history no longer describes it.
        const bool done = checker.run(plan, bonds, bodies.data(), settings, refresh, stats, sweep, rank, size, team,
                                      false, [&] {
                                        w.has_prev = false;
                                        w.m = 0;
                                        w.gamma.fill(0.0);
                                        w.beta = 0.0;
                                        theta = 0.1;
                                      });
        if (done) break;
        if (rank == 0) {
          calibration *= stats.residual;
          if (own_at_check > 0.0) own_ratio = stats.residual / own_at_check;
        }
      }
      // The next sweep's start.
      for (std::size_t c = mine.begin; c < mine.end && nncg; ++c) {
        const Range br = chunk_range(nbody, static_cast<int>(c));
        {
          for_blocks(plan, chunk_range(nblocks, static_cast<int>(c)),
                     [&](std::span<BondLanes> b, std::size_t first) { nncg_extrapolate(b, first, w); },
                     [&](std::span<ContactLanes> b, std::size_t first) { nncg_extrapolate(b, first, w); });
          nncg_extrapolate_bodies(bodies, br, w);
        }
      }
      // (Anderson: the bodies are moved by the next sweep, each group its own before its records, tapped_sweep)
      if (nncg) sync();
    }
    // The velocities again from the impulses, v = v_start + M^-1 H^T (R - R_start): the extrapolations moved them
    // by stored differences, whose rounding would otherwise add up from step to step.
    sync();
    for (std::size_t c = mine.begin; c < mine.end; ++c) {
      const Range br = chunk_range(nbody, static_cast<int>(c));
      for (std::size_t k = br.begin; k < br.end; ++k) {
        bodies[k].vx = w.v0[3 * k];
        bodies[k].vy = w.v0[3 * k + 1];
        bodies[k].omega = w.v0[3 * k + 2];
      }
    }
    sync();
    passes.run([&](const SweepGroup& g) {
      apply_blocks(bond_span(plan, g), bodies.data(), w.R0.data() + static_cast<std::size_t>(g.first) * per_block);
      apply_blocks(contact_span(plan, g), bodies.data(), w.R0.data() + contact_first(g) * per_block);
    });
    unpack_owned(plan, contacts, bonds, rank, size);
  };
  on_team(size > 1 ? team : nullptr, member);
  if (!stats.converged) {
    stats.sweeps = settings.max_sweeps;
    stats.hit_cap = true;
  }
  stats.quad_unmet = !stats.hit_cap && checker.stale;
  return stats;
}

}  // namespace

void nlgs_sweeps(std::span<SolverBody> bodies, double omega, int count, SweepPlan& plan, Team* team) {
  const int size = plan.members;
  plan.done.reset(plan.group_count);
  on_team(size > 1 ? team : nullptr, [&](int rank) {
    Passes passes{plan, rank, size};
    for (int k = 0; k < count; ++k) plain_sweep(passes, bodies.data(), omega);
  });
}

void pack_records(std::span<const Contact> contacts, std::span<const BondContact> bonds, SweepPlan& plan) {
  for (const SweepGroup& g : plan.groups()) pack_group(plan, g, contacts, bonds);
}

StepStats nlgs_solve(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                     const SolverSettings& settings, SweepPlan& plan, Team* team, const Refresh* refresh,
                     SolveWork* work) {
  if (contacts.empty() && bonds.empty()) {
    StepStats stats;
    stats.converged = true;
    return stats;
  }
  if (settings.acceleration == Acceleration::none) {
    return plain_solve(contacts, bonds, bodies, settings, plan, team, refresh);
  }
  if (work != nullptr) return accelerated_solve(contacts, bonds, bodies, settings, plan, team, refresh, *work);
  SolveWork temporary;
  return accelerated_solve(contacts, bonds, bodies, settings, plan, team, refresh, temporary);
}

}  // namespace tribo::core
