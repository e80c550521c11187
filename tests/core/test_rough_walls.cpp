// The measures of rough walls (docs/model.md §2, §7): H_3c counts the debris lying in a wall's valleys, the
// rolling profile's depth and slope, and the riding indicator (the lower wall's slip), high on a bonded block
// riding a touching row and low on a sheared granular layer.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/measure.hpp"
#include "core/step.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double r = 1e-3;  // m, every disk's radius

// Disks on a row spaced s = 3.6 r: a disk of radius r resting in a valley touches both neighbours with its
// centre at y = sqrt(4 - 1.8^2) r = 0.872 r, below the row's tops (y = r).
constexpr double s = 3.6 * r;
constexpr int n = 5;  // valleys across the period 5 s
const double valley_y = std::sqrt(4.0 - 1.8 * 1.8) * r;

// Column k: a debris particle A in valley k, B on top of it, C on top of B, touching an upper-wall disk
// above C. Bonds A-B, B-C (czm, sample) and C-upper wall; none to the cohesive lower wall.
struct ValleyCell {
  core::Scene scene;
  core::State state;
  ValleyCell() {
    core::Law czm = test::paper_czm();
    czm.bond_distance = 1e-3 * r;
    core::Law cohesive;
    cohesive.kind = core::LawKind::cohesive;
    test::SceneSpec spec;
    test::WallSpec lower, upper;
    lower.name = "lower";
    upper.name = "upper";
    for (int k = 0; k < n; ++k) {
      const double xv = (k + 0.5) * s;
      for (int layer = 0; layer < 3; ++layer) spec.particles.push_back({xv, valley_y + 2.0 * layer * r, r});
      lower.disks.push_back({k * s, 0.0, r});
      upper.disks.push_back({xv, valley_y + 6.0 * r, r});
    }
    lower.law = cohesive;
    upper.law = czm;
    upper.dof[1] = {core::DofMode::force, -10.0};
    spec.walls = {lower, upper};
    spec.sample_law = czm;
    spec.period_x = n * s;
    spec.h = 1e-8;
    test::build(spec, scene, state);
  }
  core::Index A(int k) const { return 3 * k; }
  void set_beta(core::Index a, core::Index b, double beta) {
    const core::Index k = scene.bonds.find(a, b);
    REQUIRE(k >= 0);
    state.bonds.beta[k] = beta;
    if (beta == 0.0) {
      state.bonds.broken[k] = 1;
      ++state.bonds.n_broken;
    }
  }
};

}  // namespace

TEST_CASE("rough walls: the rolling profile of a spaced row, and of a touching one", "[measures][walls]") {
  ValleyCell cell;
  // Spaced row: a mean particle's centre rides from the peaks (y = 2 r) down to the valleys (0.872 r).
  const core::WallRoughness spaced = core::wall_roughness(cell.scene, cell.state, 0, r);
  CHECK_THAT(spaced.peak_to_valley, WithinRel(2.0 * r - valley_y, 2e-3));
  // Steepest where the probe leaves the valley: the slope of the circle of radius 2 r at dx = 1.8 r.
  const double slope = std::atan(1.8 / std::sqrt(4.0 - 1.8 * 1.8)) * 180.0 / 3.14159265358979;
  CHECK_THAT(spaced.steepest_deg, WithinAbs(slope, 1.0));
  // A touching row (the upper wall of a lattice): valleys of (2 - sqrt(3)) r = 0.134 d, 30 degrees.
  test::SceneSpec spec;
  test::lattice_between_walls(spec, 6, 2, r, test::paper_czm());
  spec.walls[0].name = "lower";
  spec.walls[1].name = "upper";
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  const core::WallRoughness touching = core::wall_roughness(scene, state, 0, r);
  CHECK_THAT(touching.peak_to_valley, WithinRel((2.0 - std::sqrt(3.0)) * r, 2e-3));
  CHECK_THAT(touching.steepest_deg, WithinAbs(30.0, 0.1));
}

TEST_CASE("rough walls: H_3c counts the debris lying in the lower wall's valleys", "[measures][walls]") {
  ValleyCell cell;
  REQUIRE(cell.state.bonds.size() == 3 * n);  // A-B, B-C, C-wall per column
  // The A particles lie in the valleys, below the wall's tops: free them (A-B broken).
  for (int k = 0; k < n; ++k) cell.set_beta(cell.A(k), cell.A(k) + 1, 0.0);
  core::DamageMeter meter(cell.scene);
  const core::DamageMeasures& m = meter.measure(cell.scene, cell.state);
  CHECK(m.third_body_particles == n);
  // Bins follow the rolling profile: A alone in the first (height r above it), B (beta_i 1/2) in the second.
  CHECK_THAT(m.H_3c, WithinRel(2.0 * r, 1e-12));
  CHECK(m.H_3c_d == 1.0);
  // Binned from the wall's tops (y = r) as before, A (0.87 r) and B (2.87 r) would share the first bin
  // (mean beta_i 0.25): the debris would be counted with the layer above it. Damage B-C: B's beta_i 0.2.
  for (int k = 0; k < n; ++k) cell.set_beta(cell.A(k) + 1, cell.A(k) + 2, 0.4);
  CHECK_THAT(meter.measure(cell.scene, cell.state).H_3c, WithinRel(4.0 * r, 1e-12));
  CHECK(meter.measure(cell.scene, cell.state).H_3c_d == 2.0);
  // h: the walls' reference lines (their centroids in a scene built by hand), H_3c / h with it.
  CHECK_THAT(m.h, WithinRel(6.0 * r + valley_y, 1e-12));
}

namespace {

// The mean of the lower wall's slip over steps [from, to) of a scene, with the count of steps it was defined.
struct SlipRun {
  double mean = 0.0;
  int defined = 0;
};
SlipRun mean_slip(const core::Scene& scene, core::State& state, int from, int to) {
  core::Workspace ws;
  SlipRun out;
  double sum = 0.0;
  for (int k = 0; k < to; ++k) {
    REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
    if (k < from) continue;
    const double slip = core::lower_wall_slip(scene, state, ws.contacts);
    if (std::isnan(slip)) continue;
    sum += slip;
    ++out.defined;
  }
  out.mean = out.defined > 0 ? sum / out.defined : std::nan("");
  return out;
}

}  // namespace

TEST_CASE("rough walls: the riding indicator is about 1 for a bonded block riding a touching row", "[measures][walls]") {
  // A bonded 8 x 3 block, bonded to the upper wall (held in x, pressed down), over a frictionless touching
  // row sliding at 2 m/s: the row's bumps pass under the block, which stays with the upper wall.
  test::SceneSpec spec;
  test::lattice_between_walls(spec, 8, 3, r, test::paper_czm());
  spec.walls[0].name = "lower";
  spec.walls[1].name = "upper";
  core::Law frictionless;
  frictionless.kind = core::LawKind::coulomb;
  spec.walls[0].law = frictionless;
  spec.walls[0].dof[0] = {core::DofMode::velocity, 2.0};
  spec.walls[1].dof[1] = {core::DofMode::force, -20.0};
  spec.rho = 1000.0;
  spec.h = 2e-8;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  const SlipRun run = mean_slip(scene, state, 500, 4000);  // the row moves by 0.16 mm = 0.08 d
  REQUIRE(run.defined > 1000);
  CHECK(run.mean > 0.95);  // measured: 1.0001
  CHECK(state.bonds.n_broken == 0);
}

TEST_CASE("rough walls: the riding indicator is low on a sheared granular layer", "[measures][walls]") {
  // 8 x 3 unbonded frictional disks between two rough walls (a row with a disk in every other hollow): the
  // lower wall drags the particles it touches, the layer shears.
  test::SceneSpec spec;
  core::Law coulomb;
  coulomb.kind = core::LawKind::coulomb;
  coulomb.mu = 0.5;
  const double H = 12.0 * r;  // between the rows' centre lines
  test::WallSpec lower, upper;
  lower.name = "lower";
  upper.name = "upper";
  const int cols = 8;
  for (int i = 0; i < cols; ++i) {
    lower.disks.push_back({(2 * i + 1) * r, 0.0, r});
    upper.disks.push_back({(2 * i + 1) * r, H, r});
    if (i % 2 == 0) {  // a disk in the hollow right of disk i: deep valleys of a disk's width
      lower.disks.push_back({(2 * i + 2) * r, std::sqrt(3.0) * r, r});
      upper.disks.push_back({(2 * i + 2) * r, H - std::sqrt(3.0) * r, r});
    }
  }
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < cols; ++i) spec.particles.push_back({(2 * i + 1 + 0.5 * (j % 2)) * r, (3.9 + 2.05 * j) * r, 0.98 * r});
  }
  lower.law = upper.law = coulomb;
  lower.dof[0] = {core::DofMode::velocity, 2.0};
  upper.dof[1] = {core::DofMode::force, -20.0};
  spec.walls = {lower, upper};
  spec.sample_law = coulomb;
  spec.period_x = 2 * r * cols;
  spec.rho = 1000.0;
  spec.h = 1e-6;
  const auto accel = GENERATE(core::Acceleration::none, core::Acceleration::anderson, core::Acceleration::nncg);
  spec.solver.acceleration = accel;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  const SlipRun run = mean_slip(scene, state, 2000, 6000);  // the lower wall moves by 12 mm = 6 d
  INFO("acceleration " << static_cast<int>(accel) << ": mean slip " << run.mean);
  REQUIRE(run.defined > 1000);
  // Below the riding threshold of scripts/campaign (0.5): the particles it touches go with it. This small layer
  // is bistable, and a rounding-level change of the solve picks the state: measured -0.03 (plain sweeps),
  // 0.44 (plain, tol 1e-6), 0.42 (Anderson), 0.001 (Anderson, fixed checks), -0.01 (NNCG); a riding block
  // gives 1.0001 (above).
  CHECK(std::abs(run.mean) < 0.5);
}
