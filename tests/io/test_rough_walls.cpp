// Rough walls as deck features (docs/model.md §2): a wall's disks from a file, generated rows with a count, a
// spacing or irregular radii and heights, walls cut from the packing, and prepared samples that keep them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "core/measure.hpp"
#include "core/packing.hpp"
#include "core/prepare.hpp"
#include "io/deck.hpp"
#include "io/describe.hpp"
#include "io/disk_file.hpp"

using tribo::io::DeckErrors;
using tribo::io::load_deck_text;
using tribo::io::RunConfig;
namespace core = tribo::core;

namespace {

constexpr double r = 0.019e-3;  // m, the sample's mean radius and the rows' disk radius
constexpr double L = 0.3e-3;    // m, the period

// A cell of 40 disks between two walls, without preparation (the cut then applies when the deck is built).
const char* cell = R"(
packing:
  kind: random
  count: 40
  r_mean: 0.019 mm
  width: 0.3 mm
  height: 0.3 mm
  seed: 7
walls:
  lower:
    x: {velocity: 1 m/s}
    law: {kind: cohesive, gamma: 0.038 N}
  upper:
    y: {pressure: 10 MPa}
    law: {kind: czm, C_n: 1e5 MPa/mm, C_t: 1e5 MPa/mm, w: 0.1 mJ/mm^2, gamma: 0.038 N, bond_distance: 9.5 um}
laws:
  sample: {kind: czm, C_n: 1e5 MPa/mm, C_t: 1e5 MPa/mm, w: 0.1 mJ/mm^2, gamma: 0.038 N}
time:
  h: 1e-8 s
  duration: 1e-6 s
)";

std::vector<std::string> error_lines(const std::string& deck, const std::string& path,
                                     const std::vector<std::string>& overrides) {
  try {
    load_deck_text(deck, path, overrides);
  } catch (const DeckErrors& e) {
    std::vector<std::string> out;
    for (const auto& x : e.errors) out.push_back(x.key + ": " + x.message);
    return out;
  }
  FAIL("the deck loaded");
  return {};
}

// The disks of wall w of a scene, in world coordinates.
core::DiskSet wall_disks(const RunConfig& c, std::size_t w) {
  const core::Wall& wall = c.scene.walls[w];
  core::DiskSet d;
  for (core::Index k = wall.first_disk; k < wall.first_disk + wall.disk_count; ++k) {
    d.x.push_back(c.state.disk_x[static_cast<std::size_t>(k)]);
    d.y.push_back(c.state.disk_y[static_cast<std::size_t>(k)]);
    d.r.push_back(c.scene.r[static_cast<std::size_t>(k)]);
  }
  return d;
}

struct TempDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("tribo_rough_" + std::to_string(::getpid()));
  TempDir() { std::filesystem::create_directories(path); }
  ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace

TEST_CASE("rough walls: a generated row with a count, a spacing, or irregular radii and heights", "[deck][walls]") {
  // Today's row: round(width / 2 r) touching disks on the base lines.
  const RunConfig plain = load_deck_text(cell, "cell.yaml", {});
  REQUIRE(plain.scene.walls.size() == 2);
  CHECK(plain.scene.walls[0].disk_count == 8);
  const core::DiskSet row = wall_disks(plain, 0);
  for (std::size_t k = 0; k < row.size(); ++k) {
    CHECK(row.y[k] == 0.0);
    CHECK(std::abs(row.x[k] - (2.0 * static_cast<double>(k) + 1.0) * L / 16.0) < 1e-18);
  }
  // The base lines are the rows' centre lines: h is the distance between them.
  core::DamageMeter meter(plain.scene);
  CHECK(std::abs(meter.measure(plain.scene, plain.state).h - 0.3e-3) < 1e-15);

  // A spacing of 50 um: 6 disks with gaps of 12 um, below the smallest sample diameter (30.4 um).
  const RunConfig spaced = load_deck_text(cell, "cell.yaml", {"walls.lower.spacing=50 um"});
  CHECK(spaced.scene.walls[0].disk_count == 6);
  CHECK(std::abs(core::widest_row_gap(wall_disks(spaced, 0), L) - (L / 6.0 - 2.0 * r)) < 1e-15);
  // A count of 5: gaps of 22 um, still refused by nothing; 4 (gaps 37 um) lets particles through.
  CHECK(load_deck_text(cell, "cell.yaml", {"walls.upper.count=5"}).scene.walls[1].disk_count == 5);
  CHECK(error_lines(cell, "cell.yaml", {"walls.upper.count=4"}) ==
        std::vector<std::string>{"walls.upper.count: the row's widest gap, 3.7e-05 m, is wider than the smallest sample "
                                 "diameter 3.04e-05 m: particles would fall through the wall (more disks, or larger ones)"});
  CHECK(error_lines(cell, "cell.yaml", {"walls.upper.count=5", "walls.upper.spacing=50 um"}) ==
        std::vector<std::string>{"walls.upper.spacing: give walls.upper.count or walls.upper.spacing, not both"});

  // An irregular row: radii within r (1 +- 0.3), centres within 5 um of the base line, the same for a seed.
  const std::vector<std::string> irregular{"walls.lower.r_spread=0.3", "walls.lower.y_spread=5 um"};
  const RunConfig a = load_deck_text(cell, "cell.yaml", irregular);
  const core::DiskSet ra = wall_disks(a, 0);
  REQUIRE(ra.size() == 8);
  for (std::size_t k = 0; k < ra.size(); ++k) {
    CHECK(std::abs(ra.r[k] - r) <= 0.3 * r);
    CHECK(std::abs(ra.y[k]) <= 5e-6);
  }
  CHECK(*std::max_element(ra.r.begin(), ra.r.end()) - *std::min_element(ra.r.begin(), ra.r.end()) > 0.1 * r);
  CHECK(wall_disks(load_deck_text(cell, "cell.yaml", irregular), 0).r == ra.r);
  std::vector<std::string> other = irregular;
  other.push_back("walls.lower.seed=9");
  CHECK(wall_disks(load_deck_text(cell, "cell.yaml", other), 0).r != ra.r);
  // The band the sample fills starts at the lowest disk top.
  double lowest_top = HUGE_VAL;
  for (std::size_t k = 0; k < ra.size(); ++k) lowest_top = std::min(lowest_top, ra.y[k] + ra.r[k]);
  for (core::Index i = 0; i < a.scene.n_particles; ++i) CHECK(a.state.y[static_cast<std::size_t>(i)] - a.scene.r[static_cast<std::size_t>(i)] >= lowest_top - 1e-4 * r);
}

TEST_CASE("rough walls: a wall's disks from a file, in the cell frame", "[deck][walls]") {
  TempDir dir;
  {
    // Two layers: a touching row on y = 0 and three disks on top of it (a rough wall of 11 disks).
    std::ofstream csv(dir.path / "lower.csv");
    csv << "x[um],y[um],r[um]\n";
    for (int k = 0; k < 8; ++k) csv << (2 * k + 1) * 18.75 << ",0,18.75\n";
    csv << "37.5,32,18\n150,32,18\n300.5,32,18\n";  // the last one past the period: wrapped to x = 0.5 um
  }
  const std::string deck_path = (dir.path / "deck.yaml").string();
  const RunConfig c = load_deck_text(cell, deck_path, {"walls.lower.file=lower.csv"});
  const core::DiskSet d = wall_disks(c, 0);
  REQUIRE(d.size() == 11);
  CHECK(c.scene.walls[0].disk_count == 11);
  CHECK(std::abs(d.x[10] - 0.5e-6) < 1e-15);
  CHECK(std::abs(d.y[9] - 32e-6) < 1e-18);
  CHECK(d.r[8] == 18e-6);
  // The wall's base line stays y = 0: h is still the distance between the base lines.
  core::DamageMeter meter(c.scene);
  CHECK(std::abs(meter.measure(c.scene, c.state).h - 0.3e-3) < 1e-15);
  // No particle overlaps the wall's disks by more than the packing's tolerance.
  for (core::Index i = 0; i < c.scene.n_particles; ++i) {
    for (std::size_t k = 0; k < d.size(); ++k) {
      double dx = c.state.x[static_cast<std::size_t>(i)] - d.x[k];
      dx -= L * std::round(dx / L);
      const double dy = c.state.y[static_cast<std::size_t>(i)] - d.y[k];
      CHECK(std::sqrt(dx * dx + dy * dy) >= c.scene.r[static_cast<std::size_t>(i)] + d.r[k] - 2e-4 * r);
    }
  }
  // check says how rough it is for a mean particle: valleys between the top disks.
  const core::WallRoughness rough = core::wall_roughness(c.scene, c.state, 0, r);
  CHECK(rough.peak_to_valley > 20e-6);
  CHECK(rough.steepest_deg > 45.0);
  CHECK_THAT(tribo::io::describe_scene(c), Catch::Contains("lower: 11 disks of radius 1.8e-05 m to 1.875e-05 m (valleys"));
  // The row keys mean nothing then, and say so; a missing file is an error at the key.
  bool warned = false;
  for (const auto& w : load_deck_text(cell, deck_path, {"walls.lower.file=lower.csv", "walls.lower.count=3"}).warnings) {
    warned = warned || (w.key == "walls.lower.count" && w.message == "ignored: the wall's disks come from walls.lower.file");
  }
  CHECK(warned);
  const std::vector<std::string> e = error_lines(cell, deck_path, {"walls.lower.file=nope.csv"});
  REQUIRE(e.size() == 1);
  CHECK_THAT(e[0], Catch::StartsWith("walls.lower.file: "));
  CHECK_THAT(e[0], Catch::Contains("nope.csv: cannot open the packing file"));
}

TEST_CASE("rough walls: a cut wall glues the particles near its base line into it, and bonds the rest", "[deck][walls]") {
  const RunConfig plain = load_deck_text(cell, "cell.yaml", {});
  const RunConfig cut = load_deck_text(cell, "cell.yaml", {"walls.lower.cut_depth=60 um", "walls.upper.cut_depth=50 um"});
  // The particles whose centre is within the cut of a base line became wall disks; none is left there.
  std::size_t near_lower = 0, near_upper = 0;
  for (core::Index i = 0; i < plain.scene.n_particles; ++i) {
    near_lower += plain.state.y[static_cast<std::size_t>(i)] < 60e-6;
    near_upper += plain.state.y[static_cast<std::size_t>(i)] > 0.3e-3 - 50e-6;
  }
  REQUIRE(near_lower > 0);
  REQUIRE(near_upper > 0);
  CHECK(cut.scene.walls[0].disk_count == static_cast<core::Index>(8 + near_lower));
  CHECK(cut.scene.walls[1].disk_count == static_cast<core::Index>(8 + near_upper));
  CHECK(cut.scene.n_particles == static_cast<core::Index>(plain.scene.n_particles - near_lower - near_upper));
  for (core::Index i = 0; i < cut.scene.n_particles; ++i) {
    const double y = cut.state.y[static_cast<std::size_t>(i)];
    CHECK(y >= 60e-6);
    CHECK(y <= 0.3e-3 - 50e-6);
  }
  // Glued disks move with their wall (rigid), the base lines stay the rows' centre lines.
  CHECK(std::abs(cut.state.y[static_cast<std::size_t>(cut.scene.n_particles)] + cut.scene.walls[0].line_y) < 1e-18);
  CHECK(std::abs(cut.state.y[static_cast<std::size_t>(cut.scene.n_particles) + 1] + cut.scene.walls[1].line_y - 0.3e-3) < 1e-18);
  // Bonds: the cohesive lower wall has none; every bond to the upper wall joins a particle within its
  // bond_distance of one of its disks, glued ones included.
  const core::BondTopology& b = cut.scene.bonds;
  const core::Wall& up = cut.scene.walls[1];
  std::size_t to_glued = 0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    const core::Index wa = cut.scene.wall_of[static_cast<std::size_t>(b.disk_a[k])];
    const core::Index wb = cut.scene.wall_of[static_cast<std::size_t>(b.disk_b[k])];
    CHECK(wa != 0);
    CHECK(wb != 0);
    const core::Index wall_disk = wa == 1 ? b.disk_a[k] : wb == 1 ? b.disk_b[k] : -1;
    to_glued += wall_disk >= up.first_disk + 8;
  }
  CHECK(to_glued > 0);
}

TEST_CASE("rough walls: a prepared sample keeps its cut walls and reloads bit for bit", "[deck][walls][prepare]") {
  TempDir dir;
  const std::string deck = std::string(cell) + "preparation: {h: 1e-7 s, max_time: 0.5 ms}\n";
  const std::vector<std::string> cut{"walls.lower.cut_depth=60 um", "walls.upper.cut_depth=60 um"};
  const RunConfig c = load_deck_text(deck, (dir.path / "deck.yaml").string(), cut);
  REQUIRE(c.preparation);
  CHECK(c.preparation->cut_depth == std::array<double, 2>{60e-6, 60e-6});
  // What the preparation leaves (here: the packing as generated, moved by nothing), cut before bonding.
  const tribo::io::PreparationConfig& p = *c.preparation;
  core::PreparedSample sample = core::prepared_sample(p.scene, p.state, p.lower, p.upper);
  CHECK(sample.walls[0].size() == 8);
  const std::size_t n = sample.particles.size();
  const std::array<std::size_t, 2> glued = core::cut_walls(sample, p.cut_depth);
  CHECK(glued[0] > 0);
  CHECK(glued[1] > 0);
  CHECK(sample.particles.size() == n - glued[0] - glued[1]);
  CHECK(sample.walls[0].size() == 8 + glued[0]);
  // The shear stage of that sample, and of its prepared.h5 read back: the same scene and state, bit for bit.
  const RunConfig s = load_deck_text(deck, (dir.path / "deck.yaml").string(), cut, &sample);
  const tribo::io::PackingGeometry geometry{sample.width, sample.height, "a test", sample.walls};
  tribo::io::write_disk_file(dir.path / "prepared.h5", sample.particles, &geometry);
  const RunConfig f = load_deck_text(deck, (dir.path / "deck.yaml").string(),
                                     {cut[0], cut[1], "packing.kind=file", "packing.file=prepared.h5"});
  CHECK_FALSE(f.preparation);
  CHECK(f.scene.n_particles == s.scene.n_particles);
  CHECK(f.scene.walls[0].disk_count == static_cast<core::Index>(8 + glued[0]));
  CHECK(f.scene.walls[1].disk_count == s.scene.walls[1].disk_count);
  CHECK(f.scene.r == s.scene.r);
  CHECK(f.scene.offset_x == s.scene.offset_x);
  CHECK(f.scene.offset_y == s.scene.offset_y);
  CHECK(f.state.x == s.state.x);
  CHECK(f.state.y == s.state.y);
  CHECK(f.scene.bonds.disk_a == s.scene.bonds.disk_a);
  CHECK(f.scene.bonds.disk_b == s.scene.bonds.disk_b);
  CHECK(f.scene.bonds.g0 == s.scene.bonds.g0);
  // A prepared file of an older tribosim (no walls): the deck's rows, cut now.
  const tribo::io::PackingGeometry bare{sample.width, sample.height, "old", {}};
  tribo::io::write_disk_file(dir.path / "old.h5", sample.particles, &bare);
  const RunConfig o = load_deck_text(deck, (dir.path / "deck.yaml").string(),
                                     {"packing.kind=file", "packing.file=old.h5"});
  CHECK(o.scene.walls[0].disk_count == 8);
}

TEST_CASE("rough walls: a boundary domain couples to the wall's outer disks, one cell per outer diameter", "[deck][walls][heat]") {
  const std::string deck = std::string(cell) + "thermal: {domains: {height: 3 mm}}\n";
  const RunConfig plain = load_deck_text(deck, "cell.yaml", {});
  const RunConfig cut = load_deck_text(deck, "cell.yaml", {"walls.lower.cut_depth=60 um", "walls.upper.cut_depth=60 um"});
  REQUIRE(cut.scene.walls[0].disk_count > 8);
  for (const RunConfig* c : {&plain, &cut}) {
    const core::ThermalNetwork& th = c->scene.heat;
    REQUIRE(th.domains.size() == 2);
    for (const core::ThermalDomain& d : th.domains) {
      // One cell per row-disk diameter across the period, whatever the wall's disk count; the first row
      // one diameter high.
      CHECK(d.nx == 8);
      CHECK(std::abs(d.dy[0] - 2.0 * r) < 1e-15);
      // The near edge: links from the row's 8 disks only (the glued particles lie inside the wall).
      const core::Wall& w = c->scene.walls[static_cast<std::size_t>(d.wall)];
      std::vector<int> linked(static_cast<std::size_t>(w.disk_count), 0);
      for (std::size_t k = 0; k < th.link_a.size(); ++k) {
        const core::Index a = th.link_a[k], b = th.link_b[k];
        const bool a_wall = a >= w.first_disk && a < w.first_disk + w.disk_count;
        if (a_wall && b >= d.first && b < d.first + d.nx) ++linked[static_cast<std::size_t>(a - w.first_disk)];
      }
      for (core::Index k = 0; k < w.disk_count; ++k) CHECK((linked[static_cast<std::size_t>(k)] > 0) == (k < 8));
    }
  }
}
