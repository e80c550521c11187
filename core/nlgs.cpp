// Nonlinear Gauss-Seidel: local 2x2 Signorini-Coulomb solves, sweeps and the Quad convergence check.
#include "core/nlgs.hpp"

#include <algorithm>
#include <atomic>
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

QuadCheck quad_residual(const std::array<QuadSums, 2 * quad_chunks>& chunks) {
  QuadSums q;
  for (const QuadSums& c : chunks) {
    q.WR2 += c.WR2;
    q.RWR += c.RWR;
    q.dv2 += c.dv2;
    q.dv2r2 += c.dv2r2;
    q.rdv += c.rdv;
    q.n += c.n;
  }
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

// Cuts `records` into runs of records sharing no body, merging runs shorter than min_parallel.
template <class C>
void plan_records(std::span<const C> records, Index n_particles, SweepPlan& plan, std::vector<SweepSegment>& out) {
  out.clear();
  const Index n = static_cast<Index>(records.size());
  Index begin = 0;
  auto close = [&](Index end) {
    if (end == begin) return;
    const bool parallel = end - begin >= plan.min_parallel;
    if (!parallel && !out.empty() && !out.back().parallel) {
      out.back().end = end;  // merge into the serial segment before
    } else {
      out.push_back({begin, end, parallel, 0.0f});
    }
    begin = end;
  };
  // Where each serial segment's particles are, as a fraction of the particle numbering.
  auto locate = [&]() {
    for (SweepSegment& g : out) {
      if (g.parallel) continue;
      double sum = 0.0;
      Index count = 0;
      for (Index k = g.begin; k < g.end; ++k) {
        const C& c = records[static_cast<std::size_t>(k)];
        for (const Index b : {c.i, c.j}) {
          if (b < n_particles) {
            sum += b;
            ++count;
          }
        }
      }
      g.where = count > 0 && n_particles > 0 ? static_cast<float>(sum / count / n_particles) : 0.0f;
    }
  };
  std::int64_t id = ++plan.run_id;
  for (Index k = 0; k < n; ++k) {
    const C& c = records[static_cast<std::size_t>(k)];
    std::int64_t& si = plan.stamp[static_cast<std::size_t>(c.i)];
    std::int64_t& sj = plan.stamp[static_cast<std::size_t>(c.j)];
    if (si == id || sj == id) {
      close(k);
      id = ++plan.run_id;
    }
    si = id;
    sj = id;
  }
  close(n);
  locate();
}

// Runs one sweep's segments on member `rank` of `size`, each split as member_part says; a barrier after each.
template <class C, class Sweep>
inline void sweep_segments(std::span<C> records, const std::vector<SweepSegment>& segments, int rank, int size,
                           Team* team, Sweep sweep) {
  if (size == 1) {
    if (!records.empty()) sweep(records);
    return;
  }
  for (const SweepSegment& s : segments) {
    const RecordRange part = member_part(s, rank, size);
    if (part.end > part.begin) sweep(records.subspan(part.begin, part.end - part.begin));
    team->barrier();
  }
}

// One sweep, bonds then contacts, on member `rank` of `size`.
inline void sweep_member(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                         double omega, const SweepPlan& plan, int rank, int size, Team* team) {
  sweep_segments(bonds, plan.bonds, rank, size, team,
                 [omega, bodies](std::span<BondContact> r) { bond_sweep(r, bodies, omega); });
  sweep_segments(contacts, plan.contacts, rank, size, team,
                 [omega, bodies](std::span<Contact> r) { nlgs_sweep(r, bodies, omega); });
}

}  // namespace

void plan_sweeps(std::span<const Contact> contacts, std::span<const BondContact> bonds, Index n_particles,
                 Index n_bodies, SweepPlan& plan) {
  if (plan.stamp.size() != static_cast<std::size_t>(n_bodies)) {
    plan.stamp.assign(static_cast<std::size_t>(n_bodies), 0);
    plan.run_id = 0;
  }
  plan_records(bonds, n_particles, plan, plan.bonds);
  plan_records(contacts, n_particles, plan, plan.contacts);
}

void apply_impulses(std::span<const BondContact> bonds, std::span<SolverBody> bodies, const SweepPlan& plan,
                    Team* team) {
  const int size = team != nullptr ? team->size() : 1;
  on_team(team, [&](int rank) {
    sweep_segments(bonds, plan.bonds, rank, size, team,
                   [bodies](std::span<const BondContact> r) { apply_stored_impulses(r, bodies); });
  });
}

QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const BondContact> bonds,
                     std::span<const SolverBody> bodies) {
  std::array<QuadSums, 2 * quad_chunks> chunks{};
  for (int c = 0; c < 2 * quad_chunks; ++c) chunks[static_cast<std::size_t>(c)] = quad_chunk(contacts, bonds, bodies, c);
  return quad_residual(chunks);
}

QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const SolverBody> bodies) {
  return nlgs_check(contacts, {}, bodies);
}

void nlgs_sweeps(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                 double omega, int count, const SweepPlan& plan, Team* team) {
  const int size = team != nullptr ? team->size() : 1;
  on_team(team, [&](int rank) {
    for (int k = 0; k < count; ++k) sweep_member(contacts, bonds, bodies, omega, plan, rank, size, team);
  });
}

StepStats nlgs_solve(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                     const SolverSettings& settings, const SweepPlan& plan, Team* team, const Refresh* refresh) {
  StepStats stats;
  stats.n_contacts = static_cast<Index>(contacts.size() + bonds.size());
  stats.converged = false;
  if (contacts.empty() && bonds.empty()) {
    stats.converged = true;
    return stats;
  }
  const int size = team != nullptr ? team->size() : 1;
  const double omega = settings.relaxation;
  const int every = std::max(1, settings.check_every);
  std::array<QuadSums, 2 * quad_chunks> chunks{};
  std::atomic<int> changed{0};  // records the members' refresh changed at this check (nothing allocated per solve)
  bool converged = false;  // written by rank 0 between two barriers, read by all after the second
  auto member = [&](int rank) {
    for (int sweep = 1; sweep <= settings.max_sweeps; ++sweep) {
      sweep_member(contacts, bonds, bodies, omega, plan, rank, size, team);
      if (sweep % every != 0 && sweep != settings.max_sweeps) continue;
      for (int c = rank; c < 2 * quad_chunks; c += size) {
        chunks[static_cast<std::size_t>(c)] = quad_chunk(contacts, bonds, bodies, c);
      }
      if (size > 1) team->barrier();
      if (rank == 0) {
        const QuadCheck q = quad_residual(chunks);
        stats.sweeps = sweep;
        ++stats.checks;
        stats.residual = q.residual;
        stats.n_active = q.n_active;
        converged = q.residual < settings.tol;
        stats.converged = converged;
      }
      if (size > 1) team->barrier();
      if (!converged) continue;
      // Converged on these records: refresh them (the sums above are taken, so the records may change).
      if (refresh == nullptr || stats.damage_passes >= max_refreshes) return;
      changed.fetch_add((*refresh)(rank, size), std::memory_order_relaxed);
      if (size > 1) team->barrier();
      if (rank == 0) {
        const int moved = changed.exchange(0, std::memory_order_relaxed);
        if (moved > 0) {
          ++stats.damage_passes;
          stats.converged = false;
        }
        converged = stats.converged;
      }
      if (size > 1) team->barrier();
      if (converged) return;
    }
  };
  on_team(team, member);
  if (!stats.converged) {
    stats.sweeps = settings.max_sweeps;
    stats.hit_cap = true;
  }
  return stats;
}

}  // namespace tribo::core
