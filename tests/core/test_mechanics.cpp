// Rigid-body mechanics against closed forms: rest, columns, inclines, impacts, periodicity.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "core/step.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;
using Catch::Matchers::WithinRel;
using Catch::Matchers::WithinAbs;

namespace {

constexpr double g = 9.81;  // m/s^2

// Runs n steps and requires each to succeed.
void run(const core::Scene& scene, core::State& state, core::Workspace& ws, int n) {
  for (int k = 0; k < n; ++k) REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
}

// Mean normal force (N) of the contact between disks a and b in the last step; 0 if none.
double normal_force(const core::Scene& scene, const core::Workspace& ws, core::Index a, core::Index b) {
  const core::ContactRecords& set = ws.contacts;
  for (std::size_t k = 0; k < set.size(); ++k) {
    if ((set.disk_a[k] == a && set.disk_b[k] == b) || (set.disk_a[k] == b && set.disk_b[k] == a)) {
      return set.hot[k].R_n / scene.h;
    }
  }
  return 0.0;
}

// A fixed "flat" floor: one disk of radius R whose top is at y = 0.
test::WallSpec floor_wall(double R = 100.0) {
  test::WallSpec w;
  w.disks.push_back({0.0, -R, R});
  return w;
}

}  // namespace

TEST_CASE("a disk at rest on a wall carries its weight", "[mechanics]") {
  const double r = 1e-3;
  test::SceneSpec spec;
  spec.particles.push_back({0.0, r, r});
  spec.walls.push_back(floor_wall());
  spec.gy = -g;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  core::Workspace ws;
  run(scene, state, ws, 50);
  const double weight = scene.mass[0] * g;
  CHECK_THAT(normal_force(scene, ws, 0, 1), WithinRel(weight, 1e-6));
  CHECK_THAT(state.y[0], WithinAbs(r, 1e-12));
  CHECK_THAT(state.v[0].vy, WithinAbs(0.0, 1e-12));
}

TEST_CASE("a column of 5 disks: the force below disk k is the weight it carries", "[mechanics]") {
  const double r = 1e-3;
  test::SceneSpec spec;
  // Radii differ so masses differ; each disk sits on the one below.
  const double radii[5] = {1.0e-3, 0.8e-3, 1.2e-3, 0.9e-3, 1.1e-3};
  double y = 0.0;
  for (double ri : radii) {
    spec.particles.push_back({0.0, y + ri, ri});
    y += 2 * ri;
  }
  spec.walls.push_back(floor_wall());
  spec.gy = -g;
  spec.solver.tol = 1e-8;
  spec.solver.max_sweeps = 10000;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  core::Workspace ws;
  run(scene, state, ws, 100);
  (void)r;
  for (int k = 0; k < 5; ++k) {
    double carried = 0.0;
    for (int m = k; m < 5; ++m) carried += scene.mass[m] * g;
    const core::Index below = k == 0 ? 5 : k - 1;  // disk 5 is the floor
    INFO("disk " << k);
    CHECK_THAT(normal_force(scene, ws, below, k), WithinRel(carried, 1e-6));
  }
}

TEST_CASE("a disk on a 30 degree incline rolls or slides as Coulomb says", "[mechanics]") {
  const double r = 1e-3, angle = std::numbers::pi / 6;
  // Gravity tilted by 30 degrees over a flat floor is the incline, with the slope along +x.
  auto acceleration = [&](double mu) {
    test::SceneSpec spec;
    spec.particles.push_back({0.0, r, r});
    test::WallSpec floor = floor_wall(1000.0);
    floor.law.mu = mu;
    spec.walls.push_back(floor);
    spec.gx = g * std::sin(angle);
    spec.gy = -g * std::cos(angle);
    spec.h = 1e-4;
    core::Scene scene;
    core::State state;
    test::build(spec, scene, state);
    core::Workspace ws;
    run(scene, state, ws, 200);
    return std::pair{state.v[0].vx / state.t, state.v[0].omega};
  };
  SECTION("mu = 0.3: rolling without slip, a = 2/3 g sin 30") {
    const auto [a, omega] = acceleration(0.3);
    CHECK_THAT(a, WithinRel(2.0 / 3.0 * g * std::sin(angle), 1e-6));
    // Rolling: v = -omega r (clockwise spin for motion along +x).
    CHECK_THAT(omega * r, WithinRel(-a * 200 * 1e-4, 1e-6));
  }
  SECTION("mu = 0.1: sliding, a = g (sin 30 - mu cos 30)") {
    const auto [a, omega] = acceleration(0.1);
    CHECK_THAT(a, WithinRel(g * (std::sin(angle) - 0.1 * std::cos(angle)), 1e-6));
    (void)omega;
  }
  SECTION("mu = 0: frictionless, a = g sin 30, no spin") {
    const auto [a, omega] = acceleration(0.0);
    // 1e-6: over the 1 mm travelled the floor (a disk of radius 1000 m) turns the normal by 1e-6 rad.
    CHECK_THAT(a, WithinRel(g * std::sin(angle), 1e-6));
    CHECK(omega == 0.0);
  }
}

TEST_CASE("a head-on inelastic impact conserves momentum and stops the approach", "[mechanics]") {
  test::SceneSpec spec;
  const double r1 = 1e-3, r2 = 2e-3;
  spec.particles.push_back({0.0, 0.0, r1, 1.0, 0.0});
  spec.particles.push_back({r1 + r2 + 0.5e-3, 0.0, r2, -0.5, 0.0});
  spec.h = 1e-5;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  const double p0 = scene.mass[0] * 1.0 + scene.mass[1] * -0.5;
  core::Workspace ws;
  run(scene, state, ws, 100);  // 1 ms: they meet after ~0.33 ms
  const double p1 = scene.mass[0] * state.v[0].vx + scene.mass[1] * state.v[1].vx;
  CHECK_THAT(p1, WithinAbs(p0, 1e-12 * std::abs(p0)));
  CHECK_THAT(state.v[1].vx - state.v[0].vx, WithinAbs(0.0, 1e-12));
  CHECK_THAT(state.v[0].vx, WithinRel(p0 / (scene.mass[0] + scene.mass[1]), 1e-12));
  // Touching, not interpenetrating.
  CHECK_THAT(state.x[1] - state.x[0] - r1 - r2, WithinAbs(0.0, 1e-9));
}

TEST_CASE("a head-on impact with Newton's restitution e: momentum kept, the approach reversed at e times its speed",
          "[mechanics][restitution]") {
  // Two frictionless disks meeting head-on, e = 0.5 and 1 (docs/model.md §4.1): the closed form of a 1D
  // impact, relative velocity -e times the approach, momentum conserved; at e = 1 the kinetic energy too.
  for (const double e : {0.5, 1.0}) {
    INFO("e = " << e);
    test::SceneSpec spec;
    const double r1 = 1e-3, r2 = 2e-3;
    spec.particles.push_back({0.0, 0.0, r1, 1.0, 0.0});
    spec.particles.push_back({r1 + r2 + 0.5e-3, 0.0, r2, -0.5, 0.0});
    spec.sample_law.e = e;
    spec.h = 1e-5;
    core::Scene scene;
    core::State state;
    test::build(spec, scene, state);
    const double m1 = scene.mass[0], m2 = scene.mass[1];
    const double p0 = m1 * 1.0 + m2 * -0.5, E0 = 0.5 * m1 * 1.0 + 0.5 * m2 * 0.25;
    core::Workspace ws;
    run(scene, state, ws, 100);  // 1 ms: they meet after ~0.33 ms and part
    const double p1 = m1 * state.v[0].vx + m2 * state.v[1].vx;
    CHECK_THAT(p1, WithinAbs(p0, 1e-12 * std::abs(p0)));
    CHECK_THAT(state.v[1].vx - state.v[0].vx, WithinRel(e * 1.5, 1e-12));
    CHECK_THAT(state.v[0].vy, WithinAbs(0.0, 1e-15));
    const double E1 = 0.5 * m1 * state.v[0].vx * state.v[0].vx + 0.5 * m2 * state.v[1].vx * state.v[1].vx;
    // The energy lost is the closed form's (1 - e^2) mu* U^2 / 2, mu* the reduced mass, U = 1.5 m/s.
    CHECK_THAT(E0 - E1, WithinAbs((1.0 - e * e) * 0.5 * m1 * m2 / (m1 + m2) * 2.25, 1e-12 * E0));
    // Apart, and the overlap the impact step left (at most the approach over one step) gone.
    CHECK(state.x[1] - state.x[0] - r1 - r2 > 0.0);
  }
}

TEST_CASE("a disk dropped on a floor with restitution e rebounds at e times its impact speed", "[mechanics][restitution]") {
  // Dropped from rest 1 mm above a fixed floor under gravity: it hits at v = sqrt(2 g H) and leaves at e v
  // (to the O(g h) of the step it meets the floor in), and the first rebound peaks at e^2 H.
  const double r = 1e-3, H = 1e-3, e = 0.8;
  test::SceneSpec spec;
  spec.particles.push_back({0.0, r + H, r});
  test::WallSpec floor = floor_wall();
  floor.law.e = e;
  spec.walls.push_back(floor);
  spec.gy = -g;
  spec.h = 1e-6;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  core::Workspace ws;
  const double v_hit = std::sqrt(2.0 * g * H);
  double v_up = 0.0, peak = 0.0;
  bool hit = false;
  for (int k = 0; k < 40000; ++k) {  // 40 ms: the fall takes 14.3 ms, the rebound's rise 11.4 ms
    REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
    if (!hit && state.v[0].vy > 0.0) {
      hit = true;
      v_up = state.v[0].vy;
    }
    if (hit) peak = std::max(peak, state.y[0] - r);
    if (hit && state.v[0].vy < 0.0 && state.y[0] - r < 0.5 * peak) break;
  }
  REQUIRE(hit);
  CHECK_THAT(v_up, WithinAbs(e * v_hit, 2.0 * g * spec.h));
  CHECK_THAT(peak, WithinRel(e * e * H, 1e-3));
}

TEST_CASE("a disk crosses the periodic boundary and a contact acts across it", "[mechanics][periodic]") {
  const double r = 1e-3, L = 20e-3;
  SECTION("a free disk wraps into [0, L) and keeps its velocity") {
    test::SceneSpec spec;
    spec.period_x = L;
    spec.particles.push_back({L - 0.5e-3, 5e-3, r, 1.0, 0.0});
    spec.particles.push_back({10e-3, 5e-3, r});  // a second disk so the cell list has work
    spec.h = 1e-5;
    core::Scene scene;
    core::State state;
    test::build(spec, scene, state);
    core::Workspace ws;
    run(scene, state, ws, 100);  // moves 1 mm
    CHECK_THAT(state.x[0], WithinAbs(0.5e-3, 1e-12));
    CHECK(state.v[0].vx == 1.0);
  }
  SECTION("two disks meet across x = L") {
    test::SceneSpec spec;
    spec.period_x = L;
    spec.particles.push_back({L - 1.5e-3, 5e-3, r, 1.0, 0.0});
    spec.particles.push_back({1.0e-3, 5e-3, r});
    spec.h = 1e-5;
    core::Scene scene;
    core::State state;
    test::build(spec, scene, state);
    core::Workspace ws;
    run(scene, state, ws, 200);
    CHECK_THAT(state.v[0].vx, WithinRel(0.5, 1e-12));
    CHECK_THAT(state.v[1].vx, WithinRel(0.5, 1e-12));
    const double gap = core::min_image(state.x[1] - state.x[0], L) - 2 * r;
    CHECK_THAT(gap, WithinAbs(0.0, 1e-9));
  }
}
