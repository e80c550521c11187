// The packed solver view (core/pack.hpp): every record in exactly one lane, no two lanes of a block sharing a
// body that moves, each group's zones those of its records, each body moved first by the group that touches it
// first, and the schedule's waits covering every pair of groups of two members that meet.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <vector>

#include "bench/cell_scene.hpp"
#include "core/pack.hpp"

using namespace tribo;
using core::Index;

TEST_CASE("pack: every record in one lane, blocks sharing no moving body, bodies moved where first touched",
          "[nlgs][threads]") {
  // A bonded cell of 1199 disks (a count no band divides) between two rows, the lower row held in every dof.
  bench::Cell cell;
  bench::make_cell(cell, 0.3, 20, 1199, 1.4e-3, true);
  const core::Scene& scene = cell.scene;
  const Index nb = scene.n_bodies(), np = scene.n_particles;
  std::vector<std::uint8_t> immovable(static_cast<std::size_t>(nb));
  for (Index b = 0; b < nb; ++b) immovable[b] = scene.inv_mx[b] == 0.0 && scene.inv_my[b] == 0.0 && scene.inv_I[b] == 0.0;
  REQUIRE(immovable[static_cast<std::size_t>(np)] == 1);      // the lower row (held)
  REQUIRE(immovable[static_cast<std::size_t>(np + 1)] == 0);  // the upper row (pressed)
  const int members = GENERATE(1, 2, 3);
  core::SweepPlan plan;
  plan.min_band_particles = 128;
  const auto& contacts = cell.ws.contacts.hot;
  const auto& bonds = cell.ws.bonds.hot;
  core::plan_sweeps(contacts, bonds, np, nb, members, plan, -1, immovable);
  INFO("members " << members << ", bands " << plan.bands);
  REQUIRE(plan.bands == 8);
  REQUIRE(!bonds.empty());
  REQUIRE(!contacts.empty());

  auto zone = [&](Index b) { return b < np ? static_cast<int>(static_cast<long long>(b) * plan.bands / np) : plan.bands + (b - np); };
  // Each record in exactly one lane; per block, no movable body twice; each group's zones are its records'.
  auto check_kind = [&](const auto& records, const auto& blocks, const std::vector<std::int32_t>& lane_record, bool bond) {
    std::vector<int> seen(records.size(), 0);
    for (const core::SweepGroup& g : plan.groups()) {
      std::uint64_t zones = 0;
      const Index b0 = bond ? g.bond_begin : g.contact_begin, b1 = bond ? g.bond_end : g.contact_end;
      for (Index k = b0; k < b1; ++k) {
        std::set<Index> bodies;
        for (int l = 0; l < core::lanes; ++l) {
          const std::int32_t q = lane_record[static_cast<std::size_t>(k) * core::lanes + l];
          if (q < 0) continue;
          ++seen[static_cast<std::size_t>(q)];
          const auto& c = records[static_cast<std::size_t>(q)];
          for (const Index b : {c.i, c.j}) {
            zones |= std::uint64_t{1} << zone(b);
            if (immovable[static_cast<std::size_t>(b)]) continue;
            CHECK(bodies.insert(b).second);  // a moving body at most once in a block
          }
        }
        (void)blocks;
      }
      CHECK((zones & ~g.zones) == 0);
    }
    for (const int s : seen) CHECK(s == 1);
  };
  check_kind(bonds, plan.bond_blocks, plan.bond_record, true);
  check_kind(contacts, plan.contact_blocks, plan.contact_record, false);

  // Every movable body that a group touches is in the new bodies of the first group whose zones hold its zone.
  std::vector<int> mover(static_cast<std::size_t>(nb), -1);
  for (std::size_t k = 0; k < plan.group_count; ++k) {
    const core::SweepGroup& g = plan.group_store[k];
    for (Index r = g.new_begin; r < g.new_end; ++r) {
      for (Index b = plan.new_bodies[static_cast<std::size_t>(r)].first; b < plan.new_bodies[static_cast<std::size_t>(r)].second; ++b) {
        CHECK(mover[static_cast<std::size_t>(b)] == -1);  // moved once
        mover[static_cast<std::size_t>(b)] = static_cast<int>(k);
      }
    }
  }
  for (Index b = 0; b < nb; ++b) {
    int first = -1;
    for (std::size_t k = 0; k < plan.group_count && first < 0; ++k) {
      if (plan.group_store[k].zones & (std::uint64_t{1} << zone(b))) first = static_cast<int>(k);
    }
    INFO("body " << b << " zone " << zone(b));
    if (immovable[static_cast<std::size_t>(b)] || first < 0) {
      CHECK(mover[static_cast<std::size_t>(b)] == -1);
    } else {
      CHECK(mover[static_cast<std::size_t>(b)] == first);
    }
  }

  // Two groups of two members that meet: the later waits for the earlier (this pass) and the earlier for the
  // later (the pass before).
  std::size_t waits = 0;
  for (std::size_t x = 0; x < plan.group_count; ++x) {
    const core::SweepGroup& gx = plan.group_store[x];
    for (std::size_t y = 0; y < plan.group_count; ++y) {
      const core::SweepGroup& gy = plan.group_store[y];
      if (x == y || gx.owner == gy.owner || (gx.zones & gy.zones) == 0) continue;
      const auto& list = y < x ? gx.before : gx.after;
      CHECK(std::find(list.begin(), list.end(), static_cast<int>(y)) != list.end());
      ++waits;
    }
  }
  if (members > 1) CHECK(waits > 0);
}
