// The cohesive unilateral law (docs/model.md §4.2) and a bonded lattice (§4.3) against closed forms.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/measure.hpp"
#include "core/step.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double r = 1e-3;       // m
constexpr double gamma_ = 0.038;  // N, the paper's cohesion
constexpr double d_w = 5e-6;     // m

core::Law cohesive() {
  core::Law law;
  law.kind = core::LawKind::cohesive;
  law.gamma = gamma_;
  law.d_w = d_w;
  return law;
}

// A fixed wall disk at the origin and a particle above it with gap `gap`, under an upward (pulling)
// acceleration `g_up`.
struct Pair {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  Pair(double gap, double pull_over_gamma) {
    test::SceneSpec spec;
    spec.particles.push_back({0.0, 2 * r + gap, r});
    test::WallSpec wall;
    wall.disks.push_back({0.0, 0.0, r});
    wall.law = cohesive();
    spec.walls.push_back(wall);
    spec.h = 1e-6;
    spec.alert = 2 * d_w;
    spec.solver.tol = 1e-12;
    test::build(spec, scene, state);
    // Rebuild with gravity such that m g = pull_over_gamma * gamma (upward: pulling the pair apart).
    spec.gy = pull_over_gamma * gamma_ / scene.mass[0];
    test::build(spec, scene, state);
  }
  void run(int n) {
    for (int k = 0; k < n; ++k) REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  }
};

}  // namespace

TEST_CASE("cohesive: a touching pair holds against a pull below gamma", "[cohesive]") {
  Pair p(0.0, 0.9);
  const double y0 = p.state.y[0];
  p.run(200);
  CHECK_THAT(p.state.y[0], WithinAbs(y0, 1e-15));
  CHECK_THAT(p.state.v[0].vy, WithinAbs(0.0, 1e-12));
  REQUIRE(p.ws.contacts.hot.size() == 1);
  // The contact carries the pull as a tension: R_n = -m g h = -0.9 gamma h.
  CHECK_THAT(p.ws.contacts.hot[0].R_n / p.scene.h, WithinRel(-0.9 * gamma_, 1e-9));
}

TEST_CASE("cohesive: a pull above gamma separates the pair, at (m g - gamma) / m within d_w", "[cohesive]") {
  Pair p(0.0, 1.1);
  const double m = p.scene.mass[0], h = p.scene.h;
  p.run(1);
  // Within d_w the pair is still pulled by gamma: net upward force 0.1 gamma.
  CHECK_THAT(p.state.v[0].vy, WithinRel(0.1 * gamma_ / m * h, 1e-9));
  p.run(2000);
  CHECK(p.state.y[0] - 2 * r > d_w);  // gone beyond the attraction distance
  for (const auto& c : p.ws.contacts.hot) CHECK(c.R_n == 0.0);
}

TEST_CASE("cohesive: a pair within d_w is pulled together, a pair beyond d_w feels nothing", "[cohesive]") {
  SECTION("within d_w, not touching") {
    Pair p(0.5 * d_w, 0.0);
    p.run(1);
    // One step of the tension gamma h (the gap does not close in one step).
    CHECK_THAT(p.state.v[0].vy, WithinRel(-gamma_ * p.scene.h / p.scene.mass[0], 1e-9));
  }
  SECTION("beyond d_w") {
    Pair p(1.5 * d_w, 0.0);
    const double y0 = p.state.y[0];
    p.run(100);
    CHECK(p.state.v[0].vy == 0.0);
    CHECK(p.state.y[0] == y0);
    for (const auto& c : p.ws.contacts.hot) CHECK(c.R_n == 0.0);
  }
}

TEST_CASE("czm: a bonded square lattice in uniaxial tension has the stiffness its bonds imply", "[czm]") {
  // 8 columns x 6 sample rows between a fixed lower wall row and a pulled upper wall row, periodic in x,
  // bonded everywhere (touching: gap 0). Vertical chains of 7 bonds in series, 8 chains in parallel;
  // horizontal bonds are perpendicular to the load and carry nothing.
  const int cols = 8, rows = 6;
  const core::Law law = test::paper_czm();
  const double C_n = law.C_n, w = law.w, depth = 1e-3;
  test::SceneSpec spec;
  test::lattice_between_walls(spec, cols, rows, r, law);
  const double S = depth * r / 2.0;
  const double k_bond = S * C_n;                       // N/m
  const double K = cols * k_bond / (rows + 1);         // N/m
  const double F = 0.2 * std::sqrt(w * C_n) * S * cols;  // 20 % of the bonds' strength: elastic
  spec.walls[1].dof[1] = {core::DofMode::force, F};
  spec.depth = depth;
  spec.rho = 1750.0;
  spec.h = 1e-6;      // implicit springs: any step is stable,
  spec.bond_theta = 1.0;  // and implicit Euler springs damp the oscillations: the static answer remains
  spec.solver.tol = 1e-10;
  spec.solver.max_sweeps = 100000;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  REQUIRE(state.bonds.size() == static_cast<std::size_t>(cols * rows * 2 + cols));  // vertical + horizontal
  core::Workspace ws;
  const core::Index up = scene.n_particles + 1;
  const double y0 = state.y[up];
  for (int k = 0; k < 3000; ++k) REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  INFO("upper wall velocity " << state.v[up].vy << " m/s");
  CHECK(std::abs(state.v[up].vy) * spec.h < 1e-6 * F / K);  // at rest
  CHECK_THAT(state.y[up] - y0, WithinRel(F / K, 1e-3));
  for (double b : state.bonds.beta) CHECK(b == 1.0);  // no damage below the peak
}
