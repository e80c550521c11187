// The packed solver view of a step's records and its schedule over a team (docs/model.md §3, "Threads").
//
// Design note. The NLGS sweep is a chain of small 2x2 solves, each reading and writing its two bodies; what
// limits it is the instructions per record, not the memory. So the solve works on records packed `lanes` at
// a time (core/simd.hpp), structure of arrays within a block, each block a set of records that share no body:
// the block's records are solved at once, lane by lane, which is the Gauss-Seidel sweep over them in any order.
//
// Bands. The particles are numbered in spatial order (rows bottom to top), so cutting their numbers into
// `bands` ranges cuts the sample into horizontal bands. Each record belongs to a group by the zones (bands,
// walls) of its two bodies: inside a band; across two neighbouring bands (the even interfaces, then the odd
// ones); a wall with a band; anything else last. The sweep visits the groups in that order, each group's bonds
// then its contacts in their colour order (core/contacts.hpp), packed greedily into blocks. This order depends
// only on the records, never on the team: a run's results are the same for any number of threads.
//
// Schedule. A team member owns a contiguous range of bands and the groups whose lowest band is in it; two
// groups whose zones do not meet share no body and may be swept at once. A member sweeps its groups in order
// and waits only for the groups of other members that meet them: earlier in this pass, or later in the last
// one (a flag per group: passes completed). With two members and four bands that is one wait per sweep, at
// the interface of the two halves, instead of a barrier per colour.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/bonds.hpp"
#include "core/contacts.hpp"
#include "core/local.hpp"
#include "core/simd.hpp"
#include "core/team.hpp"

namespace tribo::core {

using simd::lanes;

// `lanes` contacts (core::Contact's fields, one array each). A padding lane (no record) has the identity
// operator, no impulse and the dummy body (SweepPlan::n_bodies: no velocity, no inverse mass), so that solving it
// changes nothing. write_i, write_j: bit l set where lane l's body is written back, which a padding lane's and an
// immovable body's (a wall driven in every dof) never are: several lanes, and threads, may then read one such body.
struct alignas(64) ContactLanes {
  std::int32_t i[lanes], j[lanes];
  double nx[lanes], ny[lanes], cni[lanes], cti[lanes], cnj[lanes], ctj[lanes];
  double W_nn[lanes], W_nt[lanes], W_tt[lanes], inv_W_nn[lanes];
  double gap_rate[lanes], mu[lanes], shift[lanes];
  double R_n[lanes], R_t[lanes];
  std::uint8_t write_i = 0, write_j = 0;
};

// `lanes` bonds (core::BondContact's fields).
struct alignas(64) BondLanes {
  std::int32_t i[lanes], j[lanes];
  double nx[lanes], ny[lanes], cni[lanes], cti[lanes], cnj[lanes], ctj[lanes];
  double A_nn[lanes], A_nt[lanes], A_tn[lanes], A_tt[lanes];
  double Wp_nn[lanes], Wp_nt[lanes], Wp_tt[lanes], inv_Wp_nn[lanes];
  double Ku_n[lanes], Ku_t[lanes], hK_n[lanes], hK_t[lanes];
  double gap_rate[lanes], mu[lanes];
  double R_n[lanes], R_t[lanes];
  std::uint8_t write_i = 0, write_j = 0;
};

// The records of one zone class, swept as a unit by its owner: its bond blocks, then its contact blocks.
struct SweepGroup {
  Index bond_begin = 0, bond_end = 0;          // blocks of SweepPlan::bond_blocks
  Index contact_begin = 0, contact_end = 0;    // blocks of SweepPlan::contact_blocks
  Index first = 0;                             // its first block in the unknowns' order (SweepPlan::blocks)
  std::uint64_t zones = 0;                     // bit z: a body of zone z (bands, then walls) is in the group
  int owner = 0;                               // the member that sweeps it (for SweepPlan::members)
  std::vector<int> before, after;              // groups of other members it waits for: earlier ones in this
                                               // pass, later ones in the pass before
  Index new_begin = 0, new_end = 0;            // its first bodies: SweepPlan::new_bodies[new_begin, new_end), the
                                               // ranges of bodies no group before it in the sweep touches
};

// Passes each group has completed, one cache line each (copies start at zero: a schedule's flags are its own).
class PassFlags {
 public:
  PassFlags() = default;
  PassFlags(const PassFlags&) {}
  PassFlags& operator=(const PassFlags&) { return *this; }
  void reset(std::size_t n);
  std::atomic<std::uint32_t>& operator[](std::size_t g) { return flags_[g].done; }

 private:
  struct alignas(64) Flag {
    std::atomic<std::uint32_t> done{0};
  };
  std::unique_ptr<Flag[]> flags_;
  std::size_t size_ = 0;
};

// A block in the unknowns' order (the accelerated solve's per-unknown arrays follow it: 2 lanes-vectors per
// block, normal then tangential): bonds (`bond`) or contacts, and its index there.
struct BlockRef {
  std::int32_t index = 0;
  bool bond = false;
};

struct SweepPlan {
  Index min_band_particles = 1024;  // particles per band at least (bands: a power of two, at most 16); tests
                                    // lower it to split a small sample
  int bands = 1;
  Index n_bodies = 0;               // the real bodies; body n_bodies is the padding lanes' (read, never written)
  int members = 1;                  // the team size the schedule is for
  std::vector<BondLanes> bond_blocks;
  std::vector<ContactLanes> contact_blocks;
  std::vector<std::int32_t> bond_record, contact_record;  // per lane: its record (-1: padding)
  std::vector<SweepGroup> group_store;  // the groups in sweep order, empty ones dropped: the first group_count
  std::size_t group_count = 0;         // (the rest kept with their buffers, so that nothing is allocated a step)
  std::vector<BlockRef> blocks;     // every block in the unknowns' order: group by group, bonds then contacts
  // Body ranges [first, second) by the group that touches them first in a sweep (SweepGroup::new_begin): the
  // accelerated solve moves a body's velocity there, by its owner, before the group's records read it. Immovable
  // bodies are in none.
  std::vector<std::pair<Index, Index>> new_bodies;
  PassFlags done;                   // per group: ordered passes completed in this solve
  // scratch
  std::vector<std::int64_t> stamp;  // per body: the block that last took it
  std::int64_t next_stamp = 0;
  std::vector<std::int32_t> zone;   // per body
  std::vector<std::uint8_t> fixed;  // per body: immovable (plan_sweeps)
  std::vector<std::int32_t> bucket, bond_order, contact_order;
  std::vector<Index> bond_first, contact_first, at;
  std::vector<int> group_of;        // zone x zone -> group (for table_bands bands and table_walls walls)
  std::vector<Index> bond_blocks_in;         // per group of the table: its bond blocks (kept with the bonds)
  std::vector<std::uint64_t> bond_zones_in;  // ... and their zones
  std::int64_t bonds_key = -1;
  std::size_t bond_count = 0;
  Index n_particles = 0;
  int table_bands = -1, table_walls = -1, table_groups = 0;

  std::span<SweepGroup> groups() { return {group_store.data(), group_count}; }
  std::span<const SweepGroup> groups() const { return {group_store.data(), group_count}; }
  std::size_t bodies_needed() const { return static_cast<std::size_t>(n_bodies) + 1; }
};

// The step's plan: groups, blocks and which lane holds which record, from the records' bodies only (call after
// the narrow phase and list_bond_records), and the schedule for a team of `members`. The records' data is
// packed by pack_group, in the solve. `immovable` (per body, or empty): 1 for a body no impulse moves (every dof
// driven at its velocity): records may share it in a block.
// With bonds_key >= 0, the bonds' part of the layout is kept from the last plan made with the same key (the
// caller's promise that the bond records are the same ones, in the same order: the step passes its count of
// broken bonds).
void plan_sweeps(std::span<const Contact> contacts, std::span<const BondContact> bonds, Index n_particles,
                 Index n_bodies, int members, SweepPlan& plan, std::int64_t bonds_key = -1,
                 std::span<const std::uint8_t> immovable = {});

// Copies group g's records into its blocks, with the records' impulses (the warm start); repack_bond_operators copies only the bonds' operators (after a damage refresh:
// the impulses in the blocks are the solve's). unpack_group writes the blocks' impulses back to the records.
void pack_group(SweepPlan& plan, const SweepGroup& g, std::span<const Contact> contacts,
                std::span<const BondContact> bonds);
void repack_bond_operators(SweepPlan& plan, const SweepGroup& g, std::span<const BondContact> bonds);
void unpack_group(const SweepPlan& plan, const SweepGroup& g, std::span<Contact> contacts, std::span<BondContact> bonds);

// What a tapped sweep adds up as it goes, for the accelerated solve (core/nlgs.cpp): the Anderson fit's
// products (|f|^2 of the sweep's change f; when it writes a history column, each slot's product with the new
// column and with f) and the Quad sums of the sweep's own changes (r_b a record's impulse before its solve, r_a
// after it: a Gauss-Seidel measure of the residual, which predicts when a check will pass).
inline constexpr int max_tap_depth = 8;
struct SweepSums {
  double ff = 0.0;
  std::array<double, max_tap_depth> gram{}, rhs{};
  QuadSums quad;
};

// What a tapped (accelerated) sweep of blocks reads and writes beside them (core/local.hpp's SweepTap, per
// block): `depth` slots of (dF_n, dF_t, dG_n, dG_t), lanes each, and the last change (f_n, f_t) in single
// precision. Pointers at the first block's. With `sums`, the sweep's sums are added to it.
struct LaneTap {
  double* hist = nullptr;
  const double* gamma = nullptr;  // nullptr: no correction
  float* f_prev = nullptr;
  SweepSums* sums = nullptr;
  int depth = 0;
  int slot = 0;
  bool column = false;
};

// The kernels on consecutive blocks (one compiled body each: see core/nlgs.cpp), relaxed by omega as
// nlgs_sweep: one Gauss-Seidel sweep; tapped; the Quad sums of a check (core/local.hpp's add_quad per lane); and
// the impulses R - R0 applied to the bodies (R0: 2 lanes-vectors per block, nullptr: 0).
void sweep_blocks(std::span<ContactLanes> blocks, SolverBody* bodies, double omega);
void sweep_blocks(std::span<BondLanes> blocks, SolverBody* bodies, double omega);
void sweep_blocks(std::span<ContactLanes> blocks, SolverBody* bodies, double omega, const LaneTap& tap);
void sweep_blocks(std::span<BondLanes> blocks, SolverBody* bodies, double omega, const LaneTap& tap);
void check_blocks(std::span<const ContactLanes> blocks, const SolverBody* bodies, QuadSums& sums);
void check_blocks(std::span<const BondLanes> blocks, const SolverBody* bodies, QuadSums& sums);
void apply_blocks(std::span<const ContactLanes> blocks, SolverBody* bodies, const double* R0);
void apply_blocks(std::span<const BondLanes> blocks, SolverBody* bodies, const double* R0);

// Member `rank` of `size` runs fn(group) for its groups of the plan in order, each once the groups it waits for
// have completed pass `pass` (earlier ones) or pass - 1 (later ones), then marks it done. Every member calls it
// for every ordered pass of a solve, in the same sequence, `pass` counting them from 0 (the flags are reset
// with the plan). With one member, fn(group) for every group.
template <class Fn>
void ordered_pass(SweepPlan& plan, int rank, int size, std::uint32_t pass, Fn&& fn);

// The team size a step's plan uses: the team's when the step has at least `from` records, else 1.
inline int solve_members(const Team* team, std::size_t records, std::size_t from) {
  return team != nullptr && team->size() > 1 && records >= from ? team->size() : 1;
}

// --- ordered_pass ---

void wait_for_pass(std::atomic<std::uint32_t>& flag, std::uint32_t at_least);

template <class Fn>
void ordered_pass(SweepPlan& plan, int rank, int size, std::uint32_t pass, Fn&& fn) {
  if (size == 1) {
    for (const SweepGroup& g : plan.groups()) fn(g);
    return;
  }
  for (std::size_t k = 0; k < plan.group_count; ++k) {
    const SweepGroup& g = plan.group_store[k];
    if (g.owner != rank) continue;
    for (const int y : g.before) wait_for_pass(plan.done[static_cast<std::size_t>(y)], pass + 1);
    if (pass > 0) {
      for (const int y : g.after) wait_for_pass(plan.done[static_cast<std::size_t>(y)], pass);
    }
    fn(g);
    plan.done[k].store(pass + 1, std::memory_order_release);
  }
}

}  // namespace tribo::core
