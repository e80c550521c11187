// Heat (docs/model.md §5) against exact answers: conductances by hand, two disks relaxing exponentially, a
// chain between two held temperatures, the square lattice as the 5-point scheme, an adiabatic impact
// storing exactly the heat it generates, and the explicit bound.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "support/heat_scene.hpp"

using namespace tribo;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double r = test::heat_r, depth = test::heat_depth, rho = test::heat_rho, c_heat = test::heat_c,
                 k_th = test::heat_k;
core::ThermalSettings heat(core::ThermalIntegrator integrator, double nu = 0.0) { return test::heat_settings(integrator, nu); }
using Scene = test::HeatScene;

const double C_disk = rho * c_heat * std::numbers::pi * r * r * depth;  // J/K

}  // namespace

TEST_CASE("heat: H^d and H^e against hand-computed values in each branch of eq. 17", "[heat]") {
  // a = sqrt(4 F r* / (pi E*)) = sqrt(4 * 1000 * 1e-5 / (pi * 2e9)) = 2.5231e-6 m; H^d = 2 k a.
  const double Hd = core::conductance_hertz(1000.0, 1e-5, 2e9, 10.0);
  CHECK_THAT(Hd, WithinRel(2.0 * 10.0 * 2.523132522e-6, 1e-9));
  CHECK(core::conductance_hertz(0.0, 1e-5, 2e9, 10.0) == 0.0);    // no force, no contact
  CHECK(core::conductance_hertz(-5.0, 1e-5, 2e9, 10.0) == 0.0);
  const double Hc = std::numbers::pi * 10.0 * 1e-3 / 4.0;        // pi k L_z / nu
  CHECK(core::conductance_bond(Hc, 1.0, true, Hd) == Hc);         // intact
  CHECK_THAT(core::conductance_bond(Hc, 0.3, true, Hd), WithinRel(0.3 * Hc, 1e-15));  // damaged, tension
  CHECK_THAT(core::conductance_bond(Hc, 0.3, false, Hd), WithinRel(0.3 * Hc + 0.7 * Hd, 1e-15));  // compression
}

TEST_CASE("heat: two bonded disks relax as exp(-H (1/C1 + 1/C2) t), explicit and implicit, first order",
          "[heat]") {
  const double r2 = 0.5 * r;  // unequal disks: C1 = 4 C2
  const double C1 = C_disk, C2 = C_disk * 0.25;
  auto error_at = [&](core::ThermalIntegrator integ, double dt, double t_end) {
    test::SceneSpec spec;
    spec.particles = {{0.0, 0.0, r}, {r + r2, 0.0, r2}};
    spec.sample_law = test::paper_czm();
    spec.h = dt;
    Scene s;
    s.build(spec, heat(integ, 1.0));
    REQUIRE(s.state.bonds.size() == 1);
    s.state.heat.T = {400.0, 300.0};
    s.state.heat.E_internal0 = core::internal_energy(s.scene, s.state.heat);
    s.run(static_cast<int>(std::lround(t_end / dt)));
    const double H = std::numbers::pi * k_th * depth;  // nu = 1
    const double exact = 100.0 * std::exp(-H * (1.0 / C1 + 1.0 / C2) * t_end);
    const auto& T = s.state.heat.T;
    CHECK_THAT(C1 * T[0] + C2 * T[1], WithinRel(C1 * 400.0 + C2 * 300.0, 1e-14));  // heat conserved
    CHECK(std::abs(core::heat_residual(s.scene, s.state.heat)) < 1e-12);
    return (T[0] - T[1]) - exact;
  };
  const double H = std::numbers::pi * k_th * depth;
  const double tau = 1.0 / (H * (1.0 / C1 + 1.0 / C2));  // s
  for (auto integ : {core::ThermalIntegrator::explicit_euler, core::ThermalIntegrator::implicit_euler}) {
    const double e1 = error_at(integ, tau / 50, tau), e2 = error_at(integ, tau / 100, tau);
    INFO("errors " << e1 << " K and " << e2 << " K on a 36.8 K difference");
    // Leading error of either Euler at t = tau: dt / (2 tau) = 1 % of the difference; allow 1.1 %.
    CHECK(std::abs(e1) < 0.011 * 100.0 * std::exp(-1.0));
    CHECK_THAT(e1 / e2, WithinAbs(2.0, 0.05));              // first order
    CHECK(e1 * (integ == core::ThermalIntegrator::explicit_euler ? 1.0 : -1.0) < 0.0);  // decays too fast / slow
  }
}

TEST_CASE("heat: a chain between two held temperatures carries the series-conductance flux", "[heat]") {
  // 5 particles in a column between a lower wall disk at 400 K and an upper one at 300 K, all bonded.
  const int n = 5;
  test::SceneSpec spec;
  for (int k = 0; k < n; ++k) spec.particles.push_back({0.0, (2 * k + 2) * r, r});
  test::WallSpec lower, upper;
  lower.disks = {{0.0, 0.0, r}};
  upper.disks = {{0.0, (2 * n + 2) * r, r}};
  lower.law = upper.law = spec.sample_law = test::paper_czm();
  spec.walls = {lower, upper};
  spec.h = 10.0;  // s: implicit, far beyond the explicit bound, to reach the steady state
  core::ThermalSettings t = heat(core::ThermalIntegrator::implicit_euler, 2.0);
  t.wall_T = {400.0, 300.0};
  Scene s;
  s.build(spec, t);
  REQUIRE(s.state.bonds.size() == n + 1);
  s.run(200);
  const double H = std::numbers::pi * k_th * depth / 2.0;
  const double flux = 100.0 / ((n + 1) / H);  // W
  const auto& T = s.state.heat.T;
  for (int k = 0; k < n; ++k) CHECK_THAT(T[k], WithinAbs(400.0 - 100.0 * (k + 1) / (n + 1), 1e-9));
  // Steady: what the hot disk gives equals what the cold one takes, per step.
  const double Q0 = s.state.heat.Q_out;
  s.run(1);
  CHECK_THAT(s.state.heat.Q_out - Q0, WithinAbs(0.0, 1e-9 * flux * spec.h));
  CHECK(std::abs(core::heat_residual(s.scene, s.state.heat)) < 1e-9);
}

TEST_CASE("heat: on a square lattice with nu = 4 the network is the 5-point finite-difference scheme", "[heat]") {
  const int nx = 7, ny = 6;
  test::SceneSpec spec;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) spec.particles.push_back({2 * r * i, 2 * r * j, r});
  }
  spec.sample_law = test::paper_czm();
  const double alpha = k_th / (rho * c_heat), dx = 2 * r;
  spec.h = 0.2 * dx * dx / alpha;  // below the 5-point bound dx^2 / (4 alpha)
  Scene s;
  s.build(spec, heat(core::ThermalIntegrator::explicit_euler, 4.0));
  REQUIRE(s.state.bonds.size() == static_cast<std::size_t>((nx - 1) * ny + nx * (ny - 1)));
  auto& T = s.state.heat.T;
  for (std::size_t d = 0; d < T.size(); ++d) T[d] = 300.0 + 50.0 * std::sin(1.3 * d) + 7.0 * (d % 5);
  std::vector<double> fd(T.size());
  auto at = [&](int i, int j) { return T[static_cast<std::size_t>(j * nx + i)]; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      double lap = 0.0;  // insulated edges: a missing neighbour contributes nothing
      if (i > 0) lap += at(i - 1, j) - at(i, j);
      if (i < nx - 1) lap += at(i + 1, j) - at(i, j);
      if (j > 0) lap += at(i, j - 1) - at(i, j);
      if (j < ny - 1) lap += at(i, j + 1) - at(i, j);
      fd[static_cast<std::size_t>(j * nx + i)] = at(i, j) + spec.h * alpha / (dx * dx) * lap;
    }
  }
  s.run(1);
  for (std::size_t d = 0; d < T.size(); ++d) CHECK_THAT(T[d], WithinAbs(fd[d], 1e-12 * 300.0));
}

TEST_CASE("heat: an adiabatic impact stores exactly the heat it generates, the energy the mechanics dissipated",
          "[heat]") {
  // Two frictionless disks meet head on at 1 m/s each; the inelastic shock dissipates m v^2 / 2 ... all of
  // the kinetic energy of the relative motion: m_red v_rel^2 / 2 with m_red = m / 2, v_rel = 2 m/s.
  test::SceneSpec spec;
  spec.particles = {{-1.001 * r, 0.0, r, 1.0, 0.0, 0.0}, {1.001 * r, 0.0, r, -1.0, 0.0, 0.0}};
  spec.h = 1e-6;
  Scene s;
  s.build(spec, heat(core::ThermalIntegrator::explicit_euler), true);
  s.ws.track_energy = true;
  s.scene.thermal.every = 7;
  s.run(100);
  const double m = rho * std::numbers::pi * r * r * depth;
  CHECK_THAT(s.state.heat.Q_gen, WithinRel(0.5 * (m / 2) * 4.0, 1e-9));
  CHECK_THAT(s.state.heat.Q_gen, WithinRel(s.state.energy.D_contact, 1e-13));  // psi = 1
  INFO("heat residual " << core::heat_residual(s.scene, s.state.heat) << ", Q_gen " << s.state.heat.Q_gen << " J");
  // Round-off of T itself: a 3e-4 K rise on 300 K is resolved to 1e-10 of the rise.
  CHECK(std::abs(core::heat_residual(s.scene, s.state.heat)) < 1e-9);
}

TEST_CASE("heat: an explicit step beyond the bound is sub-cycled, or the run stops with thermal_bound", "[heat]") {
  test::SceneSpec spec;
  spec.particles = {{0.0, 0.0, r}, {2 * r, 0.0, r}};
  spec.sample_law = test::paper_czm();
  const double H = std::numbers::pi * k_th * depth;  // nu = 1
  const double bound = C_disk / H;
  spec.h = 5.5 * bound;
  core::ThermalSettings t = heat(core::ThermalIntegrator::explicit_euler, 1.0);
  Scene s;
  s.build(spec, t);
  s.state.heat.T = {400.0, 300.0};
  s.run(1);
  CHECK_THAT(s.state.heat.dt_bound, WithinRel(bound, 1e-12));
  CHECK(s.state.heat.substeps == 7);  // ceil(5.5 / 0.9)
  // Stable: each sub-step multiplies the difference by 1 - 2 H ds / C = 1 - 2 (5.5 / 7) = -0.571.
  CHECK_THAT(s.state.heat.T[0] - s.state.heat.T[1], WithinRel(100.0 * std::pow(1.0 - 2.0 * 5.5 / 7.0, 7), 1e-9));
  s.scene.thermal.max_substeps = 6;
  CHECK(core::step(s.scene, s.state, s.ws) == core::StepStatus::thermal_bound);
}

TEST_CASE("heat: a boundary domain cooling a hot wall matches the semi-infinite erfc solution", "[heat]") {
  // The lower wall (20 disks, periodic) held at T1 = 400 K over a domain at T0 = 300 K, 100 mm deep (far
  // edge out of reach); one particle far above, alone. T(y, t) = T0 + (T1 - T0) erfc(y / (2 sqrt(alpha t)))
  // below the wall's centre line, and the heat taken is 2 (T1 - T0) k L_z L sqrt(t / (pi alpha)).
  const int n = 20;
  const double L = 2 * r * n, dy0 = 0.5 * r, T1 = 400.0;
  test::SceneSpec spec;
  spec.particles = {{0.5 * L, 50 * r, r}};
  test::WallSpec lower;
  lower.name = "lower";
  for (int i = 0; i < n; ++i) lower.disks.push_back({(2 * i + 1) * r, 0.0, r});
  spec.walls = {lower};
  spec.period_x = L;
  spec.h = 5e-3;  // s, implicit
  core::ThermalSettings t = heat(core::ThermalIntegrator::implicit_euler);
  t.wall_T = {T1};
  t.domains = true;
  t.domain_height = 200 * dy0;
  t.domain_first_dy = dy0;
  t.domain_growth = 1.0;
  Scene s;
  s.build(spec, t);
  const auto& th = s.state.heat;
  const core::ThermalNetwork& net = s.scene.heat;
  REQUIRE(net.domains.size() == 1);
  const core::ThermalDomain& dom = net.domains[0];
  REQUIRE(dom.nx == n);
  REQUIRE(dom.ny == 200);
  const double t_end = 6.0;  // s: diffusion length sqrt(alpha t) = 4.8 mm, 9.6 rows; the far edge is 100 mm away
  s.run(static_cast<int>(std::lround(t_end / spec.h)));
  const double alpha = k_th / (rho * c_heat);
  double worst = 0.0, stored = 0.0;
  for (int j = 0; j < dom.ny; ++j) {
    const double y = (j + 0.5) * dy0;
    const double exact = 300.0 + (T1 - 300.0) * std::erfc(y / (2.0 * std::sqrt(alpha * t_end)));
    for (int i = 0; i < dom.nx; ++i) {
      const double T = th.T[static_cast<std::size_t>(dom.first + j * dom.nx + i)];
      worst = std::max(worst, std::abs(T - exact));
      stored += net.C[static_cast<std::size_t>(dom.first + j * dom.nx + i)] * (T - 300.0);
    }
  }
  INFO("largest error " << worst << " K");
  CHECK(worst < 0.5);  // 0.5 % of the 100 K step
  const double taken = 2.0 * (T1 - 300.0) * k_th * depth * L * std::sqrt(t_end / (std::numbers::pi * alpha));
  CHECK_THAT(stored, WithinRel(taken, 0.01));
  CHECK_THAT(-th.Q_out, WithinRel(stored, 1e-9));  // what the held wall gave, nothing at the far edge yet
  CHECK(std::abs(core::heat_residual(s.scene, th)) < 1e-9);
  CHECK(th.T[0] == 300.0);  // the lone particle is not linked to anything
}
