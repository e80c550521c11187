// Over-relaxed NLGS (solver.relaxation, docs/model.md §3): the relaxation changes the path of the iteration, not
// its fixed point. On a bonded lattice (a linear problem with one solution) plain and over-relaxed sweeps
// reach the same state; relaxed contact impulses stay admissible at every sweep.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/nlgs.hpp"
#include "core/step.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;
using Catch::Matchers::WithinAbs;

namespace {

constexpr double r = 1e-3;  // m

// A bonded square lattice (8 x 6, periodic in x) between a fixed lower row and an upper row pressed down
// at half the bonds' strength and sheared sideways by a tenth of it; trapezoidal springs, so it vibrates.
struct Lattice {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  Lattice(double omega, double tol, core::Acceleration accel = core::Acceleration::none) {
    const int cols = 8, rows = 6;
    const core::Law law = test::paper_czm();
    test::SceneSpec spec;
    test::lattice_between_walls(spec, cols, rows, r, law);
    const double strength = std::sqrt(law.w * law.C_n) * 1e-3 * r / 2.0 * cols;  // N
    spec.walls[1].dof[0] = {core::DofMode::force, 0.1 * strength};
    spec.walls[1].dof[1] = {core::DofMode::force, -0.5 * strength};
    spec.rho = 1750.0;
    spec.h = 1e-6;
    spec.solver.tol = tol;
    spec.solver.max_sweeps = 100000;
    spec.solver.check_every = 1;
    spec.solver.relaxation = omega;
    spec.solver.acceleration = accel;
    test::build(spec, scene, state);
  }
};

}  // namespace

TEST_CASE("nlgs: over-relaxed sweeps reach the same bonded-lattice state as plain sweeps",
          "[nlgs][czm]") {
  const double tol = 1e-6;
  Lattice plain(1.0, tol), relaxed(1.6, tol);
  REQUIRE(plain.state.bonds.size() == 8 * 6 * 2 + 8);
  for (int k = 0; k < 100; ++k) {
    REQUIRE(core::step(plain.scene, plain.state, plain.ws) == core::StepStatus::ok);
    REQUIRE(core::step(relaxed.scene, relaxed.state, relaxed.ws) == core::StepStatus::ok);
    INFO("step " << k << ": residual " << plain.ws.stats.residual << " plain, " << relaxed.ws.stats.residual << " damage passes " << plain.ws.stats.damage_passes << ", " << relaxed.ws.stats.damage_passes << " sweeps " << plain.ws.stats.sweeps << ", " << relaxed.ws.stats.sweeps
                  << " relaxed");
    REQUIRE(plain.ws.stats.converged);
    REQUIRE(relaxed.ws.stats.converged);
  }
  // Displacement scale: the wall moves by ~F/K = 0.5 sqrt(w/C_n) (rows + 1) ~ 3.5 um; both runs agree to
  // within 1e-4 of it on every body after 100 steps of vibration (measured: 4e-5).
  const double scale = 3.5e-6;
  double worst = 0.0;
  for (std::size_t b = 0; b < plain.state.x.size(); ++b) {
    worst = std::max({worst, std::abs(plain.state.x[b] - relaxed.state.x[b]),
                      std::abs(plain.state.y[b] - relaxed.state.y[b])});
  }
  INFO("largest position difference " << worst << " m");
  CHECK(worst < 1e-4 * scale);
  // (How many sweeps relaxation saves depends on the size: none on this 48-disk lattice, 40 % on the
  // paper's 6360-disk cell; that is a benchmark figure, tests/bench, not a property to test.)
}

TEST_CASE("nlgs: accelerated sweeps (Anderson, NNCG) reach the plain sweeps' bonded-lattice state, Anderson in fewer sweeps",
          "[nlgs][czm][accel]") {
  const auto accel = GENERATE(core::Acceleration::anderson, core::Acceleration::nncg);
  const double tol = 1e-6;
  Lattice plain(1.0, tol), fast(1.0, tol, accel);
  plain.scene.solver.check_every = 1;
  fast.scene.solver.check_every = 1;
  long plain_sweeps = 0, fast_sweeps = 0, restarts = 0, passes = 0;
  for (int k = 0; k < 100; ++k) {
    REQUIRE(core::step(plain.scene, plain.state, plain.ws) == core::StepStatus::ok);
    REQUIRE(core::step(fast.scene, fast.state, fast.ws) == core::StepStatus::ok);
    INFO("step " << k << ": sweeps " << plain.ws.stats.sweeps << " plain, " << fast.ws.stats.sweeps << " accelerated");
    REQUIRE(plain.ws.stats.converged);
    REQUIRE(fast.ws.stats.converged);
    REQUIRE_FALSE(fast.ws.stats.refresh_limited);
    plain_sweeps += plain.ws.stats.sweeps;
    fast_sweeps += fast.ws.stats.sweeps;
    restarts += fast.ws.stats.restarts;
    passes += fast.ws.stats.damage_passes;
  }
  // The same fixed point: every body within 1e-4 of the displacement scale (3.5 um) after 100 steps.
  const double scale = 3.5e-6;
  double worst = 0.0;
  for (std::size_t b = 0; b < plain.state.x.size(); ++b) {
    worst = std::max({worst, std::abs(plain.state.x[b] - fast.state.x[b]), std::abs(plain.state.y[b] - fast.state.y[b])});
  }
  INFO("largest position difference " << worst << " m; sweeps " << plain_sweeps << " plain, " << fast_sweeps
                                      << " accelerated; restarts " << restarts << ", damage passes " << passes);
  CHECK(worst < 1e-4 * scale);
  // On this nearly linear problem Anderson's extrapolation pays: at least a third fewer sweeps than plain ones
  // (measured 18,561 against 35,753). NNCG does not (42,724, restarted at 59 % of its sweeps: beta > 1).
  if (accel == core::Acceleration::anderson) CHECK(static_cast<double>(fast_sweeps) < 0.67 * static_cast<double>(plain_sweeps));
}

TEST_CASE("nlgs: relaxed contact sweeps keep every impulse admissible (R_n + gamma h >= 0, |R_t| <= mu rho_n)",
          "[nlgs]") {
  // Three frictional disks in a column on a fixed wall disk, under gravity, with cohesion: after each
  // relaxed sweep every impulse is inside the (shifted) Coulomb cone.
  core::Law law;
  law.kind = core::LawKind::cohesive;
  law.mu = 0.3;
  law.gamma = 1e-3;
  law.d_w = 1e-5;
  test::SceneSpec spec;
  for (int k = 0; k < 3; ++k) spec.particles.push_back({0.1 * r * k, (2 * k + 2) * r - 1e-7, r, 0.01, -0.1, 0.0});
  test::WallSpec wall;
  wall.disks.push_back({0.0, 0.0, r});
  wall.law = law;
  spec.walls = {wall};
  spec.sample_law = law;
  spec.gy = -9.81;
  spec.h = 1e-4;
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  test::build(spec, scene, state);
  REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  std::vector<core::Contact> contacts = ws.contacts.hot;
  REQUIRE(contacts.size() == 3);
  std::vector<core::SolverBody> bodies = ws.bodies;
  for (int sweep = 0; sweep < 50; ++sweep) {
    core::nlgs_sweep(contacts, bodies, 1.7);
    for (const core::Contact& c : contacts) {
      const double rho_n = c.R_n + c.shift;
      CHECK(rho_n >= 0.0);
      CHECK(std::abs(c.R_t) <= c.mu * rho_n);
    }
  }
  // And the relaxed iteration converges: the check pass agrees with the plain solve's verdict.
  CHECK(core::nlgs_check(contacts, bodies).residual < 1e-6);
}
