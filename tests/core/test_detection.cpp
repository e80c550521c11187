// The one cell list (core::bin_disks, core::for_each_cell_pair): every pair of disks closer than the cell size
// is visited exactly once, periodic in x or not, against the brute-force count; and the Verlet list built on
// it holds exactly the pairs within reach.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "core/detection.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;

namespace {

struct Cloud {
  std::vector<double> x, y;
};

// n points uniform in [0, w) x [0, h).
Cloud cloud(std::size_t n, double w, double h, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, w), uy(0.0, h);
  Cloud c;
  for (std::size_t k = 0; k < n; ++k) {
    c.x.push_back(ux(rng));
    c.y.push_back(uy(rng));
  }
  return c;
}

}  // namespace

TEST_CASE("cell list: every pair closer than the cell is visited once, periodic or not", "[detection]") {
  for (const double L : {0.0, 1.0}) {
    for (const double cell : {0.03, 0.2, 0.45}) {
      INFO("period " << L << ", cell " << cell);
      const Cloud c = cloud(400, 1.0, 0.6, 11);
      core::CellGrid grid;
      const core::CellShape shape = core::bin_disks(c.x, c.y, cell, L, grid);
      std::map<std::pair<core::Index, core::Index>, int> seen;
      int self = 0;
      core::for_each_cell_pair(shape, grid, [&](core::Index a, core::Index b) {
        self += a == b;
        ++seen[{std::min(a, b), std::max(a, b)}];
      });
      CHECK(self == 0);
      int close = 0, missed = 0, twice = 0;
      for (core::Index a = 0; a < 400; ++a) {
        for (core::Index b = a + 1; b < 400; ++b) {
          const double dx = core::min_image(c.x[b] - c.x[a], L), dy = c.y[b] - c.y[a];
          if (dx * dx + dy * dy >= cell * cell) continue;
          ++close;
          const auto it = seen.find({a, b});
          missed += it == seen.end();
          twice += it != seen.end() && it->second != 1;
        }
      }
      CHECK(close > 0);
      CHECK(missed == 0);
      CHECK(twice == 0);
      int repeated = 0;  // no pair visited twice, far ones included
      for (const auto& [pair, times] : seen) repeated += times != 1;
      CHECK(repeated == 0);
    }
  }
}

TEST_CASE("Verlet list: exactly the pairs within alert + skin, not two disks of one wall", "[detection]") {
  test::SceneSpec spec;
  const Cloud c = cloud(300, 1e-3, 1e-3, 5);
  for (std::size_t k = 0; k < c.x.size(); ++k) spec.particles.push_back({c.x[k], c.y[k], 1.5e-5});
  test::WallSpec wall;
  for (int k = 0; k < 20; ++k) wall.disks.push_back({k * 5e-5, -2e-5, 2.5e-5});  // overlapping each other
  spec.walls.push_back(wall);
  spec.period_x = 1e-3;
  spec.alert = 1e-6;
  spec.skin = 1e-5;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  core::ContactSet set;
  core::CellGrid grid;
  core::build_verlet_list(scene, state.disk_x, state.disk_y, set, grid);
  std::map<std::pair<core::Index, core::Index>, int> listed;
  for (std::size_t k = 0; k < set.cand_a.size(); ++k) ++listed[{set.cand_a[k], set.cand_b[k]}];
  int expected = 0, unlisted = 0;
  for (core::Index a = 0; a < scene.n_disks(); ++a) {
    for (core::Index b = a + 1; b < scene.n_disks(); ++b) {
      if (scene.wall_of[a] != core::sample_group && scene.wall_of[b] != core::sample_group) continue;
      const double dx = core::min_image(state.disk_x[b] - state.disk_x[a], 1e-3), dy = state.disk_y[b] - state.disk_y[a];
      const double lim = scene.r[a] + scene.r[b] + scene.alert + scene.skin;
      if (dx * dx + dy * dy >= lim * lim) continue;
      ++expected;
      unlisted += listed[{a, b}] != 1;
    }
  }
  CHECK(unlisted == 0);
  CHECK(expected > 100);
  CHECK(static_cast<int>(set.cand_a.size()) == expected);
}
