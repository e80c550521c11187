// The cohesive-zone law with damage (docs/model.md §4.3) against its closed forms: one bond between a fixed wall
// disk and a very heavy particle moving at an imposed speed (its velocity changes by less than 1e-9 over a
// test, so the opening is imposed), in pure opening and pure shear.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>

#include "core/step.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;
using Catch::Matchers::WithinRel;

namespace {

constexpr double C_n = 1e14;   // Pa/m (the paper's 1e5 MPa/mm)
constexpr double w = 100.0;    // J/m^2 (0.1 mJ/mm^2)
constexpr double r = 1e-3;     // m
constexpr double depth = 1e-3; // m
constexpr double S = depth * r * r / (r + r);  // m^2, bond surface
const double u_c = std::sqrt(w / C_n);         // 1 um
const double sigma_c = std::sqrt(w * C_n);     // 100 MPa

core::Law czm(double C_t, double b = 0.0) {
  core::Law law = test::paper_czm();
  law.C_t = C_t;
  law.b = b;
  law.beta_break = 0.01;
  law.d_w = 0.0;
  return law;
}

// A fixed wall disk at the origin and a touching particle on the x axis (so n = e_x, t = e_y), bonded.
struct OneBond {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  explicit OneBond(const core::Law& law, double h) {
    test::SceneSpec spec;
    spec.particles.push_back({2 * r, 0.0, r});
    test::WallSpec wall;
    wall.disks.push_back({0.0, 0.0, r});
    wall.law = law;
    spec.walls.push_back(wall);
    spec.rho = 1e15;  // kg/m^3: a 3e6 kg particle, whose speed the bond cannot change
    spec.depth = depth;
    spec.h = h;
    spec.solver.tol = 1e-10;
    test::build(spec, scene, state);
  }
  // Imposed velocity of the particle (set every step: the test drives it).
  void step(double vx, double vy) {
    state.v[0] = {vx, vy, 0.0};
    REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  }
  const core::BondSet& bonds() const { return state.bonds; }
  const core::BondRecords& records() const { return ws.bonds; }  // this step's
  // Traction on the bond this step, Pa: tension and shear of the particle on the wall, per bond surface.
  double sigma_n() const { return records().hot.empty() ? 0.0 : -records().hot[0].R_n / scene.h / S; }
  double sigma_t() const { return records().hot.empty() ? 0.0 : -records().hot[0].R_t / scene.h / S; }
};

}  // namespace

TEST_CASE("czm: one bond in pure opening: peak, softening, work to break", "[czm]") {
  const double h = 1e-9, v = 1.0;  // an opening of u_c / 1000 per step
  OneBond b(czm(C_n), h);
  REQUIRE(b.bonds().size() == 1);
  double peak = 0.0, u_at_peak = 0.0, work = 0.0, u_prev = 0.0;
  double at2 = 0.0, at4 = 0.0;
  int steps = 0;
  while (!b.bonds().broken[0] && steps < 20000) {
    b.step(v, 0.0);
    ++steps;
    const double u = b.bonds().open_n[0];
    if (b.bonds().broken[0]) break;
    const double s = b.sigma_n();
    work += s * S * (u - u_prev);
    u_prev = u;
    if (s > peak) {
      peak = s;
      u_at_peak = u;
    }
    if (at2 == 0.0 && u >= 2 * u_c) at2 = s * std::pow(u / (2 * u_c), 3);  // scaled to exactly 2 u_c
    if (at4 == 0.0 && u >= 4 * u_c) at4 = s * std::pow(u / (4 * u_c), 3);
  }
  INFO("steps " << steps);
  CHECK_THAT(peak, WithinRel(sigma_c, 0.01));
  CHECK_THAT(u_at_peak, WithinRel(u_c, 0.01));
  CHECK_THAT(at2, WithinRel(sigma_c / 8.0, 0.01));    // sigma_c (u_c/u)^3
  CHECK_THAT(at4, WithinRel(sigma_c / 64.0, 0.01));
  // Broken at beta = 0.01, i.e. u = 10 u_c; the work done up to there is w S (1 - 0.005), and with the
  // energy still stored at the break it is w S: all of it dissipated by damage.
  CHECK(b.bonds().broken[0] == 1);
  CHECK(b.bonds().n_broken == 1);
  CHECK_THAT(b.bonds().open_n[0], WithinRel(10 * u_c, 0.01));
  CHECK_THAT(work, WithinRel(w * S, 0.01));
  CHECK_THAT(b.bonds().damage_dissipated, WithinRel(w * S, 0.01));
}

TEST_CASE("czm: pure shear with C_t: peak sqrt(w C_t) at sqrt(w / C_t), work w S", "[czm]") {
  const double C_t = 0.5 * C_n, h = 1e-9, v = 1.0;
  OneBond b(czm(C_t), h);
  double peak = 0.0, u_at_peak = 0.0, work = 0.0, u_prev = 0.0;
  int steps = 0;
  while (!b.bonds().broken[0] && steps < 30000) {
    b.step(0.0, v);
    ++steps;
    if (b.bonds().broken[0]) break;
    const double u = b.bonds().u_t[0];
    const double s = b.sigma_t();
    work += s * S * (u - u_prev);
    u_prev = u;
    if (s > peak) {
      peak = s;
      u_at_peak = u;
    }
  }
  CHECK_THAT(peak, WithinRel(std::sqrt(w * C_t), 0.01));
  CHECK_THAT(u_at_peak, WithinRel(std::sqrt(w / C_t), 0.01));
  CHECK(b.bonds().broken[0] == 1);
  CHECK_THAT(work, WithinRel(w * S, 0.01));
}

TEST_CASE("czm: unloading from the softening branch goes back through the origin with stiffness beta^2 C_n",
          "[czm]") {
  const double h = 1e-9, v = 1.0;
  OneBond b(czm(C_n), h);
  while (b.bonds().open_n[0] < 2 * u_c) b.step(v, 0.0);
  const double beta = b.bonds().beta[0];
  CHECK_THAT(beta, WithinRel(std::pow(u_c / b.bonds().open_n[0], 2), 1e-3));  // beta = w / Y
  // Close again: beta stays, traction beta^2 C_n u all the way down (u at the middle of the step: the
  // spring is integrated by the trapezoidal rule, theta = 1/2).
  double worst = 0.0;
  int n = 0;
  double u_prev = b.bonds().open_n[0];
  while (b.bonds().open_n[0] > 0.1 * u_c) {
    b.step(-v, 0.0);
    const double u = 0.5 * (u_prev + b.bonds().open_n[0]);
    u_prev = b.bonds().open_n[0];
    worst = std::max(worst, std::abs(b.sigma_n() - beta * beta * C_n * u) / (beta * beta * C_n * u));
    ++n;
    REQUIRE(b.bonds().beta[0] == beta);  // no damage on unloading, nor healing
  }
  CHECK(n > 1000);
  CHECK(worst < 1e-6);
  // Reloading follows the same line up to the old opening, then softens again.
  while (b.bonds().open_n[0] < 1.9 * u_c) b.step(v, 0.0);
  CHECK(b.bonds().beta[0] == beta);
  while (b.bonds().open_n[0] < 2.5 * u_c) b.step(v, 0.0);
  CHECK(b.bonds().beta[0] < beta);
}

TEST_CASE("czm: with b > 0 damage lags as b dbeta/dt = -(w - beta Y)_- says", "[czm]") {
  const double h = 1e-9, v = 1.0;
  // Relaxation time b / Y of the order of the time to open by u_c at Y ~ 4 w.
  const double b_visc = 4e-4;  // J s/m^2
  OneBond b(czm(C_n, b_visc), h);
  // Reference: the ODE with the same imposed opening u(t), integrated finely (RK4, 100 substeps).
  double beta_ref = 1.0, u0 = 0.0;
  auto rhs = [&](double beta, double u) {
    const double Y = C_n * u * u;
    return std::min(0.0, w - beta * Y) / b_visc;
  };
  double worst = 0.0, lag = 0.0;
  for (int k = 0; k < 6000; ++k) {
    b.step(v, 0.0);
    const double u1 = b.bonds().open_n[0];
    const int sub = 100;
    for (int s = 0; s < sub; ++s) {
      const double ua = u0 + (u1 - u0) * s / sub, ub = u0 + (u1 - u0) * (s + 1) / sub, um = 0.5 * (ua + ub);
      const double dt = h / sub;
      const double k1 = rhs(beta_ref, ua), k2 = rhs(beta_ref + 0.5 * dt * k1, um);
      const double k3 = rhs(beta_ref + 0.5 * dt * k2, um), k4 = rhs(beta_ref + dt * k3, ub);
      beta_ref += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
    }
    u0 = u1;
    worst = std::max(worst, std::abs(b.bonds().beta[0] - beta_ref));
    lag = std::max(lag, b.bonds().beta[0] - std::min(1.0, w / (C_n * u1 * u1)));
  }
  INFO("worst |beta - beta_ODE| " << worst << ", largest lag behind the rate-independent beta " << lag);
  CHECK(worst < 0.01 * 0.1);  // 1 % of the final beta (about 0.1 at 6 u_c)
  CHECK(lag > 0.05);          // and the lag is real: beta stays well above w / Y
}

TEST_CASE("czm: a broken bond never re-forms: the pair is then a unilateral contact", "[czm]") {
  const double h = 1e-9, v = 1.0;
  OneBond b(czm(C_n), h);
  while (!b.bonds().broken[0]) b.step(v, 0.0);
  CHECK(b.records().hot.empty());
  // Back into contact and beyond: still broken, no tension, compression carried by the contact.
  for (int k = 0; k < 15000; ++k) b.step(-v, 0.0);
  CHECK(b.bonds().broken[0] == 1);
  CHECK(b.bonds().n_broken == 1);
  CHECK(b.records().hot.empty());
  REQUIRE(b.ws.contacts.hot.size() == 1);
  CHECK(b.ws.contacts.hot[0].R_n > 0.0);  // pushing the (immovable) wall: compression
  for (int k = 0; k < 100; ++k) b.step(v, 0.0);
  for (const auto& c : b.ws.contacts.hot) CHECK(c.R_n == 0.0);  // pulling away: no tension
}

TEST_CASE("czm: with loss_gap (LMGC90's alert distance) a bond is lost once its gap exceeds it", "[czm]") {
  // Pure opening at u_c / 1000 per step; loss_gap = u_c / 2, below the damage threshold u_c: the bond is lost
  // intact (beta 1) on the first step its end-of-step opening passes u_c / 2, and the energy it stored,
  // S C_n u^2 / 2, is counted as damage dissipation.
  core::Law law = czm(C_n);
  law.loss_gap = 0.5 * u_c;
  OneBond b(law, 1e-9);
  int steps = 0;
  double last_open = 0.0;
  while (!b.bonds().broken[0] && steps < 2000) {
    last_open = b.bonds().open_n[0];
    b.step(1.0, 0.0);
    ++steps;
  }
  REQUIRE(b.bonds().broken[0] == 1);
  CHECK(steps == 501);               // the end-of-step opening passes u_c / 2 at step 501 (u = 0.501 u_c)
  CHECK(last_open <= 0.5 * u_c);
  CHECK(b.bonds().open_n[0] > 0.5 * u_c);
  const double u = b.bonds().open_n[0];
  CHECK(b.bonds().damage_dissipated == Approx(0.5 * S * C_n * u * u).epsilon(1e-9));
}
