// Nonlinear Gauss-Seidel solver of the contact problem of one time step (docs/model.md §3, §4.1-4.2).
//
// Design note. The solver sees a plain view: an array of SolverBody records (velocity and inverse mass of
// every body, 48 bytes each) and arrays of Contact and BondContact records (geometry, local operator,
// impulses). A sweep rebuilds each record's local relative velocity from its two bodies, solves the 2x2
// Signorini-Coulomb problem exactly with the other records frozen, and applies the impulse increment to both
// bodies at once. Nothing is allocated and nothing is dispatched per record: every contact carries its
// friction coefficient and cohesive shift, so one projection serves the Coulomb and cohesive laws. The step's
// solve works on the records packed `lanes` at a time, band by band (core/pack.hpp), and writes their
// impulses back; the sweeps over plain record arrays below are the scalar reference (tests, benchmarks).
//
// Convergence uses LMGC90's `Quad` criterion (docs/model.md §3) in a check pass every `check_every` sweeps:
// each record is solved once more without updating (LMGC90's `solve_nlgs(i_check)`); r_b is the stored
// impulse, r_a the new one.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/bonds.hpp"
#include "core/contacts.hpp"
#include "core/local.hpp"
#include "core/pack.hpp"
#include "core/scene.hpp"
#include "core/team.hpp"

namespace tribo::core {

// Runs member(rank) on every member of `team` (or on this thread alone, as rank 0).
template <class F>
inline void on_team(Team* team, F&& member) {
  if (team != nullptr && team->size() > 1) {
    team->run(member);
  } else {
    member(0);
  }
}

// Member `rank` of `size`'s share [begin, end) of `count` records, for the work done record by record around the
// solve (each record alone, so that the split does not change the result).
struct RecordRange {
  std::size_t begin = 0, end = 0;
};
inline RecordRange member_records(std::size_t count, int rank, int size) {
  return {count * static_cast<std::size_t>(rank) / static_cast<std::size_t>(size),
          count * static_cast<std::size_t>(rank + 1) / static_cast<std::size_t>(size)};
}

inline constexpr int quad_chunks = 16;        // the check's sums: 2 quad_chunks fixed chunks of the blocks

// Quad criterion sums of one check pass, and the residual they give.
struct QuadCheck {
  int n_active = 0;        // contacts with r != 0
  double residual = 0.0;   // -, max of the three criteria scaled so that converged <=> residual < tol
};

// One Gauss-Seidel sweep over `contacts`, updating impulses and body velocities in place. With relaxation
// omega != 1 each impulse moves omega of the way from its stored value to the local solution and is
// projected back onto the admissible set (omega < 1 damps, 1 < omega < 2 over-relaxes).
void nlgs_sweep(std::span<Contact> contacts, std::span<SolverBody> bodies, double omega = 1.0);
// The same, tapped for an accelerated solve (core/local.hpp's SweepTap).
void nlgs_sweep(std::span<Contact> contacts, std::span<SolverBody> bodies, double omega, const SweepTap& tap);

// Check pass: solve each contact (and bond) once more without updating; return the Quad residual.
QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const BondContact> bonds,
                     std::span<const SolverBody> bodies);
QuadCheck nlgs_check(std::span<const Contact> contacts, std::span<const SolverBody> bodies);

// `count` plain sweeps of the packed records (pack_records) split over `team` as `plan` says (benchmarks).
void nlgs_sweeps(std::span<SolverBody> bodies, double omega, int count, SweepPlan& plan, Team* team);
// Packs every group of `plan`, as a solve does at its start (benchmarks).
void pack_records(std::span<const Contact> contacts, std::span<const BondContact> bonds, SweepPlan& plan);

// What a converged check pass refreshes (the bonds' damage, core/step.cpp): called on every member of the
// team, refresh(rank, size) updates its share of the records' operators and returns how many it changed.
// A non-owning reference to the callable (a std::function would allocate every step).
class Refresh {
 public:
  template <class F>
  explicit Refresh(F& f)
      : object_(&f), call_([](void* o, int rank, int size) { return (*static_cast<F*>(o))(rank, size); }) {}
  int operator()(int rank, int size) const { return call_(object_, rank, size); }

 private:
  void* object_;
  int (*call_)(void*, int, int);
};
// Refreshes that may change something, per solve: past them the records are left as they are.
inline constexpr int max_refreshes = 20;

// What an accelerated solve keeps between its sweeps (Workspace::solve, sized by the first solve, reused).
// Unknowns: the impulses (R_n, R_t) of the packed records, block by block in the plan's unknowns' order
// (core/pack.hpp: SweepPlan::blocks, 2 lanes-vectors a block, normal then tangential); the body velocities are
// affine in them (v = v_free + M^-1 H^T R), so every change of the unknowns made outside a sweep is made to the
// velocities at once, from stored velocity changes.
struct SolveWork {
  int depth = 0;                          // slots of the history
  std::vector<float> f_last;              // Anderson, per unknown: the last sweep's change G(x) - x
  std::vector<double> hist;               // Anderson, per block: `depth` slots of (dF_n, dF_t, dG_n, dG_t)
  std::vector<double> vhist;              // Anderson, per body: `depth` slots of dV (vx, vy, omega)
  std::vector<double> x_in, f_prev, p;    // NNCG, per unknown: the sweep's start and change, the last step
  std::vector<double> vp;                 // NNCG, per body: the last step's velocity change
  std::vector<double> R0;                 // per unknown: the impulses at the start (velocity resync)
  std::vector<double> v0, v_in, v_prev;   // per body (vx, vy, omega): at the start, before and after a sweep
  // |f|^2, dF_new . dF_s and dF_s . f per slot: NNCG per chunk of the unknowns (fixed, whatever the team),
  // Anderson per group of the plan (each added up by the tapped sweep as it goes, core/pack.hpp's SweepSums).
  static constexpr int max_depth = max_tap_depth;
  struct Dots {
    double ff = 0.0;
    std::array<double, max_depth> gram{}, rhs{};
  };
  std::array<Dots, 2 * quad_chunks> dots{};
  std::vector<SweepSums> group_sums;
  int column_slot = -1;                   // Anderson: the slot the last sweep wrote its column to (-1: none)
  std::array<double, 2 * quad_chunks> start_sq{};  // per chunk: |x|^2 of the impulses the solve starts from
  double scale_sq = 0.0;                            // Anderson: |x|^2's bound, (|x_0| + |f_1|)^2
  // The small dense problem, kept by member 0.
  std::array<double, max_depth * max_depth> gram{};  // dF_s . dF_t over the ring
  std::array<double, max_depth> gamma{};             // Anderson coefficients (0 for empty slots)
  double beta = 0.0;                                 // NNCG: the step's share of the last one
  double ff_prev = 0.0, ff_min = 0.0;                // |f|^2 of the last sweep, smallest since the history began
  int m = 0, head = 0;                               // slots in use, the slot the next column goes to
  bool has_prev = false;                             // f_prev and g_prev hold a sweep of this map
};

// Sweeps until the Quad residual is below settings.tol (checked every check_every sweeps) or the cap.
// `plan` is plan_sweeps of these records (for a team of plan.members: `team`'s size, or 1); `bodies` hold the
// free velocities, and plan.bodies_needed() of them (the padding lanes' at the end, zero). The solve packs the
// records, applies their impulses (the warm start), sweeps the groups in the plan's order (each its bonds, then
// its contacts) and writes the impulses back into the records. With `refresh`, a check whose residual is below tol calls it; if it
// changed records (StepStats::damage_passes counts those checks, at most max_refreshes), settings.damage_scheme
// says what follows: recheck, the Quad residual again at once on the new records, done if still below tol, else
// the sweeps go on; fixed_point, the sweeps go on until a converged check at which it changes nothing. Either
// way a state returned below the cap meets Quad on its final records. Damage is so evaluated only at converged iterates:
// with a softening law the fixed point reached depends on the path, and iterates that are not converged
// (over-relaxed ones overshoot) can land on a more damaged one (measured on the bonded lattice of
// tests/core/test_relaxation.cpp, whose over-relaxed run then stalled).
//
// Accelerated (settings.acceleration, docs/model.md §3): after each sweep x -> G(x), the next sweep starts from
// an extrapolation of the last sweeps, Anderson's G(x_k) - dG gamma (gamma the least-squares fit of the
// change f = G(x) - x by the history of its differences dF, depth `settings.depth`), or NNCG's
// G(x_k) + beta p (beta = |f_k|^2 / |f_k-1|^2, p the last step). The history is dropped when |f| grows, when
// its least-squares problem is singular (Anderson), when beta > 1 (NNCG) and when a refresh changed records;
// Anderson also keeps none while |f| is at round-off (below 1e-12 of |x|): a fit of round-off is noise, and
// its coefficients fed the noise back, growing, until a converged single contact ended saturated.
// Every iterate checked or returned is a sweep's output (admissible); the velocities are recomputed from the
// impulses at the end. With settings.predict_checks, a check is also made when the residual predicted from
// the sweep's change (scaled by the last check's residual over its change) is below tol (0.1 tol once a
// refresh changed records in this solve). All sums are over fixed chunks in a fixed order: the result does
// not depend on the team. `work` (nullptr: a temporary) keeps the history.
StepStats nlgs_solve(std::span<Contact> contacts, std::span<BondContact> bonds, std::span<SolverBody> bodies,
                     const SolverSettings& settings, SweepPlan& plan, Team* team = nullptr,
                     const Refresh* refresh = nullptr, SolveWork* work = nullptr);

// Apply the impulses stored in `contacts` to the bodies (warm start: v = v_free + M^-1 H R; the solve does its own).
void apply_impulses(std::span<const Contact> contacts, std::span<SolverBody> bodies);
void apply_impulses(std::span<const BondContact> bonds, std::span<SolverBody> bodies);

}  // namespace tribo::core
