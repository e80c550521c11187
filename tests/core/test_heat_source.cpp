// The heat source (docs/model.md §5) against closed forms: each interaction's dissipation at U_mid, deposited
// half on each disk with the interaction's carried deficit, never negative; the cohesion's pull stored (E_coh),
// not heat.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>

#include "core/measure.hpp"
#include "support/heat_scene.hpp"

using namespace tribo;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double r = test::heat_r;
const double m = test::heat_rho * std::numbers::pi * r * r * test::heat_depth;  // kg, a disk of radius r
const double C_disk = m * test::heat_c;                                          // J/K

// Steps the scene, holding after every step: Q_gen never falls, no disk below T0, Q_gen = psi (D_contact + D_damage -
// D_deferred - D_unrepaid) (psi = 1). Returns the largest carried deficit seen (<= 0; at contacts at rest, the
// round-off of their powers, about 1e-16 of the heat).
double run_watched(test::HeatScene& s, int steps) {
  double worst = 0.0, last = s.state.heat.Q_gen;
  for (int k = 0; k < steps; ++k) {
    REQUIRE(core::step(s.scene, s.state, s.ws) == core::StepStatus::ok);
    const double Q = s.state.heat.Q_gen, deferred = core::heat_deficit(s.state);
    REQUIRE(Q >= last);
    last = Q;
    worst = std::min(worst, deferred);
    const double T_min = *std::min_element(s.state.heat.T.begin(), s.state.heat.T.end());
    REQUIRE(T_min >= s.scene.thermal.T0 - 1e-12);
    const double dissipated = s.state.energy.D_contact + s.state.bonds.damage_dissipated;
    REQUIRE_THAT(Q, WithinAbs(dissipated - deferred - s.state.heat.deficit_lost, 1e-12 * std::max(Q, 1e-30)));
  }
  return worst;
}

test::HeatScene built(test::SceneSpec& spec) {
  test::HeatScene s;
  spec.solver.tol = 1e-12;
  spec.solver.max_sweeps = 10000;
  s.build(spec, test::heat_settings(core::ThermalIntegrator::explicit_euler), true);
  s.ws.track_energy = true;
  return s;
}

}  // namespace

TEST_CASE("heat source: a head-on impact heats each disk by half of (1 - e^2) m* U0^2 / 2", "[heat][energy]") {
  // Two frictionless disks meet at U0 = 2 m/s; m* = m / 2. Newton's law U+ = -e U- leaves (1 - e^2) of the
  // relative kinetic energy as heat, the inelastic shock (e = 0) all of it.
  const double e = GENERATE(0.0, 0.5);
  test::SceneSpec spec;
  spec.particles = {{-1.001 * r, 0.0, r, 1.0, 0.0, 0.0}, {1.001 * r, 0.0, r, -1.0, 0.0, 0.0}};
  spec.sample_law.e = e;
  spec.h = 1e-6;
  test::HeatScene s = built(spec);
  CHECK(run_watched(s, 100) == 0.0);  // no step handed energy back
  const double Q = (1.0 - e * e) * 0.5 * (m / 2) * 4.0;
  INFO("e = " << e);
  CHECK_THAT(s.state.heat.Q_gen, WithinRel(Q, 1e-9));
  CHECK_THAT(s.state.heat.T[0] - 300.0, WithinRel(0.5 * Q / C_disk, 1e-9));  // half on each
  CHECK_THAT(s.state.heat.T[1] - 300.0, WithinRel(0.5 * Q / C_disk, 1e-9));
}

TEST_CASE("heat source: a disk sliding on a floor heats mu N U_mid h a step, m V^2 / 6 until it rolls",
          "[heat][energy]") {
  // A disk launched at V without spin on a fixed floor (a disk of 100 m) under gravity: each step the
  // normal impulse is N h = m g h and friction mu N h slows the slip by 3 mu g h (1/m + r^2/I = 3/m), so the
  // step's heat is mu m g h (V - 3 mu g h (k - 1/2)). Rolling starts at v = 2 V / 3; the heat is then the
  // kinetic energy lost, m V^2 / 6.
  const double V = 0.1, g = 9.81, mu = 0.5, h = 1e-4;
  test::SceneSpec spec;
  spec.particles.push_back({0.0, r, r, V, 0.0, 0.0});
  test::WallSpec floor;
  floor.disks.push_back({0.0, -100.0, 100.0});
  floor.law.mu = mu;
  spec.walls.push_back(floor);
  spec.gy = -g;
  spec.h = h;
  test::HeatScene s = built(spec);
  const int sliding = static_cast<int>(V / (3 * mu * g * h));  // 67 steps; checked while the slip is above V / 2
  for (int k = 1; k <= sliding / 2; ++k) {
    const double before = s.state.heat.Q_gen;
    REQUIRE(run_watched(s, 1) == 0.0);
    INFO("step " << k << ": " << std::setprecision(12) << s.state.heat.Q_gen - before << " J, expected "
                   << mu * m * g * h * (V - 3 * mu * g * h * (k - 0.5)) << " J");
    // (the floor's curvature, V^2 / (g R) = 1e-5, lightens the normal impulse by as much)
    REQUIRE_THAT(s.state.heat.Q_gen - before, WithinRel(mu * m * g * h * (V - 3 * mu * g * h * (k - 0.5)), 1e-4));
  }
  const double owed = run_watched(s, 200);
  INFO("deficit " << owed << " J, heat " << s.state.heat.Q_gen << " J");
  CHECK(owed > -1e-9 * m * V * V / 6);  // (rolling down the curved floor hands back 1e-10 of the heat)
  CHECK_THAT(s.state.heat.Q_gen, WithinRel(m * V * V / 6, 1e-4));
  CHECK_THAT(s.state.v[0].vx, WithinRel(2 * V / 3, 1e-4));
}

TEST_CASE("heat source: a column at rest under its weight for 10^4 steps makes no heat", "[heat][energy]") {
  // Three disks stacked on a fixed floor under gravity, at rest and touching from the start: the contacts
  // carry the weight and nothing moves, so nothing dissipates; T stays T0 (a 1 nm fall of one disk would
  // heat it by m g 1e-9 / C = 7e-12 K).
  test::SceneSpec spec;
  for (int k = 0; k < 3; ++k) spec.particles.push_back({0.0, (2 * k + 1) * r, r});
  test::WallSpec floor;
  floor.disks.push_back({0.0, -100.0, 100.0});
  floor.law.mu = 0.3;
  spec.walls.push_back(floor);
  spec.sample_law.mu = 0.3;
  spec.gy = -9.81;
  spec.h = 1e-5;
  test::HeatScene s = built(spec);
  run_watched(s, 10000);
  const double dT = *std::max_element(s.state.heat.T.begin(), s.state.heat.T.end()) - 300.0;
  INFO("Q_gen " << s.state.heat.Q_gen << " J, dT " << dT << " K");
  CHECK(s.state.heat.Q_gen < 1e-6 * m * 9.81 * 1e-9);
  CHECK(dT < 1e-15);
}

TEST_CASE("heat source: a contact pushed while it separates defers its negative dissipation and repays it",
          "[heat][energy]") {
  // A stack on a floor, all touching: A falls away from B at 5 mm/s while C hits B from above at 0.5 m/s. In
  // the first step C drives B into A, which the floor stops: the A-B contact, opening at t_n, takes a pushing
  // impulse and hands energy back (-R . U_mid < 0); B-C's heat is deposited, A-B's negative share carried.
  // Then B and C are set sliding at 0.5 m/s on A: A-B's friction under their weight dissipates, repaying the
  // deficit before A-B heats again; in the end the heat is the mechanical dissipation exactly.
  const double g = 100.0, u = 0.005, V = 0.5;
  test::SceneSpec spec;
  spec.particles = {{0.0, 1.00001 * r, r, 0.0, -u, 0.0}, {0.0, 3.00001 * r, r}, {0.0, 5.00001 * r, r, 0.0, -V, 0.0}};
  test::WallSpec floor;
  floor.disks.push_back({0.0, -100.0, 100.0});
  floor.law.mu = 0.3;
  spec.walls.push_back(floor);
  spec.sample_law.mu = 0.3;
  spec.gy = -g;
  spec.h = 1e-6;
  test::HeatScene s = built(spec);
  const double K0 = core::kinetic_energy(s.scene, s.state);
  REQUIRE(run_watched(s, 1) < 0.0);  // A-B handed energy back in the first step
  const double owed = core::heat_deficit(s.state);
  const double lost = K0 - core::kinetic_energy(s.scene, s.state) + s.state.energy.W_gravity;
  INFO("deficit after the first step " << owed << " J, kinetic energy lost " << lost << " J");
  CHECK(s.state.heat.Q_gen > lost);  // heat deposited ahead of the dissipation
  CHECK_THAT(s.state.heat.Q_gen + owed, WithinRel(lost, 1e-9));
  s.state.v[1].vx = s.state.v[2].vx = 0.5;
  int k = 0;
  // (repaid: what is left is the round-off of the contacts at rest, which may hand back 1e-25 J)
  for (; k < 2000 && core::heat_deficit(s.state) < 1e-9 * owed; ++k) run_watched(s, 1);
  INFO("repaid after " << k << " steps of sliding");
  CHECK(k < 100);
  CHECK(core::heat_deficit(s.state) >= 1e-9 * owed);
  run_watched(s, 200);
  // (what stays is the round-off of the contacts at rest)
  CHECK(std::abs(s.state.heat.deficit_lost + core::heat_deficit(s.state)) < 1e-12 * s.state.heat.Q_gen);
  CHECK_THAT(s.state.heat.Q_gen, WithinRel(s.state.energy.D_contact, 1e-12));
}

TEST_CASE("heat source: cohesive capture heats gamma g0 at the impact, and pulled out past d_w, E_coh rises by gamma d_w",
          "[heat][energy][cohesion]") {
  // Two disks at rest at g0 = d_w / 2 under the cohesive law: the constant pull gamma draws them in (E_coh
  // falls by gamma g0, the kinetic energy rises by as much, nothing is heat: rho = 0 while the gap is open)
  // and the inelastic impact turns it into heat: gamma g0, half on each disk. Then kicked apart at U with
  // m* U^2 / 2 = 4 gamma d_w: the pull works against them until the gap passes d_w, E_coh rises by gamma d_w
  // (up to the last step's travel, h U), and no heat is made.
  const double gamma = 0.01, d_w = 1e-5, g0 = 0.5 * d_w, h = 1e-6;
  test::SceneSpec spec;
  spec.particles = {{-r - 0.5 * g0, 0.0, r}, {r + 0.5 * g0, 0.0, r}};
  spec.sample_law.kind = core::LawKind::cohesive;
  spec.sample_law.gamma = gamma;
  spec.sample_law.d_w = d_w;
  spec.alert = 4 * d_w;
  spec.h = h;
  test::HeatScene s = built(spec);
  const double worst = run_watched(s, 400);
  CHECK(worst > -1e-12 * gamma * g0);  // no step handed energy back (the captured pair at rest: round-off)
  INFO("Q_gen " << s.state.heat.Q_gen << " J, E_coh " << s.state.energy.E_coh << " J");
  CHECK_THAT(s.state.heat.Q_gen, WithinRel(gamma * g0, 1e-9));
  CHECK_THAT(s.state.energy.E_coh, WithinRel(-gamma * g0, 1e-9));
  CHECK_THAT(s.state.heat.T[0], WithinRel(s.state.heat.T[1], 1e-15));
  CHECK(std::abs(s.state.v[0].vx) < 1e-9);  // captured, at rest

  const double U = std::sqrt(8 * gamma * d_w / (m / 2)), Q = s.state.heat.Q_gen, E = s.state.energy.E_coh;
  s.state.v[0].vx = -0.5 * U;
  s.state.v[1].vx = 0.5 * U;
  CHECK(run_watched(s, 100) > -1e-12 * gamma * g0);
  const double gap = s.state.x[1] - s.state.x[0] - 2 * r;
  INFO("gap " << gap << " m, E_coh rose by " << s.state.energy.E_coh - E << " J");
  REQUIRE(gap > d_w);
  CHECK_THAT(s.state.heat.Q_gen, WithinRel(Q, 1e-12));
  CHECK(s.state.energy.E_coh - E >= gamma * d_w * (1 - 1e-9));
  CHECK(s.state.energy.E_coh - E <= gamma * (d_w + h * U));
}

TEST_CASE("heat source: an elastic bond vibrating below its strength makes no heat", "[heat][energy][czm]") {
  // A disk bonded beside a fixed wall disk, launched tangentially at 0.05 m/s: the tangential spring swings it
  // back and forth (the normal one follows the pair's turning), far below the strength (w raised). Nothing
  // dissipates: no heat beyond round-off of the bond's energy.
  core::Law law = test::paper_czm();
  law.w = 1e9;
  test::SceneSpec spec;
  spec.particles.push_back({2 * r, 0.0, r, 0.0, 0.05, 0.0});
  test::WallSpec wall;
  wall.disks.push_back({0.0, 0.0, r});
  wall.law = law;
  spec.walls.push_back(wall);
  spec.h = 1e-8;
  test::HeatScene s = built(spec);
  REQUIRE(s.state.bonds.size() == 1);
  double E_max = 0.0;
  for (int k = 0; k < 20; ++k) {
    run_watched(s, 100);
    E_max = std::max(E_max, core::stored_energy(s.scene, s.state.bonds));
  }
  INFO("Q_gen " << s.state.heat.Q_gen << " J, the bond's largest energy " << E_max << " J");
  CHECK(E_max > 0.1 * 0.5 * m * 0.05 * 0.05);  // it vibrated
  CHECK(s.state.heat.Q_gen < 1e-9 * E_max);
}
