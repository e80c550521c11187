// The packed solver view: groups by band, blocks of records that share no body, the schedule over a team, and
// the lane kernels (sweep, tapped sweep, check, impulses applied).
#include "core/pack.hpp"

#include <algorithm>
#include <thread>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
// GCC 12 flags the AVX-512 headers' own _mm512_undefined_pd() as maybe uninitialized (GCC bug 105593, fixed in 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

namespace tribo::core {

using simd::vdouble;
using simd::vlong;

void PassFlags::reset(std::size_t n) {
  if (n > size_) {
    flags_ = std::make_unique<Flag[]>(n);
    size_ = n;
  }
  for (std::size_t k = 0; k < n; ++k) flags_[k].done.store(0, std::memory_order_relaxed);
}

void wait_for_pass(std::atomic<std::uint32_t>& flag, std::uint32_t at_least) {
  for (int k = 0; flag.load(std::memory_order_acquire) < at_least; ++k) {
    if (k < 4096) {
#if defined(__x86_64__) || defined(__i386__)
      _mm_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }
}

namespace {

// --- the plan ---

// Bands: a power of two, at most 16, each of at least min_band_particles particles.
int band_count(Index n_particles, Index min_band_particles) {
  int d = 1;
  while (d < 16 && static_cast<Index>(2 * d) * std::max<Index>(1, min_band_particles) <= n_particles) d *= 2;
  return d;
}

// The groups in sweep order, as a table from the two zones of a record (bands 0..D-1, walls D..Z-1), into
// plan.group_of (made again only when the bands or the walls change). Returns the number of groups.
int group_table(SweepPlan& plan, int D, int walls) {
  const int Z = D + walls;
  if (plan.table_bands == D && plan.table_walls == walls) return plan.table_groups;
  plan.group_of.assign(static_cast<std::size_t>(Z * Z), -1);
  int count = 0;
  auto set = [&](int a, int b) {
    plan.group_of[static_cast<std::size_t>(a * Z + b)] = count;
    plan.group_of[static_cast<std::size_t>(b * Z + a)] = count;
    ++count;
  };
  for (int d = 0; d < D; ++d) set(d, d);                     // inside a band
  for (int d = 0; d + 1 < D; d += 2) set(d, d + 1);          // the even interfaces
  for (int d = 1; d + 1 < D; d += 2) set(d, d + 1);          // the odd ones
  for (int w = 0; w < walls; ++w) {
    for (int d = 0; d < D; ++d) set(d, D + w);               // a wall with a band
  }
  const int rest = count++;                                  // anything else (two walls; bands apart)
  for (int& g : plan.group_of) {
    if (g < 0) g = rest;
  }
  plan.table_bands = D;
  plan.table_walls = walls;
  plan.table_groups = count;
  return count;
}

// The owner of a group: the member whose bands hold its lowest band (the rest: member 0).
int owner_of(std::uint64_t zones, int D, int members) {
  for (int d = 0; d < D; ++d) {
    if (zones & (std::uint64_t{1} << d)) return static_cast<int>(static_cast<long>(d) * members / D);
  }
  return 0;
}

// Packs the records `order[begin, end)` (record indices, in order) into blocks: a record joins the open block
// unless it shares a body with one of its records or the block is full. Returns the blocks' lane records.
template <class C>
Index pack_layout(std::span<const C> records, const std::int32_t* order, std::size_t n, SweepPlan& plan,
                  std::vector<std::int32_t>& lane_record, std::int64_t& block_id) {
  Index blocks = 0;
  int fill = lanes;
  std::size_t base = lane_record.size();
  for (std::size_t k = 0; k < n; ++k) {
    const C& c = records[static_cast<std::size_t>(order[k])];
    // (an immovable body is read, never written: records share it freely)
    const bool fi = plan.fixed[static_cast<std::size_t>(c.i)] != 0, fj = plan.fixed[static_cast<std::size_t>(c.j)] != 0;
    std::int64_t& si = plan.stamp[static_cast<std::size_t>(c.i)];
    std::int64_t& sj = plan.stamp[static_cast<std::size_t>(c.j)];
    if (fill == lanes || (!fi && si == block_id) || (!fj && sj == block_id)) {
      ++block_id;
      ++blocks;
      base = lane_record.size();
      lane_record.resize(base + lanes, -1);
      fill = 0;
    }
    lane_record[base + static_cast<std::size_t>(fill++)] = order[k];
    if (!fi) si = block_id;
    if (!fj) sj = block_id;
  }
  return blocks;
}

}  // namespace

void plan_sweeps(std::span<const Contact> contacts, std::span<const BondContact> bonds, Index n_particles,
                 Index n_bodies, int members, SweepPlan& plan, std::int64_t bonds_key,
                 std::span<const std::uint8_t> immovable) {
  const int D = band_count(n_particles, plan.min_band_particles);
  const int walls = static_cast<int>(std::min<Index>(n_bodies - n_particles, 64 - D));
  // The bonds' layout is kept while their records are the same (the caller's key) on the same bodies and bands.
  const bool same_bonds = bonds_key >= 0 && bonds_key == plan.bonds_key && bonds.size() == plan.bond_count &&
                          D == plan.bands && n_bodies == plan.n_bodies && n_particles == plan.n_particles;
  plan.bonds_key = bonds_key;
  plan.bond_count = bonds.size();
  plan.n_particles = n_particles;
  plan.bands = D;
  plan.n_bodies = n_bodies;
  plan.members = members;
  // Zones of the bodies: bands of the particle numbers, then one per wall.
  plan.fixed.assign(static_cast<std::size_t>(n_bodies), 0);
  for (std::size_t b = 0; b < immovable.size() && b < plan.fixed.size(); ++b) plan.fixed[b] = immovable[b];
  plan.zone.resize(static_cast<std::size_t>(n_bodies));
  for (Index b = 0; b < n_bodies; ++b) {
    plan.zone[static_cast<std::size_t>(b)] =
        b < n_particles ? static_cast<std::int32_t>(static_cast<long long>(b) * D / n_particles)
                        : static_cast<std::int32_t>(D + std::min<Index>(b - n_particles, walls - 1));
  }
  const int group_count = group_table(plan, D, walls);
  const int Z = D + walls;
  if (plan.stamp.size() < static_cast<std::size_t>(n_bodies)) {
    plan.stamp.assign(static_cast<std::size_t>(n_bodies), -1);
    plan.next_stamp = 0;
  }
  std::int64_t& block_id = plan.next_stamp;

  // Each kind's records bucketed by group, in record order (a counting sort; the plan's buffers keep their
  // capacity, so nothing is allocated once they have grown).
  const std::size_t G = static_cast<std::size_t>(group_count);
  auto bucket = [&](auto records, std::vector<Index>& first, std::vector<std::int32_t>& order) {
    const std::size_t n = records.size();
    first.assign(G + 1, 0);
    plan.bucket.resize(n);
    for (std::size_t q = 0; q < n; ++q) {
      const int g = plan.group_of[static_cast<std::size_t>(plan.zone[static_cast<std::size_t>(records[q].i)] * Z +
                                                           plan.zone[static_cast<std::size_t>(records[q].j)])];
      plan.bucket[q] = g;
      ++first[static_cast<std::size_t>(g) + 1];
    }
    for (std::size_t g = 0; g < G; ++g) first[g + 1] += first[g];
    plan.at.assign(first.begin(), first.end() - 1);
    order.resize(n);
    for (std::size_t q = 0; q < n; ++q) order[static_cast<std::size_t>(plan.at[static_cast<std::size_t>(plan.bucket[q])]++)] = static_cast<std::int32_t>(q);
  };
  if (!same_bonds) bucket(bonds, plan.bond_first, plan.bond_order);
  bucket(contacts, plan.contact_first, plan.contact_order);

  // The blocks, group by group (the groups' vectors reused; the bonds' from the last plan when they are the same).
  plan.blocks.clear();
  if (!same_bonds) {
    plan.bond_record.clear();
    plan.bond_blocks_in.assign(G, 0);
    plan.bond_zones_in.assign(G, 0);
  }
  plan.contact_record.clear();
  Index nb_blocks = 0, nc_blocks = 0;
  std::size_t used = 0;
  for (std::size_t g = 0; g < G; ++g) {
    if (plan.group_store.size() <= used) plan.group_store.emplace_back();
    SweepGroup& group = plan.group_store[used];
    group.first = static_cast<Index>(plan.blocks.size());
    group.zones = 0;
    group.bond_begin = nb_blocks;
    if (!same_bonds) {
      const std::size_t b0 = static_cast<std::size_t>(plan.bond_first[g]), b1 = static_cast<std::size_t>(plan.bond_first[g + 1]);
      plan.bond_blocks_in[g] = pack_layout(bonds, plan.bond_order.data() + b0, b1 - b0, plan, plan.bond_record, block_id);
      for (std::size_t k = b0; k < b1; ++k) {
        const BondContact& c = bonds[static_cast<std::size_t>(plan.bond_order[k])];
        plan.bond_zones_in[g] |= std::uint64_t{1} << plan.zone[static_cast<std::size_t>(c.i)];
        plan.bond_zones_in[g] |= std::uint64_t{1} << plan.zone[static_cast<std::size_t>(c.j)];
      }
    }
    nb_blocks += plan.bond_blocks_in[g];
    group.bond_end = nb_blocks;
    group.zones = plan.bond_zones_in[g];
    group.contact_begin = nc_blocks;
    const std::size_t c0 = static_cast<std::size_t>(plan.contact_first[g]);
    const std::size_t c1 = static_cast<std::size_t>(plan.contact_first[g + 1]);
    nc_blocks += pack_layout(contacts, plan.contact_order.data() + c0, c1 - c0, plan, plan.contact_record, block_id);
    group.contact_end = nc_blocks;
    if (group.bond_end == group.bond_begin && group.contact_end == group.contact_begin) continue;
    for (std::size_t k = c0; k < c1; ++k) {
      const Contact& c = contacts[static_cast<std::size_t>(plan.contact_order[k])];
      group.zones |= std::uint64_t{1} << plan.zone[static_cast<std::size_t>(c.i)];
      group.zones |= std::uint64_t{1} << plan.zone[static_cast<std::size_t>(c.j)];
    }
    for (Index b = group.bond_begin; b < group.bond_end; ++b) plan.blocks.push_back({static_cast<std::int32_t>(b), true});
    for (Index b = group.contact_begin; b < group.contact_end; ++b) plan.blocks.push_back({static_cast<std::int32_t>(b), false});
    ++used;
  }
  plan.group_count = used;
  plan.bond_blocks.resize(static_cast<std::size_t>(nb_blocks));
  plan.contact_blocks.resize(static_cast<std::size_t>(nc_blocks));

  // Each zone's bodies by the first group that touches the zone (bands: their particle ranges; walls: theirs).
  plan.new_bodies.clear();
  {
    std::uint64_t seen = 0;
    for (std::size_t k = 0; k < plan.group_count; ++k) {
      SweepGroup& g = plan.group_store[k];
      g.new_begin = static_cast<Index>(plan.new_bodies.size());
      const std::uint64_t fresh = g.zones & ~seen;
      seen |= g.zones;
      for (int d = 0; d < D; ++d) {
        if (fresh & (std::uint64_t{1} << d)) {
          // (the particles b whose zone, b D / n_particles rounded down, is d)
          const long long np = n_particles;
          plan.new_bodies.push_back({static_cast<Index>((d * np + D - 1) / D), static_cast<Index>(((d + 1) * np + D - 1) / D)});
        }
      }
      for (Index b = n_particles; b < n_bodies; ++b) {
        if ((fresh & (std::uint64_t{1} << plan.zone[static_cast<std::size_t>(b)])) && !plan.fixed[static_cast<std::size_t>(b)]) {
          plan.new_bodies.push_back({b, b + 1});
        }
      }
      g.new_end = static_cast<Index>(plan.new_bodies.size());
    }
  }

  // The schedule: owners, and whom each group waits for.
  const std::size_t used_groups = plan.group_count;
  for (SweepGroup& g : plan.groups()) {
    g.owner = members > 1 ? owner_of(g.zones, D, members) : 0;
    g.before.clear();
    g.after.clear();
  }
  if (members > 1) {
    for (std::size_t x = 0; x < used_groups; ++x) {
      SweepGroup& gx = plan.group_store[x];
      for (std::size_t y = 0; y < used_groups; ++y) {
        const SweepGroup& gy = plan.group_store[y];
        if (y == x || gy.owner == gx.owner || (gy.zones & gx.zones) == 0) continue;
        (y < x ? gx.before : gx.after).push_back(static_cast<int>(y));
      }
    }
  }
  plan.done.reset(used_groups);
}

// --- packing ---

namespace {

template <class L>
void pad_lane(L& b, int l, std::int32_t dummy) {
  b.i[l] = b.j[l] = dummy;
  b.nx[l] = 1.0;
  b.ny[l] = 0.0;
  b.cni[l] = b.cti[l] = b.cnj[l] = b.ctj[l] = 0.0;
  b.R_n[l] = b.R_t[l] = 0.0;
  b.gap_rate[l] = b.mu[l] = 0.0;
}

void set_bond_operator_lane(BondLanes& b, int l, const BondContact& c) {
  b.A_nn[l] = c.A_nn;
  b.A_nt[l] = c.A_nt;
  b.A_tn[l] = c.A_tn;
  b.A_tt[l] = c.A_tt;
  b.Wp_nn[l] = c.Wp_nn;
  b.Wp_nt[l] = c.Wp_nt;
  b.Wp_tt[l] = c.Wp_tt;
  b.inv_Wp_nn[l] = c.inv_Wp_nn;
  b.Ku_n[l] = c.Ku_n;
  b.Ku_t[l] = c.Ku_t;
  b.hK_n[l] = c.hK_n;
  b.hK_t[l] = c.hK_t;
  b.gap_rate[l] = c.gap_rate;
  b.mu[l] = c.mu;
}

}  // namespace

void pack_group(SweepPlan& plan, const SweepGroup& g, std::span<const Contact> contacts,
                std::span<const BondContact> bonds) {
  const std::int32_t dummy = static_cast<std::int32_t>(plan.n_bodies);
  auto masks = [&](auto& b) {
    b.write_i = b.write_j = 0;
    for (int l = 0; l < lanes; ++l) {
      if (b.i[l] != dummy && !plan.fixed[static_cast<std::size_t>(b.i[l])]) b.write_i |= static_cast<std::uint8_t>(1u << l);
      if (b.j[l] != dummy && !plan.fixed[static_cast<std::size_t>(b.j[l])]) b.write_j |= static_cast<std::uint8_t>(1u << l);
    }
  };
  for (Index k = g.bond_begin; k < g.bond_end; ++k) {
    BondLanes& b = plan.bond_blocks[static_cast<std::size_t>(k)];
    const std::int32_t* rec = plan.bond_record.data() + static_cast<std::size_t>(k) * lanes;
    for (int l = 0; l < lanes; ++l) {
      if (rec[l] < 0) {
        pad_lane(b, l, dummy);
        b.A_nn[l] = b.A_tt[l] = 1.0;
        b.A_nt[l] = b.A_tn[l] = 0.0;
        b.Wp_nn[l] = b.Wp_tt[l] = b.inv_Wp_nn[l] = 1.0;
        b.Wp_nt[l] = 0.0;
        b.Ku_n[l] = b.Ku_t[l] = b.hK_n[l] = b.hK_t[l] = 0.0;
        continue;
      }
      const BondContact& c = bonds[static_cast<std::size_t>(rec[l])];
      b.i[l] = static_cast<std::int32_t>(c.i);
      b.j[l] = static_cast<std::int32_t>(c.j);
      b.nx[l] = c.nx;
      b.ny[l] = c.ny;
      b.cni[l] = c.cni;
      b.cti[l] = c.cti;
      b.cnj[l] = c.cnj;
      b.ctj[l] = c.ctj;
      set_bond_operator_lane(b, l, c);
      b.R_n[l] = c.R_n;
      b.R_t[l] = c.R_t;
    }
    masks(b);
  }
  for (Index k = g.contact_begin; k < g.contact_end; ++k) {
    ContactLanes& b = plan.contact_blocks[static_cast<std::size_t>(k)];
    const std::int32_t* rec = plan.contact_record.data() + static_cast<std::size_t>(k) * lanes;
    for (int l = 0; l < lanes; ++l) {
      if (rec[l] < 0) {
        pad_lane(b, l, dummy);
        b.W_nn[l] = b.W_tt[l] = b.inv_W_nn[l] = 1.0;
        b.W_nt[l] = 0.0;
        b.shift[l] = 0.0;
        continue;
      }
      const Contact& c = contacts[static_cast<std::size_t>(rec[l])];
      b.i[l] = static_cast<std::int32_t>(c.i);
      b.j[l] = static_cast<std::int32_t>(c.j);
      b.nx[l] = c.nx;
      b.ny[l] = c.ny;
      b.cni[l] = c.cni;
      b.cti[l] = c.cti;
      b.cnj[l] = c.cnj;
      b.ctj[l] = c.ctj;
      b.W_nn[l] = c.W_nn;
      b.W_nt[l] = c.W_nt;
      b.W_tt[l] = c.W_tt;
      b.inv_W_nn[l] = c.inv_W_nn;
      b.gap_rate[l] = c.gap_rate;
      b.mu[l] = c.mu;
      b.shift[l] = c.shift;
      b.R_n[l] = c.R_n;
      b.R_t[l] = c.R_t;
    }
    masks(b);
  }
}

void repack_bond_operators(SweepPlan& plan, const SweepGroup& g, std::span<const BondContact> bonds) {
  for (Index k = g.bond_begin; k < g.bond_end; ++k) {
    BondLanes& b = plan.bond_blocks[static_cast<std::size_t>(k)];
    const std::int32_t* rec = plan.bond_record.data() + static_cast<std::size_t>(k) * lanes;
    for (int l = 0; l < lanes; ++l) {
      if (rec[l] >= 0) set_bond_operator_lane(b, l, bonds[static_cast<std::size_t>(rec[l])]);
    }
  }
}

void unpack_group(const SweepPlan& plan, const SweepGroup& g, std::span<Contact> contacts, std::span<BondContact> bonds) {
  for (Index k = g.bond_begin; k < g.bond_end; ++k) {
    const BondLanes& b = plan.bond_blocks[static_cast<std::size_t>(k)];
    const std::int32_t* rec = plan.bond_record.data() + static_cast<std::size_t>(k) * lanes;
    for (int l = 0; l < lanes; ++l) {
      if (rec[l] < 0) continue;
      bonds[static_cast<std::size_t>(rec[l])].R_n = b.R_n[l];
      bonds[static_cast<std::size_t>(rec[l])].R_t = b.R_t[l];
    }
  }
  for (Index k = g.contact_begin; k < g.contact_end; ++k) {
    const ContactLanes& b = plan.contact_blocks[static_cast<std::size_t>(k)];
    const std::int32_t* rec = plan.contact_record.data() + static_cast<std::size_t>(k) * lanes;
    for (int l = 0; l < lanes; ++l) {
      if (rec[l] < 0) continue;
      contacts[static_cast<std::size_t>(rec[l])].R_n = b.R_n[l];
      contacts[static_cast<std::size_t>(rec[l])].R_t = b.R_t[l];
    }
  }
}

// --- the lane kernels ---

namespace {

// The two bodies of each lane.
struct Side {
  vdouble vx, vy, om, imx, imy, iI;
};
#if defined(__AVX512F__)
// With AVX-512: each lane's body is one cache line (core/local.hpp's SolverBody), loaded whole; the eight rows
// transposed into the six columns (unpack pairs, then swap 128-bit lanes twice: 22 shuffles), and back: the
// velocity columns transposed into rows (12 shuffles) and stored with a mask (vx, vy, omega only).
static_assert(sizeof(SolverBody) == 64 && lanes == 8);
[[gnu::always_inline]] inline Side gather(const SolverBody* body, const std::int32_t* idx) {
  __m512d r[8];
  for (int l = 0; l < 8; ++l) r[l] = _mm512_loadu_pd(&body[idx[l]].vx);
  const __m512d t0 = _mm512_unpacklo_pd(r[0], r[1]), t1 = _mm512_unpackhi_pd(r[0], r[1]);
  const __m512d t2 = _mm512_unpacklo_pd(r[2], r[3]), t3 = _mm512_unpackhi_pd(r[2], r[3]);
  const __m512d t4 = _mm512_unpacklo_pd(r[4], r[5]), t5 = _mm512_unpackhi_pd(r[4], r[5]);
  const __m512d t6 = _mm512_unpacklo_pd(r[6], r[7]), t7 = _mm512_unpackhi_pd(r[6], r[7]);
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t0, t2, 0xDD);
  const __m512d u2 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
  const __m512d u4 = _mm512_shuffle_f64x2(t4, t6, 0x88), u5 = _mm512_shuffle_f64x2(t4, t6, 0xDD);
  const __m512d u6 = _mm512_shuffle_f64x2(t5, t7, 0x88), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
  return {vdouble(_mm512_shuffle_f64x2(u0, u4, 0x88)), vdouble(_mm512_shuffle_f64x2(u2, u6, 0x88)),
          vdouble(_mm512_shuffle_f64x2(u1, u5, 0x88)), vdouble(_mm512_shuffle_f64x2(u3, u7, 0x88)),
          vdouble(_mm512_shuffle_f64x2(u0, u4, 0xDD)), vdouble(_mm512_shuffle_f64x2(u2, u6, 0xDD))};
}
[[gnu::always_inline]] inline void scatter(SolverBody* body, const std::int32_t* idx, std::uint8_t write, const Side& s) {
  const __m512d c0 = __m512d(s.vx), c1 = __m512d(s.vy), c2 = __m512d(s.om);
  const __m512d t0 = _mm512_unpacklo_pd(c0, c1), t1 = _mm512_unpackhi_pd(c0, c1);
  const __m512d t2 = _mm512_unpacklo_pd(c2, c2), t3 = _mm512_unpackhi_pd(c2, c2);
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t0, t2, 0xDD);
  const __m512d u2 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
  // (row l's first three elements: vx, vy, omega of lane l)
  _mm512_mask_storeu_pd(&body[idx[0]].vx, write & 1 ? 0x07 : 0, _mm512_shuffle_f64x2(u0, u0, 0x88));
  _mm512_mask_storeu_pd(&body[idx[1]].vx, write & 2 ? 0x07 : 0, _mm512_shuffle_f64x2(u2, u2, 0x88));
  _mm512_mask_storeu_pd(&body[idx[2]].vx, write & 4 ? 0x07 : 0, _mm512_shuffle_f64x2(u1, u1, 0x88));
  _mm512_mask_storeu_pd(&body[idx[3]].vx, write & 8 ? 0x07 : 0, _mm512_shuffle_f64x2(u3, u3, 0x88));
  _mm512_mask_storeu_pd(&body[idx[4]].vx, write & 16 ? 0x07 : 0, _mm512_shuffle_f64x2(u0, u0, 0xDD));
  _mm512_mask_storeu_pd(&body[idx[5]].vx, write & 32 ? 0x07 : 0, _mm512_shuffle_f64x2(u2, u2, 0xDD));
  _mm512_mask_storeu_pd(&body[idx[6]].vx, write & 64 ? 0x07 : 0, _mm512_shuffle_f64x2(u1, u1, 0xDD));
  _mm512_mask_storeu_pd(&body[idx[7]].vx, write & 128 ? 0x07 : 0, _mm512_shuffle_f64x2(u3, u3, 0xDD));
}
#else
template <std::size_t... L>
inline Side gather(const SolverBody* body, const std::int32_t* idx, std::index_sequence<L...>) {
  return {vdouble{body[idx[L]].vx...},    vdouble{body[idx[L]].vy...},     vdouble{body[idx[L]].omega...},
          vdouble{body[idx[L]].inv_mx...}, vdouble{body[idx[L]].inv_my...}, vdouble{body[idx[L]].inv_I...}};
}
[[gnu::always_inline]] inline Side gather(const SolverBody* body, const std::int32_t* idx) {
  return gather(body, idx, std::make_index_sequence<lanes>{});
}
[[gnu::always_inline]] inline void scatter(SolverBody* body, const std::int32_t* idx, std::uint8_t write, const Side& s) {
  for (int l = 0; l < lanes; ++l) {
    if (!(write & (1u << l))) continue;
    SolverBody& b = body[idx[l]];
    b.vx = s.vx[l];
    b.vy = s.vy[l];
    b.omega = s.om[l];
  }
}
#endif

// The lane geometry every record has.
struct Frame {
  vdouble nx, ny, cni, cti, cnj, ctj;
};
template <class L>
inline Frame frame(const L& b) {
  return {simd::load(b.nx), simd::load(b.ny), simd::load(b.cni), simd::load(b.cti), simd::load(b.cnj),
          simd::load(b.ctj)};
}

// Relative velocity (U_n, U_t), core/local.hpp's relative_velocity per lane.
inline void relative(const Frame& f, const Side& i, const Side& j, vdouble& Un, vdouble& Ut) {
  const vdouble dvx = j.vx - i.vx, dvy = j.vy - i.vy;
  Un = f.nx * dvx + f.ny * dvy + f.cnj * j.om - f.cni * i.om;
  Ut = -f.ny * dvx + f.nx * dvy + f.ctj * j.om - f.cti * i.om;
}

// The impulse increment applied to both bodies (core/local.hpp's apply_impulse per lane).
inline void apply(const Frame& f, vdouble dRn, vdouble dRt, Side& i, Side& j) {
  const vdouble px = dRn * f.nx - dRt * f.ny, py = dRn * f.ny + dRt * f.nx;
  i.vx -= i.imx * px;
  i.vy -= i.imy * py;
  i.om -= i.iI * (f.cni * dRn + f.cti * dRt);
  j.vx += j.imx * px;
  j.vy += j.imy * py;
  j.om += j.iI * (f.cnj * dRn + f.ctj * dRt);
}

// core/local.hpp's signorini_coulomb per lane (frictionless lanes branch-free; the frictional case when a lane
// has friction).
inline void signorini_coulomb(vdouble b_n, vdouble b_t, vdouble W_nn, vdouble W_nt, vdouble W_tt, vdouble inv_W_nn,
                              vdouble mu, vdouble& r_n, vdouble& r_t) {
  const vdouble zero = simd::splat(0.0);
  r_n = simd::max(zero, -b_n * inv_W_nn);
  r_t = zero;
  const vlong friction = mu != 0.0;
  if (!simd::any(friction)) return;
  const vdouble det = W_nn * W_tt - W_nt * W_nt;
  const vdouble rho_n = (-W_tt * b_n + W_nt * b_t) / det;
  const vdouble rho_t = (W_nt * b_n - W_nn * b_t) / det;
  const vlong stick = (rho_n > 0.0) & (simd::abs(rho_t) <= mu * rho_n);
  const vdouble sigma = simd::select(rho_t >= 0.0, simd::splat(1.0), simd::splat(-1.0));
  const vdouble sn = simd::max(zero, -b_n / (W_nn + sigma * mu * W_nt));
  const vdouble fn = simd::select(b_n >= 0.0, zero, simd::select(stick, rho_n, sn));
  const vdouble ft = simd::select(b_n >= 0.0, zero, simd::select(stick, rho_t, sigma * mu * sn));
  r_n = simd::select(friction, fn, r_n);
  r_t = simd::select(friction, ft, r_t);
}

// The local solution of a contact lane (core/nlgs.cpp's solve_local): with the cohesive shift.
inline void solve_contact(const ContactLanes& b, vdouble Un, vdouble Ut, vdouble R_n, vdouble R_t, vdouble& out_n,
                          vdouble& out_t) {
  const vdouble W_nn = simd::load(b.W_nn), W_nt = simd::load(b.W_nt), W_tt = simd::load(b.W_tt);
  const vdouble shift = simd::load(b.shift);
  const vdouble rho_n_old = R_n + shift;
  const vdouble b_n = Un - (W_nn * rho_n_old + W_nt * R_t) + simd::load(b.gap_rate);
  const vdouble b_t = Ut - (W_nt * rho_n_old + W_tt * R_t);
  vdouble rn, rt;
  signorini_coulomb(b_n, b_t, W_nn, W_nt, W_tt, simd::load(b.inv_W_nn), simd::load(b.mu), rn, rt);
  out_n = rn - shift;
  out_t = rt;
}

// ... relaxed by omega and projected back onto the (shifted) cone.
inline void relax_contact(const ContactLanes& b, double omega, vdouble R_n, vdouble R_t, vdouble& r_n, vdouble& r_t) {
  if (omega == 1.0) return;
  const vdouble shift = simd::load(b.shift);
  const vdouble rho_n = simd::max(simd::splat(0.0), R_n + omega * (r_n - R_n) + shift);
  const vdouble lim = simd::load(b.mu) * rho_n;
  r_t = simd::min(simd::max(R_t + omega * (r_t - R_t), -lim), lim);
  r_n = rho_n - shift;
}

// The local solution of a bond lane (core/bonds.cpp's solve_bond).
inline void solve_bond(const BondLanes& b, vdouble Un, vdouble Ut, vdouble R_n, vdouble R_t, vdouble& out_n,
                       vdouble& out_t) {
  const vdouble Wp_nn = simd::load(b.Wp_nn), Wp_nt = simd::load(b.Wp_nt), Wp_tt = simd::load(b.Wp_tt);
  const vdouble Ku_n = simd::load(b.Ku_n), Ku_t = simd::load(b.Ku_t);
  const vdouble q_n = Ku_n - R_n, q_t = Ku_t - R_t;
  const vdouble bp_n = simd::load(b.A_nn) * Un + simd::load(b.A_nt) * Ut + (Wp_nn * q_n + Wp_nt * q_t);
  const vdouble bp_t = simd::load(b.A_tn) * Un + simd::load(b.A_tt) * Ut + (Wp_nt * q_n + Wp_tt * q_t);
  vdouble ru_n, ru_t;
  signorini_coulomb(bp_n + simd::load(b.gap_rate), bp_t, Wp_nn, Wp_nt, Wp_tt, simd::load(b.inv_Wp_nn),
                    simd::load(b.mu), ru_n, ru_t);
  const vdouble U1n = bp_n + Wp_nn * ru_n + Wp_nt * ru_t;
  const vdouble U1t = bp_t + Wp_nt * ru_n + Wp_tt * ru_t;
  out_n = Ku_n + simd::load(b.hK_n) * U1n + ru_n;
  out_t = Ku_t + simd::load(b.hK_t) * U1t + ru_t;
}

// ... relaxed as a whole, unprojected (core/bonds.cpp: the spring part has no constraint).
inline void relax_bond(const BondLanes&, double omega, vdouble R_n, vdouble R_t, vdouble& r_n, vdouble& r_t) {
  if (omega == 1.0) return;
  r_n = R_n + omega * (r_n - R_n);
  r_t = R_t + omega * (r_t - R_t);
}

inline void solve_lanes(const ContactLanes& b, double omega, vdouble Un, vdouble Ut, vdouble R_n, vdouble R_t,
                        vdouble& r_n, vdouble& r_t) {
  solve_contact(b, Un, Ut, R_n, R_t, r_n, r_t);
  relax_contact(b, omega, R_n, R_t, r_n, r_t);
}
inline void solve_lanes(const BondLanes& b, double omega, vdouble Un, vdouble Ut, vdouble R_n, vdouble R_t,
                        vdouble& r_n, vdouble& r_t) {
  solve_bond(b, Un, Ut, R_n, R_t, r_n, r_t);
  relax_bond(b, omega, R_n, R_t, r_n, r_t);
}

// Quad sums of blocks (core/local.hpp's add_quad per lane), W the local operator.
struct LaneQuad {
  vdouble WR2{}, RWR{}, dv2{}, dv2r2{}, rdv{};
  int n = 0;
  [[gnu::always_inline]] void add(vdouble W_nn, vdouble W_nt, vdouble W_tt, vdouble rb_n, vdouble rb_t, vdouble ra_n,
                                  vdouble ra_t) {
    const vlong active = (ra_n != 0.0) | (ra_t != 0.0) | (rb_n != 0.0) | (rb_t != 0.0);
    for (int l = 0; l < lanes; ++l) n += active[l] != 0 ? 1 : 0;
    const vdouble Wrb_n = W_nn * rb_n + W_nt * rb_t, Wrb_t = W_nt * rb_n + W_tt * rb_t;
    const vdouble Wra_n = W_nn * ra_n + W_nt * ra_t, Wra_t = W_nt * ra_n + W_tt * ra_t;
    WR2 += 0.5 * (Wrb_n * Wrb_n + Wrb_t * Wrb_t + Wra_n * Wra_n + Wra_t * Wra_t);
    RWR += 0.5 * (rb_n * Wrb_n + rb_t * Wrb_t + ra_n * Wra_n + ra_t * Wra_t);
    const vdouble dv_n = Wrb_n - Wra_n, dv_t = Wrb_t - Wra_t;
    const vdouble r_n = 0.5 * (ra_n + rb_n), r_t = 0.5 * (ra_t + rb_t);
    const vdouble d2 = dv_n * dv_n + dv_t * dv_t;
    dv2 += d2;
    dv2r2 += d2 * (r_n * r_n + r_t * r_t);
    rdv += r_n * dv_n + r_t * dv_t;
  }
  void into(QuadSums& q) const {
    q.WR2 += simd::sum(WR2);
    q.RWR += simd::sum(RWR);
    q.dv2 += simd::sum(dv2);
    q.dv2r2 += simd::sum(dv2r2);
    q.rdv += simd::sum(rdv);
    q.n += n;
  }
};

// The local operator the Quad sums weigh a record's impulses with: W (contacts), the condensed W' (bonds).
inline void quad_operator(const ContactLanes& b, vdouble& nn, vdouble& nt, vdouble& tt) {
  nn = simd::load(b.W_nn);
  nt = simd::load(b.W_nt);
  tt = simd::load(b.W_tt);
}
inline void quad_operator(const BondLanes& b, vdouble& nn, vdouble& nt, vdouble& tt) {
  nn = simd::load(b.Wp_nn);
  nt = simd::load(b.Wp_nt);
  tt = simd::load(b.Wp_tt);
}

// One sweep over blocks; with a tap (Anderson) each lane's pending correction before its solve and the new
// history column after it (core/local.hpp's tapped_sweep).
// D: the history's depth (tap->depth; 0: no tap).
template <int D, class L>
inline void sweep_lanes(std::span<L> blocks, SolverBody* bodies, double omega, const LaneTap* tap) {
  using vfloat = float __attribute__((vector_size(4 * lanes)));
  constexpr int depth = D;
  constexpr std::size_t per_hist = static_cast<std::size_t>(D) * 4 * lanes;
  const bool correct = D > 0 && tap->gamma != nullptr;
  double gamma[D > 0 ? D : 1] = {};
  if constexpr (D > 0) {
    for (int s = 0; s < D; ++s) gamma[s] = correct ? tap->gamma[s] : 0.0;
  }
  // The sums (SweepSums), lane by lane.
  const bool sums = tap != nullptr && tap->sums != nullptr;
  vdouble ff = simd::splat(0.0), gram[D > 0 ? D : 1], rhs[D > 0 ? D : 1];
  for (int s = 0; s < (D > 0 ? D : 1); ++s) gram[s] = rhs[s] = simd::splat(0.0);
  LaneQuad quad;
  for (std::size_t q = 0; q < blocks.size(); ++q) {
    L& b = blocks[q];
    vdouble R_n = simd::load(b.R_n), R_t = simd::load(b.R_t);
    vdouble c_n = simd::splat(0.0), c_t = simd::splat(0.0);
    double* h = tap != nullptr ? tap->hist + q * per_hist : nullptr;
    if constexpr (D > 0) {
      if (correct) {
        for (int s = 0; s < D; ++s) {
          c_n += gamma[s] * simd::load(h + (4 * s + 2) * lanes);
          c_t += gamma[s] * simd::load(h + (4 * s + 3) * lanes);
        }
        R_n -= c_n;
        R_t -= c_t;
      }
    }
    const Frame f = frame(b);
    Side bi = gather(bodies, b.i), bj = gather(bodies, b.j);
    vdouble Un, Ut, r_n, r_t;
    relative(f, bi, bj, Un, Ut);
    solve_lanes(b, omega, Un, Ut, R_n, R_t, r_n, r_t);
    const vdouble dn = r_n - R_n, dt = r_t - R_t;
    apply(f, dn, dt, bi, bj);
    scatter(bodies, b.i, b.write_i, bi);
    scatter(bodies, b.j, b.write_j, bj);
    simd::store(b.R_n, r_n);
    simd::store(b.R_t, r_t);
    if constexpr (D > 0) {
      float* fp = tap->f_prev + q * 2 * lanes;
      // (the change as the history keeps it, in single precision: the fit's f, consistent with its dF columns)
      const vfloat nf = __builtin_convertvector(dn, vfloat), tf = __builtin_convertvector(dt, vfloat);
      const vdouble fn = __builtin_convertvector(nf, vdouble), ft = __builtin_convertvector(tf, vdouble);
      if (tap->column) {
        vfloat fpn, fpt;
        __builtin_memcpy(&fpn, fp, sizeof fpn);
        __builtin_memcpy(&fpt, fp + lanes, sizeof fpt);
        double* col = h + static_cast<std::size_t>(4 * tap->slot) * lanes;
        const vdouble dFn = dn - __builtin_convertvector(fpn, vdouble), dFt = dt - __builtin_convertvector(fpt, vdouble);
        simd::store(col, dFn);
        simd::store(col + lanes, dFt);
        simd::store(col + 2 * lanes, dn - c_n);
        simd::store(col + 3 * lanes, dt - c_t);
        if (sums) {
          for (int s = 0; s < depth; ++s) {
            const vdouble an = simd::load(h + static_cast<std::size_t>(4 * s) * lanes);
            const vdouble at = simd::load(h + static_cast<std::size_t>(4 * s + 1) * lanes);
            gram[s] += an * dFn + at * dFt;
            rhs[s] += an * fn + at * ft;
          }
        }
      }
      __builtin_memcpy(fp, &nf, sizeof nf);
      __builtin_memcpy(fp + lanes, &tf, sizeof tf);
      if (sums) {
        ff += fn * fn + ft * ft;
        vdouble Wnn, Wnt, Wtt;
        quad_operator(b, Wnn, Wnt, Wtt);
        quad.add(Wnn, Wnt, Wtt, R_n, R_t, r_n, r_t);
      }
    }
  }
  if (D > 0 && sums) {
    SweepSums& out = *tap->sums;
    out.ff += simd::sum(ff);
    for (int s = 0; s < depth; ++s) {
      out.gram[static_cast<std::size_t>(s)] += simd::sum(gram[s]);
      out.rhs[static_cast<std::size_t>(s)] += simd::sum(rhs[s]);
    }
    quad.into(out.quad);
  }
}

template <class L>
inline void sweep_tapped(std::span<L> blocks, SolverBody* bodies, double omega, const LaneTap& tap) {
  switch (tap.depth) {
    case 1: sweep_lanes<1>(blocks, bodies, omega, &tap); break;
    case 2: sweep_lanes<2>(blocks, bodies, omega, &tap); break;
    case 3: sweep_lanes<3>(blocks, bodies, omega, &tap); break;
    case 4: sweep_lanes<4>(blocks, bodies, omega, &tap); break;
    case 5: sweep_lanes<5>(blocks, bodies, omega, &tap); break;
    case 6: sweep_lanes<6>(blocks, bodies, omega, &tap); break;
    case 7: sweep_lanes<7>(blocks, bodies, omega, &tap); break;
    default: sweep_lanes<8>(blocks, bodies, omega, &tap); break;
  }
}

}  // namespace

// (one compiled body each, never inlined: core/nlgs.cpp's note on FMA)
[[gnu::noinline]] void sweep_blocks(std::span<ContactLanes> blocks, SolverBody* bodies, double omega) {
  sweep_lanes<0>(blocks, bodies, omega, nullptr);
}
[[gnu::noinline]] void sweep_blocks(std::span<BondLanes> blocks, SolverBody* bodies, double omega) {
  sweep_lanes<0>(blocks, bodies, omega, nullptr);
}
[[gnu::noinline]] void sweep_blocks(std::span<ContactLanes> blocks, SolverBody* bodies, double omega,
                                    const LaneTap& tap) {
  sweep_tapped(blocks, bodies, omega, tap);
}
[[gnu::noinline]] void sweep_blocks(std::span<BondLanes> blocks, SolverBody* bodies, double omega, const LaneTap& tap) {
  sweep_tapped(blocks, bodies, omega, tap);
}

[[gnu::noinline]] void check_blocks(std::span<const ContactLanes> blocks, const SolverBody* bodies, QuadSums& sums) {
  LaneQuad q;
  for (const ContactLanes& b : blocks) {
    const Frame f = frame(b);
    const Side bi = gather(bodies, b.i), bj = gather(bodies, b.j);
    vdouble Un, Ut, ra_n, ra_t;
    relative(f, bi, bj, Un, Ut);
    const vdouble R_n = simd::load(b.R_n), R_t = simd::load(b.R_t);
    solve_contact(b, Un, Ut, R_n, R_t, ra_n, ra_t);
    q.add(simd::load(b.W_nn), simd::load(b.W_nt), simd::load(b.W_tt), R_n, R_t, ra_n, ra_t);
  }
  q.into(sums);
}

[[gnu::noinline]] void check_blocks(std::span<const BondLanes> blocks, const SolverBody* bodies, QuadSums& sums) {
  LaneQuad q;
  for (const BondLanes& b : blocks) {
    const Frame f = frame(b);
    const Side bi = gather(bodies, b.i), bj = gather(bodies, b.j);
    vdouble Un, Ut, ra_n, ra_t;
    relative(f, bi, bj, Un, Ut);
    const vdouble R_n = simd::load(b.R_n), R_t = simd::load(b.R_t);
    solve_bond(b, Un, Ut, R_n, R_t, ra_n, ra_t);
    // (the bond's local operator is the condensed W')
    q.add(simd::load(b.Wp_nn), simd::load(b.Wp_nt), simd::load(b.Wp_tt), R_n, R_t, ra_n, ra_t);
  }
  q.into(sums);
}

namespace {
template <class L>
inline void apply_lanes(std::span<const L> blocks, SolverBody* bodies, const double* R0) {
  for (std::size_t q = 0; q < blocks.size(); ++q) {
    const L& b = blocks[q];
    vdouble dn = simd::load(b.R_n), dt = simd::load(b.R_t);
    if (R0 != nullptr) {
      dn -= simd::load(R0 + q * 2 * lanes);
      dt -= simd::load(R0 + q * 2 * lanes + lanes);
    }
    const Frame f = frame(b);
    Side bi = gather(bodies, b.i), bj = gather(bodies, b.j);
    apply(f, dn, dt, bi, bj);
    scatter(bodies, b.i, b.write_i, bi);
    scatter(bodies, b.j, b.write_j, bj);
  }
}
}  // namespace

[[gnu::noinline]] void apply_blocks(std::span<const ContactLanes> blocks, SolverBody* bodies, const double* R0) {
  apply_lanes(blocks, bodies, R0);
}
[[gnu::noinline]] void apply_blocks(std::span<const BondLanes> blocks, SolverBody* bodies, const double* R0) {
  apply_lanes(blocks, bodies, R0);
}

}  // namespace tribo::core
