// Tests of deck loading: every bad deck's exact message and location, overrides, and good decks' scenes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <unistd.h>

#include "io/deck.hpp"
#include "io/disk_file.hpp"
#include "io/describe.hpp"
#include "io/schema.hpp"

using tribo::io::DeckErrors;
using tribo::io::load_deck;
using tribo::io::load_deck_text;
using tribo::io::RunConfig;

namespace {

const std::string deck_dir = std::string(TRIBO_SOURCE_DIR) + "/tests/io";
const std::string bad_dir = deck_dir + "/bad_decks";

// The error lines (DeckError::str()) a deck gives; fails when it loads.
std::vector<std::string> errors_of(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    load_deck(path, overrides);
  } catch (const DeckErrors& e) {
    std::vector<std::string> out;
    for (const auto& x : e.errors) out.push_back(x.str());
    return out;
  }
  FAIL("deck " << path << " loaded without error");
  return {};
}

// Checks a bad deck in tests/io/bad_decks gives exactly these "line:col: key: message" errors.
void check_bad(const std::string& name, const std::vector<std::string>& expected) {
  const std::string path = bad_dir + "/" + name;
  std::vector<std::string> want;
  for (const auto& e : expected) want.push_back(path + ":" + e);
  CHECK(errors_of(path) == want);
}

// The resolved entry of a key.
const tribo::io::ResolvedEntry& resolved(const RunConfig& c, const std::string& path) {
  for (const auto& e : c.resolved) {
    if (e.path == path) return e;
  }
  FAIL("no resolved entry " << path);
  return c.resolved.front();
}

bool close(double a, double b, double rel = 1e-12) { return std::fabs(a - b) <= rel * std::fabs(b); }

// A small random cell (40 disks, fraction ~0.59) as deck text, for scene-building tests.
const char* small_cell = R"(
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
    law: {kind: cohesive, mu: 0.2, eta: 0.1}
  upper:
    y: {pressure: 10 MPa}
    law: {kind: czm, C_n: 1e5 MPa/mm, C_t: 1e5 MPa/mm, w: 0.1 mJ/mm^2, gamma: 0.038 N}
laws:
  sample: {kind: coulomb, mu: 0}
time:
  h: 1e-8 s
  duration: 1e-6 s
output:
  snapshots: {interval: 1e-7 s}
)";

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Bad decks: exact text and location.

TEST_CASE("deck: unknown key names the nearest valid one", "[deck]") {
  check_bad("unknown_key.yaml", {"6:1: tiem: unknown key 'tiem'; did you mean 'time'?"});
}

TEST_CASE("deck: unknown key without a close match lists the valid ones", "[deck]") {
  const auto errors = errors_of(deck_dir + "/lattice_good.yaml", {"time.zzzzzz=1"});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0] == "--set:1:6: time.zzzzzz: unknown key 'zzzzzz'; valid keys here: h, duration, steps, theta, bond_theta, mechanics");
}

TEST_CASE("deck: missing required key is reported at the parent map", "[deck]") {
  check_bad("missing_required.yaml", {"7:3: time.h: missing required key 'h'"});
}

TEST_CASE("deck: wrong dimension", "[deck]") {
  check_bad("wrong_dimension.yaml", {"7:6: time.h: expected a time (s), got a length (m)"});
}

TEST_CASE("deck: bare number for a dimensional key", "[deck]") {
  check_bad("bare_number.yaml", {"5:11: packing.radius: needs a unit, e.g. '3 mm'"});
}

TEST_CASE("deck: negative radius", "[deck]") {
  check_bad("negative_radius.yaml", {"5:11: packing.radius: must be > 0, got -3 mm"});
}

TEST_CASE("deck: theta outside [0.5, 1]", "[deck]") {
  check_bad("theta_range.yaml", {"9:10: time.theta: theta must be in [0.5, 1], got 0.4"});
}

TEST_CASE("deck: malformed YAML", "[deck]") {
  check_bad("malformed.yaml", {"4:5: malformed YAML: end of sequence flow not found"});
}

TEST_CASE("deck: empty file", "[deck]") { check_bad("empty.yaml", {"1:1: empty deck"}); }

TEST_CASE("deck: not a map", "[deck]") {
  check_bad("not_a_map.yaml", {"1:1: the deck must be a map of keys, got a list"});
}

TEST_CASE("deck: duplicate key at its second occurrence", "[deck]") {
  check_bad("duplicate_key.yaml", {"9:3: time.h: duplicate key 'h' (first at line 7)"});
}

TEST_CASE("deck: wrong type: 1.5 for an integer", "[deck]") {
  check_bad("wrong_type.yaml", {"3:7: packing.nx: expected an integer, got '1.5'"});
}

TEST_CASE("deck: wrong type: a map for a number", "[deck]") {
  check_bad("map_for_scalar.yaml", {"8:5: time.h: expected a number, got a map"});
}

TEST_CASE("deck: unknown unit is located at the unit", "[deck]") {
  check_bad("unknown_unit.yaml", {"5:13: packing.radius: cannot read '3 furlong': unknown unit 'furlong'"});
}

TEST_CASE("deck: impossible packing fraction", "[deck]") {
  check_bad("packing_fraction.yaml",
            {"3:10: packing.count: impossible packing fraction 1.02 (random dense packings of disks jam near 0.84)"});
}

TEST_CASE("deck: output interval shorter than the time step", "[deck]") {
  check_bad("output_interval.yaml",
            {"11:15: output.series.interval: output interval 1e-09 s is shorter than the time step 1e-08 s"});
}

TEST_CASE("deck: walls with a lattice packing", "[deck]") {
  check_bad("lattice_walls.yaml", {"6:1: walls: walls are not allowed with a lattice packing"});
}

TEST_CASE("deck: heat held at a wall the deck lacks, and hold_below without hold_T", "[deck][heat]") {
  check_bad("thermal_bad.yaml", {"7:3: thermal.hold_T: thermal.hold_below and thermal.hold_T go together",
                                 "9:12: thermal.fixed.upper: the deck has no wall upper"});
}

TEST_CASE("deck: a random packing loaded without relaxing keeps its radii, order rule and area fraction", "[deck]") {
  const std::string deck = std::string(TRIBO_SOURCE_DIR) + "/decks/quickstart.yaml";
  tribo::io::LoadOptions placed_only;
  placed_only.relax_packing = false;
  const RunConfig relaxed = load_deck(deck, {});
  const RunConfig placed = load_deck(deck, {}, placed_only);
  CHECK(relaxed.packing_relaxed);
  CHECK_FALSE(placed.packing_relaxed);
  CHECK(placed.scene.n_particles == relaxed.scene.n_particles);
  CHECK(placed.area_fraction == relaxed.area_fraction);
  // the same radii (drawn before the centres), though in another order: rows by the centres' heights
  std::vector<double> a(relaxed.scene.r.begin(), relaxed.scene.r.begin() + relaxed.scene.n_particles);
  std::vector<double> b(placed.scene.r.begin(), placed.scene.r.begin() + placed.scene.n_particles);
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  CHECK(a == b);
  // the centres as placed overlap (the relaxation is what removes it): the deepest pair is far beyond its
  // 1e-4 of a radius
  double deepest = 0.0;
  const auto& s = placed.state;
  for (int i = 0; i < placed.scene.n_particles; ++i) {
    for (int j = i + 1; j < placed.scene.n_particles; ++j) {
      const auto I = static_cast<std::size_t>(i), J = static_cast<std::size_t>(j);
      double dx = s.x[J] - s.x[I];
      dx -= placed.scene.period_x * std::round(dx / placed.scene.period_x);
      const double gap = std::hypot(dx, s.y[J] - s.y[I]) - placed.scene.r[I] - placed.scene.r[J];
      deepest = std::max(deepest, -gap / std::min(placed.scene.r[I], placed.scene.r[J]));
    }
  }
  CHECK(deepest > 0.1);
}

TEST_CASE("deck: czm law without its parameters", "[deck]") {
  check_bad("czm_missing.yaml", {"8:5: laws.sample.C_t: missing required key 'C_t' (a czm law needs it)",
                                 "8:5: laws.sample.w: missing required key 'w' (a czm law needs it)"});
}

TEST_CASE("deck: two drives for one wall degree of freedom", "[deck]") {
  check_bad("two_drives.yaml", {"12:7: walls.upper.y: give only one of velocity, force, pressure, amplitude"});
}

TEST_CASE("deck: eta without a wall pressure", "[deck]") {
  check_bad("eta_without_pressure.yaml",
            {"9:5: laws.sample.eta: eta needs a wall with y.pressure (gamma = eta P d_mean depth)"});
}

TEST_CASE("deck: a preparation with a bad friction, two drives, a ramp longer than it, or no load", "[deck][prepare]") {
  check_bad("preparation_bad.yaml", {"15:18: preparation.laws.sample.mu: must be >= 0, got -0.1",
                                     "18:10: preparation.walls.upper.y: give only one of velocity, force, pressure"});
  check_bad("preparation_no_load.yaml", {"13:3: preparation.max_time: shorter than the load ramp"});
  check_bad("preparation_nothing_compacts.yaml",
            {"12:1: preparation: nothing compacts the sample: give a wall a y force or pressure "
             "(preparation.walls.<wall>.y)"});
}

TEST_CASE("deck: duration and steps together", "[deck]") {
  check_bad("duration_and_steps.yaml", {"8:3: time.steps: give time.duration or time.steps, not both"});
}

TEST_CASE("deck: a deck with 3 errors reports all 3", "[deck]") {
  check_bad("three_errors.yaml", {"3:7: packing.nx: must be >= 1, got 0",
                                  "6:1: materail: unknown key 'materail'; did you mean 'material'?",
                                  "9:6: time.h: needs a unit, e.g. '1e-4 s'"});
}

TEST_CASE("deck: a missing deck file", "[deck]") {
  CHECK(errors_of(bad_dir + "/no_such_deck.yaml") ==
        std::vector<std::string>{bad_dir + "/no_such_deck.yaml: cannot open the deck: No such file or directory"});
}

TEST_CASE("deck: random packing needs both walls", "[deck]") {
  const std::string text = R"(packing: {kind: random, count: 10, r_mean: 0.019 mm, width: 0.3 mm, height: 0.3 mm}
walls:
  lower: {}
time: {h: 1e-8 s, steps: 10}
)";
  try {
    load_deck_text(text, "cell.yaml", {});
    FAIL("loaded");
  } catch (const DeckErrors& e) {
    REQUIRE(e.errors.size() == 1);
    CHECK(e.errors[0].str() ==
          "cell.yaml:3:3: walls.upper: missing required section 'upper' (a random packing needs both walls)");
  }
}

// ---------------------------------------------------------------------------------------------------------
// Overrides.

TEST_CASE("deck: override errors are located in --set", "[deck]") {
  const auto errors = errors_of(deck_dir + "/lattice_good.yaml",
                                {"time.h=2e-8 s", "tiem.h=1 s", "packing.radius=3", "nonsense", "packing.nx=[1"});
  CHECK(errors == std::vector<std::string>{
                      "--set:2:1: tiem: unknown key 'tiem'; did you mean 'time'?",
                      "--set:3:16: packing.radius: needs a unit, e.g. '3 mm'",
                      "--set:4:1: expected key.path=value, got 'nonsense'",
                      "--set:5:12: packing.nx: malformed value: end of sequence flow not found",
                  });
}

TEST_CASE("deck: overrides replace and add values before validation", "[deck]") {
  const RunConfig c = load_deck(deck_dir + "/lattice_good.yaml",
                                {"time.h=\"2e-4 s\"", "packing.nx=5", "solver.on_cap=error", "depth=2 mm"});
  CHECK(c.scene.h == 2e-4);
  CHECK(c.scene.n_particles == 15);
  CHECK(c.scene.solver.cap_is_error);
  CHECK(c.scene.depth == 0.002);
  CHECK_FALSE(resolved(c, "depth").defaulted);
}

// ---------------------------------------------------------------------------------------------------------
// Good decks.

TEST_CASE("deck: a good lattice deck loads with SI values and marked defaults", "[deck]") {
  const RunConfig c = load_deck(deck_dir + "/lattice_good.yaml", {});
  const auto& s = c.scene;
  // counts
  CHECK(s.n_particles == 12);
  CHECK(s.walls.empty());
  CHECK(s.n_bodies() == 12);
  CHECK(c.state.x.size() == 12);
  CHECK(c.packing_kind == "lattice");
  CHECK(c.title == "lattice test");
  // SI values: 3 mm -> 0.003, 2 g/cm^3 -> 2000 kg/m^3
  CHECK(s.r[0] == 0.003);
  CHECK(s.material.rho == 2000.0);
  CHECK(s.gravity_y == -9.81);
  CHECK(s.h == 1e-4);
  CHECK(s.n_steps == 100);
  CHECK(s.laws.size() == 1);
  CHECK(s.laws[0].mu == 0.3);
  // lattice: origin at (radius, radius), pitch 2 radius, not periodic
  CHECK(c.state.x[0] == 0.003);
  CHECK(c.state.y[0] == 0.003);
  CHECK(close(c.state.x[1], 0.009));
  CHECK(s.period_x == 0.0);
  // masses from rho pi r^2 L_z
  CHECK(close(s.mass[0], 2000.0 * std::numbers::pi * 0.003 * 0.003 * 0.001));
  // defaults applied and marked
  CHECK(s.material.E == 3.0e9);
  CHECK(s.theta == 0.5);
  CHECK(s.depth == 0.001);
  CHECK(s.solver.max_sweeps == 1000);
  CHECK(close(s.alert, 0.05 * 0.003));
  CHECK(close(s.skin, 0.5 * 0.003));
  CHECK(resolved(c, "material.E").defaulted);
  CHECK(resolved(c, "material.E").value_si == "3e+09");
  CHECK(resolved(c, "material.E").unit_si == "Pa");
  CHECK_FALSE(resolved(c, "material.rho").defaulted);
  CHECK(resolved(c, "material.rho").value_si == "2000");
  CHECK(resolved(c, "detection.alert").defaulted);
  CHECK(resolved(c, "detection.alert").unit_si == "m");
  CHECK(resolved(c, "packing.count").value_si.empty());  // not used by a lattice
  CHECK(resolved(c, "walls.lower.mass").value_si.empty());
  // every schema key is resolved, in schema order
  REQUIRE(c.resolved.size() == tribo::io::schema().size());
  for (std::size_t k = 0; k < c.resolved.size(); ++k) CHECK(c.resolved[k].path == tribo::io::schema()[k].path);
  // outputs
  CHECK(c.output.series_interval == 1e-3);
  CHECK(c.output.snapshot_interval == 0.0);
  CHECK_FALSE(c.output.contacts);
  CHECK(c.warnings.empty());
}

TEST_CASE("deck: a random cell builds walls, drives, laws and the initial state", "[deck]") {
  const RunConfig c = load_deck_text(small_cell, "cell.yaml", {});
  const auto& s = c.scene;
  const double width = 0.3e-3, height = 0.3e-3, r = 0.019e-3, depth = 1e-3;
  // particles then two walls of round(width / 2r) = 8 disks
  CHECK(s.n_particles == 40);
  REQUIRE(s.walls.size() == 2);
  CHECK(s.walls[0].name == "lower");
  CHECK(s.walls[1].name == "upper");
  CHECK(s.walls[0].disk_count == 8);
  CHECK(s.walls[1].disk_count == 8);
  CHECK(s.n_disks() == 56);
  CHECK(s.period_x == width);
  // every particle between the walls' inner tangents (within the packing's overlap tolerance)
  for (int i = 0; i < s.n_particles; ++i) {
    CHECK(c.state.y[static_cast<std::size_t>(i)] - s.r[static_cast<std::size_t>(i)] >= r * (1 - 1e-3));
    CHECK(c.state.y[static_cast<std::size_t>(i)] + s.r[static_cast<std::size_t>(i)] <= (height - r) * (1 + 1e-3));
  }
  CHECK(c.area_fraction > 0.5);
  CHECK(c.area_fraction < 0.7);
  // walls: reference at the centroid, lower at y = 0, upper at y = height
  const auto lower = static_cast<std::size_t>(s.n_particles), upper = lower + 1;
  CHECK(close(c.state.x[lower], width / 2));
  CHECK(c.state.y[lower] == 0.0);
  CHECK(c.state.y[upper] == height);
  // drives: lower x at 1 m/s (zero inverse mass), upper y pressed by P width depth
  using tribo::core::DofMode;
  CHECK(s.walls[0].dof[0].mode == DofMode::velocity);
  CHECK(s.walls[0].dof[0].value == 1.0);
  CHECK(c.state.v[lower].vx == 1.0);
  CHECK(s.inv_mx[lower] == 0.0);
  CHECK(s.inv_my[lower] == 0.0);
  CHECK(s.walls[1].dof[1].mode == DofMode::force);
  CHECK(close(s.walls[1].dof[1].value, -10e6 * width * depth));
  CHECK(close(s.inv_my[upper], 1.0 / s.walls[1].mass));
  CHECK(s.inv_mx[upper] == 0.0);
  CHECK(close(s.walls[1].mass, 8 * 1750.0 * std::numbers::pi * r * r * depth));
  // laws: sample, lower wall (gamma from eta = 0.1 at 10 MPa), upper wall (czm)
  REQUIRE(s.laws.size() == 3);
  CHECK(s.walls[0].law == 1);
  CHECK(s.walls[1].law == 2);
  using tribo::core::LawKind;
  CHECK(s.laws[0].kind == LawKind::coulomb);
  CHECK(s.laws[1].kind == LawKind::cohesive);
  CHECK(close(s.laws[1].gamma, 0.1 * 10e6 * 2 * r * depth));
  CHECK(close(s.laws[1].gamma, 0.038));
  CHECK(s.laws[1].mu == 0.2);
  CHECK(close(s.laws[1].d_w, 0.005 * r));
  CHECK(s.laws[2].kind == LawKind::czm);
  CHECK(close(s.laws[2].C_n, 1e14));
  CHECK(close(s.laws[2].w, 100.0));
  CHECK(s.laws[2].beta_break == 0.01);
  CHECK(close(s.laws[2].bond_distance, 0.01 * r));
  CHECK(close(std::stod(resolved(c, "walls.lower.law.gamma").value_si), s.laws[1].gamma));
  CHECK_FALSE(resolved(c, "walls.lower.law.gamma").defaulted);
  // time: duration / h steps
  CHECK(s.n_steps == 100);
  CHECK(c.output.snapshot_interval == 1e-7);
  // the velocity of a pressure-driven dof is not a resolved value
  CHECK(resolved(c, "walls.upper.y.velocity").value_si.empty());
  CHECK(resolved(c, "walls.upper.y.pressure").value_si == "1e+07");
  CHECK(resolved(c, "walls.lower.mass").defaulted);
}

TEST_CASE("deck: cohesion sets every cohesive and czm law's gamma, and eta is reported", "[deck]") {
  // small_cell without its laws' own cohesion: lower wall cohesive, upper wall czm, sample coulomb
  std::string text = small_cell;
  for (const std::string own : {", eta: 0.1", ", gamma: 0.038 N"}) text.erase(text.find(own), own.size());
  const double r = 0.019e-3, depth = 1e-3, P = 10e6;
  const RunConfig c = load_deck_text(text, "cell.yaml", {"cohesion.eta=0.05"});
  const auto& s = c.scene;
  CHECK(close(s.laws[1].gamma, 0.05 * P * 2 * r * depth));
  CHECK(close(s.laws[2].gamma, 0.05 * P * 2 * r * depth));
  CHECK(s.laws[0].gamma == 0.0);  // coulomb: no cohesion
  CHECK(close(std::stod(resolved(c, "walls.upper.law.gamma").value_si), 0.019));
  CHECK(close(std::stod(resolved(c, "walls.upper.law.eta").value_si), 0.05));
  const RunConfig g = load_deck_text(text, "cell.yaml", {"cohesion.gamma=0.0076 N"});
  CHECK(close(g.scene.laws[1].gamma, 0.0076));
  CHECK(close(std::stod(resolved(g, "walls.lower.law.eta").value_si), 0.0076 / (P * 2 * r * depth)));
  // the laws' own eta, reported as is
  const RunConfig own = load_deck_text(small_cell, "cell.yaml", {});
  CHECK(close(std::stod(resolved(own, "walls.lower.law.eta").value_si), 0.1));
  // cohesion and a law's own gamma or eta: both named
  std::vector<std::string> errors;
  try {
    load_deck_text(small_cell, "cell.yaml", {"cohesion.gamma=0.0076 N"});
  } catch (const DeckErrors& e) {
    for (const auto& x : e.errors) errors.push_back(x.str());
  }
  const std::string why = "the deck's cohesion section sets every cohesive and czm law's gamma; give it there only";
  CHECK(errors == std::vector<std::string>{"cell.yaml:12:36: walls.lower.law.eta: " + why,
                                           "cell.yaml:15:72: walls.upper.law.gamma: " + why});
}

TEST_CASE("deck: the same seed gives the same packing", "[deck]") {
  const RunConfig a = load_deck_text(small_cell, "cell.yaml", {});
  const RunConfig b = load_deck_text(small_cell, "cell.yaml", {});
  const RunConfig other = load_deck_text(small_cell, "cell.yaml", {"packing.seed=8"});
  CHECK(a.state.x == b.state.x);
  CHECK(a.state.y == b.state.y);
  CHECK(a.state.x != other.state.x);
}

TEST_CASE("deck: meaningless law parameters and other packings' keys warn", "[deck]") {
  const RunConfig c =
      load_deck(deck_dir + "/lattice_good.yaml", {"laws.sample.C_n=1e5 MPa/mm", "packing.count=3", "time.steps=1"});
  std::vector<std::string> w;
  for (const auto& x : c.warnings) w.push_back(x.str());
  CHECK(w == std::vector<std::string>{"--set:1:13: laws.sample.C_n: ignored by a coulomb law",
                                      "--set:2:15: packing.count: ignored by a lattice packing"});
}

TEST_CASE("deck: a file packing reads its disks relative to the deck", "[deck]") {
  const auto dir = std::filesystem::temp_directory_path() / ("tribo_deck_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir / "disks.csv");
    csv << "x[mm],y[mm],r[mm]\n0.1,0.1,0.05\n0.2,0.1,0.05\n0.15,0.2,0.04\n";
  }
  const std::string deck = R"(packing: {kind: file, file: disks.csv}
time: {h: 1e-6 s, steps: 5}
)";
  const RunConfig c = load_deck_text(deck, (dir / "deck.yaml").string(), {});
  CHECK(c.scene.n_particles == 3);
  CHECK(c.scene.walls.empty());
  CHECK(c.scene.period_x == 0.0);
  CHECK(close(c.state.x[2], 0.15e-3));
  CHECK(close(c.scene.r[2], 0.04e-3));
  CHECK(close(c.scene.alert, 0.05 * (0.14e-3 / 3)));
  // with walls: width and height become required
  try {
    load_deck_text(deck, (dir / "deck.yaml").string(), {"walls.lower.x.velocity=1 m/s"});
    FAIL("loaded");
  } catch (const DeckErrors& e) {
    REQUIRE(e.errors.size() == 2);
    CHECK(e.errors[0].key == "packing.height");
    CHECK(e.errors[0].message == "missing required key 'height' (a file packing with walls needs it)");
    CHECK(e.errors[1].key == "packing.width");
  }
  // with walls, width and height: periodic, walls as rows
  const RunConfig w = load_deck_text(deck, (dir / "deck.yaml").string(),
                                     {"walls.lower.x.velocity=1 m/s", "packing.width=0.3 mm", "packing.height=0.3 mm"});
  CHECK(w.scene.period_x == 0.3e-3);
  REQUIRE(w.scene.walls.size() == 1);
  CHECK(w.scene.walls[0].disk_count == static_cast<int>(std::lround(0.3 / (2 * 0.14 / 3))));
  // a missing file is a deck error at packing.file
  try {
    load_deck_text(deck, (dir / "deck.yaml").string(), {"packing.file=nope.csv"});
    FAIL("loaded");
  } catch (const DeckErrors& e) {
    REQUIRE(e.errors.size() == 1);
    CHECK(e.errors[0].key == "packing.file");
    CHECK(e.errors[0].line == 1);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("deck: a preparation section builds the compaction stage, and a prepared sample the shear", "[deck][prepare]") {
  const std::string deck = std::string(small_cell) + R"(preparation:
  h: 1e-7 s
  max_time: 0.5 ms
  rest: 1e-9
  laws: {lower: {mu: 0.25}}
  walls: {upper: {y: {pressure: 5 MPa, ramp: 10 us}}}
)";
  const double width = 0.3e-3, depth = 1e-3, r = 0.019e-3;
  const RunConfig c = load_deck_text(deck, "cell.yaml", {});
  REQUIRE(c.preparation);
  const tribo::io::PreparationConfig& p = *c.preparation;
  using tribo::core::DofMode;
  using tribo::core::LawKind;
  // The same disks, Coulomb laws with the stage's friction (default 0), no bonds, no heat, its own step.
  CHECK(p.scene.n_particles == c.scene.n_particles);
  CHECK(p.state.x == c.state.x);
  REQUIRE(p.scene.laws.size() == 3);
  for (const auto& law : p.scene.laws) CHECK(law.kind == LawKind::coulomb);
  CHECK(p.scene.laws[0].mu == 0.0);
  CHECK(p.scene.laws[static_cast<std::size_t>(p.scene.walls[0].law)].mu == 0.25);
  CHECK(p.state.bonds.empty());
  CHECK_FALSE(p.state.heat.enabled());
  CHECK(p.scene.h == 1e-7);
  CHECK(p.rest.max_steps == 5000);
  CHECK(p.rest.fraction == 1e-9);
  CHECK(p.rest.not_before == 1e-5);
  // Walls held in x and rotation (the lower wall's 1 m/s is the shear's), the upper one under the stage's P.
  for (const auto& w : p.scene.walls) {
    CHECK(w.dof[0].mode == DofMode::velocity);
    CHECK(w.dof[0].value == 0.0);
    CHECK(w.dof[2].value == 0.0);
  }
  CHECK(p.scene.walls[0].dof[1].mode == DofMode::velocity);
  CHECK(p.scene.walls[1].dof[1].mode == DofMode::force);
  CHECK(close(p.scene.walls[1].dof[1].value, -5e6 * width * depth));
  CHECK(p.scene.walls[1].dof[1].ramp == 1e-5);
  CHECK(c.scene.walls[0].dof[0].value == 1.0);  // the shear stage keeps its drives
  CHECK(p.lower == 0);
  CHECK(p.upper == 1);
  CHECK(resolved(c, "preparation.h").value_si == "1e-07");
  CHECK(resolved(c, "preparation.walls.upper.y.ramp").value_si == "1e-05");
  // Without the stage's own drive, the shear's pressure compacts; without its own step, time.h.
  const RunConfig d = load_deck_text(std::string(small_cell) + "preparation: {}\n", "cell.yaml", {});
  REQUIRE(d.preparation);
  CHECK(close(d.preparation->scene.walls[1].dof[1].value, -10e6 * width * depth));
  CHECK(d.preparation->scene.h == 1e-8);
  CHECK(resolved(d, "preparation.h").defaulted);

  // The shear stage of a prepared sample: its disks, the upper row at its height, no preparation left.
  tribo::core::PreparedSample sample;
  sample.particles = tribo::core::DiskSet{{0.1e-3, 0.2e-3}, {0.1e-3, 0.1e-3}, {r, r}};
  sample.width = width;
  sample.height = 0.25e-3;
  const RunConfig s = load_deck_text(deck, "cell.yaml", {}, &sample);
  CHECK_FALSE(s.preparation);
  CHECK(s.packing_kind == "prepared");
  CHECK(s.scene.n_particles == 2);
  CHECK(s.state.x[1] == 0.2e-3);
  CHECK(s.state.y[static_cast<std::size_t>(s.scene.n_particles) + 1] == 0.25e-3);
  CHECK(s.scene.period_x == width);
}

TEST_CASE("deck: a prepared-sample file fixes its cell and is not prepared again", "[deck][prepare]") {
  const auto dir = std::filesystem::temp_directory_path() / ("tribo_prep_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const double r = 0.019e-3;
  const tribo::core::DiskSet disks{{0.1e-3, 0.2e-3}, {0.05e-3, 0.05e-3}, {r, r}};
  const tribo::io::PackingGeometry geometry{0.3e-3, 0.27e-3, "a test", {}};
  tribo::io::write_disk_file(dir / "prepared.h5", disks, &geometry);
  tribo::io::PackingGeometry back;
  CHECK(tribo::io::read_disk_file(dir / "prepared.h5", &back).x == disks.x);
  CHECK(back.width == geometry.width);
  CHECK(back.height == geometry.height);
  CHECK(back.source == "a test");
  CHECK_THROWS_AS(tribo::io::write_disk_file(dir / "p.csv", disks, &geometry), std::invalid_argument);
  // No width or height in the deck: the file's; a given height that differs is overridden, with a warning;
  // the preparation section is skipped, with a warning.
  const std::string deck = R"(packing: {kind: file, file: prepared.h5, height: 0.3 mm}
walls:
  lower: {x: {velocity: 1 m/s}}
  upper: {y: {pressure: 10 MPa}}
preparation: {max_time: 1 ms}
time: {h: 1e-8 s, steps: 5}
)";
  const RunConfig c = load_deck_text(deck, (dir / "deck.yaml").string(), {});
  CHECK_FALSE(c.preparation);
  CHECK(c.scene.period_x == 0.3e-3);
  CHECK(c.state.y[static_cast<std::size_t>(c.scene.n_particles) + 1] == 0.27e-3);
  std::vector<std::string> w;
  for (const auto& x : c.warnings) w.push_back(x.key + ": " + x.message);
  CHECK(w == std::vector<std::string>{
                 "packing.height: ignored: the packing file fixes it at 0.00027 m (a test)",
                 "preparation: skipped: the packing file is a prepared sample (a test)"});
  std::filesystem::remove_all(dir);
}

TEST_CASE("deck: the quickstart deck loads and describes itself", "[deck]") {
  const RunConfig c = load_deck(std::string(TRIBO_SOURCE_DIR) + "/decks/quickstart.yaml", {});
  CHECK(c.scene.walls.size() == 2);
  CHECK(c.scene.n_steps <= 20000);
  CHECK(c.area_fraction > 0.75);
  const std::string text = tribo::io::describe_scene(c);
  CHECK_THAT(text, Catch::Contains("walls: 2"));
  CHECK_THAT(text, Catch::Contains("steps, simulated time"));
  CHECK_THAT(text, Catch::Contains("estimated memory"));
  const auto e = tribo::io::estimate_run(c);
  CHECK(e.series_rows == std::llround(static_cast<double>(c.scene.n_steps) * c.scene.h / 1e-7) + 1);
  CHECK(e.memory_bytes == tribo::io::estimated_memory_bytes(static_cast<double>(c.scene.n_disks()), c.state.heat.enabled()));
}
