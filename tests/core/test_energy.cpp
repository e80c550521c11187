// The mechanical energy budget (docs/model.md §8): exact to round-off for impacts and friction (the Moreau-Jean
// identity Delta E_kin = v_mid . M Delta v), and within the implicit spring's discretization for bonds.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/bonds.hpp"
#include "core/measure.hpp"
#include "core/step.hpp"
#include "support/heat_scene.hpp"

using namespace tribo;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Defect of the balance W_walls + W_gravity + E_regap = dE_kin + dE_stored + D_damage + D_contact + E_coh, J.
double defect(const core::Scene& scene, const core::State& state, double E_kin0, double E_stored0) {
  const core::EnergyBudget& e = state.energy;
  const double dE = core::kinetic_energy(scene, state) - E_kin0;
  const double dS = core::stored_energy(scene, state.bonds) - E_stored0;
  return e.W_walls + e.W_gravity + state.bonds.regap_energy -
         (dE + dS + state.bonds.damage_dissipated + e.D_contact + e.E_coh);
}

// Two bonded disks of the paper's size (r = 0.019 mm, rho = 1750 kg/m^3) spinning about their centre at
// 0.5 m/s each, the bond 100 times the paper's stiffness and never damaged: omega h = 2.2 at h = 10 ns.
void spinning_pair(double h, double bond_theta, core::Scene& scene, core::State& state) {
  core::Law law = test::paper_czm();
  law.C_n = law.C_t = 1e16;
  law.w = 1e9;  // no damage
  const double r = 1.9e-5;
  test::SceneSpec spec;
  spec.sample_law = law;
  spec.rho = 1750;
  spec.particles.push_back({0.0, 0.0, r, 0.0, -0.5, 0.0});
  spec.particles.push_back({2 * r, 0.0, r, 0.0, 0.5, 0.0});
  spec.h = h;
  spec.bond_theta = bond_theta;
  spec.solver.tol = 1e-13;
  spec.solver.max_sweeps = 10000;
  test::build(spec, scene, state);
}

}  // namespace

TEST_CASE("energy: an inelastic impact dissipates exactly the kinetic energy it removes", "[energy]") {
  const double r = 1e-3;
  test::SceneSpec spec;
  spec.particles.push_back({0.0, 0.0, r, 1.0, 0.2, 3.0});
  spec.particles.push_back({2.5 * r, 0.3 * r, 1.2 * r, -0.5, 0.0, -1.0});
  spec.sample_law.mu = 0.4;
  spec.h = 1e-5;
  spec.solver.tol = 1e-12;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  core::Workspace ws;
  ws.track_energy = true;
  const double E0 = core::kinetic_energy(scene, state);
  for (int k = 0; k < 100; ++k) REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  const double E1 = core::kinetic_energy(scene, state);
  INFO("kinetic energy " << E0 << " -> " << E1 << " J, dissipated " << state.energy.D_contact << " J");
  CHECK(E1 < 0.9 * E0);  // the impact happened and dissipated
  CHECK(state.energy.D_contact > 0.0);
  CHECK_THAT(defect(scene, state, E0, 0.0), WithinAbs(0.0, 1e-12 * E0));
}

TEST_CASE("energy: a disk sliding down an incline: gravity's work = kinetic energy + friction", "[energy]") {
  const double r = 1e-3, g = 9.81, angle = M_PI / 6;
  test::SceneSpec spec;
  spec.particles.push_back({0.0, r, r});
  test::WallSpec floor;
  floor.disks.push_back({0.0, -100.0, 100.0});
  floor.law.mu = 0.1;  // slides (tan 30 > 3 mu)
  spec.walls.push_back(floor);
  spec.gx = g * std::sin(angle);
  spec.gy = -g * std::cos(angle);
  spec.h = 1e-4;
  spec.solver.tol = 1e-12;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  core::Workspace ws;
  ws.track_energy = true;
  for (int k = 0; k < 500; ++k) REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  const double E = core::kinetic_energy(scene, state);
  CHECK(state.energy.W_gravity > 0.0);
  CHECK(state.energy.D_contact > 0.1 * state.energy.W_gravity);  // friction took its share
  CHECK(state.energy.W_walls == 0.0);                            // a fixed floor does no work
  CHECK_THAT(defect(scene, state, 0.0, 0.0), WithinAbs(0.0, 1e-12 * E));
}

TEST_CASE("energy: a bond pulled to rupture by a moving wall: the walls' work is stored, then dissipated",
          "[energy][czm][heat]") {
  // With heat: the bond's damage release and, at the break, its stored energy heat its two disks, never
  // negatively, the heat the damage dissipated plus the contacts' (docs/model.md §5).
  const bool heat = GENERATE(false, true);
  const core::Law law = test::paper_czm();
  const double r = 1e-3, depth = 1e-3, w = law.w;
  // Lower wall disk (fixed), a particle, an upper wall disk moving up at 0.1 m/s: two bonds in series.
  test::SceneSpec spec;
  spec.particles.push_back({0.0, 2 * r, r});
  test::WallSpec lower, upper;
  lower.disks.push_back({0.0, 0.0, r});
  upper.disks.push_back({0.0, 4 * r, r});
  lower.law = law;
  upper.law = law;
  upper.dof[1] = {core::DofMode::velocity, 0.1};
  spec.walls = {lower, upper};
  spec.depth = depth;
  spec.h = 1e-8;
  spec.solver.tol = 1e-12;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  REQUIRE(state.bonds.size() == 2);
  if (heat) {
    scene.material.c = 1500.0;
    scene.material.k_th = 10.0;
    scene.thermal = test::heat_settings(core::ThermalIntegrator::explicit_euler);
    core::init_thermal(scene, state);
  }
  core::Workspace ws;
  ws.track_energy = true;
  const double wS = w * scene.bonds.S[0];
  double worst = 0.0, Q_last = 0.0;
  int k = 0;
  for (; k < 100000 && state.bonds.n_broken == 0; ++k) {
    REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
    worst = std::max(worst, std::abs(defect(scene, state, 0.0, 0.0)));
    if (heat) {
      REQUIRE(state.heat.Q_gen >= Q_last);
      Q_last = state.heat.Q_gen;
    }
  }
  INFO("steps " << k << ", walls' work " << state.energy.W_walls << " J, damage " << state.bonds.damage_dissipated
                << " J, worst defect " << worst << " J");
  REQUIRE(state.bonds.n_broken == 1);
  // One bond broke: all of its w S went to damage; the other softened a little past the peak before the
  // damage localized in the first, and then unloaded.
  const double beta_other = state.bonds.broken[0] ? state.bonds.beta[1] : state.bonds.beta[0];
  CHECK(beta_other < 1.0);
  CHECK(beta_other > 0.5);
  CHECK(state.bonds.damage_dissipated > 0.995 * wS);
  CHECK(state.bonds.damage_dissipated < 1.2 * wS);
  CHECK(worst < 0.01 * state.energy.W_walls);
  if (heat) {
    // All of it heat: the damage (w S of the broken bond, the stored energy at its break, the other's
    // softening) and the unilateral parts; no deficit left.
    INFO("Q_gen " << state.heat.Q_gen << " J, D_contact " << state.energy.D_contact << " J, deficit "
                  << core::heat_deficit(state) << " J");
    CHECK_THAT(state.heat.Q_gen, WithinRel(state.bonds.damage_dissipated + state.energy.D_contact -
                                               core::heat_deficit(state) - state.heat.deficit_lost, 1e-12));
    CHECK(state.heat.Q_gen > 0.995 * wS);
    CHECK(state.heat.Q_gen < 1.2 * wS);
    CHECK(std::abs(core::heat_deficit(state) + state.heat.deficit_lost) < 1e-3 * state.heat.Q_gen);
  }
}

TEST_CASE("energy: a stiff bonded pair spinning: the re-measured openings' energy (E_regap) closes the budget",
          "[energy][czm]") {
  // The spinning pair at the stress deck's omega h = 2.2 (decks/stress/stiff-czm.yaml) and at 0.22. The spin
  // stretches and shears the bond, which vibrates; nothing dissipates but the unilateral part's impacts.
  double regap[2] = {0.0, 0.0};
  int m = 0;
  for (double h : {1e-8, 1e-9}) {
    core::Scene scene;
    core::State state;
    spinning_pair(h, 0.5, scene, state);
    REQUIRE(state.bonds.size() == 1);
    core::Workspace ws;
    ws.track_energy = true;
    const double E0 = core::kinetic_energy(scene, state);
    double worst = 0.0;
    const int n = static_cast<int>(std::lround(2e-6 / h));
    for (int k = 0; k < n; ++k) {
      REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
      worst = std::max(worst, std::abs(defect(scene, state, E0, 0.0)));
    }
    INFO("h " << h << " s: E_regap " << state.bonds.regap_energy << " J, worst defect " << worst << " J of " << E0);
    CHECK(state.bonds.open_n[0] > 0.0);       // the spin keeps the bond stretched
    CHECK(worst < 1e-12 * E0);                // the budget, E_regap in it, closes to round-off
    CHECK(state.bonds.regap_energy < 0.0);    // re-measuring loses energy here
    regap[m++] = state.bonds.regap_energy;
  }
  // E_regap is a time-step error: third order here (one step's geometric error ~ h^3 ... over 1/h steps ~ h^2,
  // and the vibration's amplitude falls too).
  INFO("E_regap at 10 ns " << regap[0] << " J, at 1 ns " << regap[1] << " J");
  CHECK(std::abs(regap[1]) < 0.01 * std::abs(regap[0]));
}

TEST_CASE("energy: a damped bond spring (bond_theta = 1) closes the budget with its numerical damping, D_theta",
          "[energy][czm]") {
  // The spinning pair at omega h = 0.22 (h = 1 ns), its springs integrated by implicit Euler: their work
  // exceeds their energy change by what the scheme damps, BondSet::theta_dissipated.
  core::Scene scene;
  core::State state;
  spinning_pair(1e-9, 1.0, scene, state);
  core::Workspace ws;
  ws.track_energy = true;
  const double E0 = core::kinetic_energy(scene, state);
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
    worst = std::max(worst, std::abs(defect(scene, state, E0, 0.0) - state.bonds.theta_dissipated));
  }
  const double vib = core::stored_energy(scene, state.bonds);
  INFO("D_theta " << state.bonds.theta_dissipated << " J, stored " << vib << " J, worst defect " << worst << " J of " << E0);
  CHECK(state.bonds.theta_dissipated > 0.01 * E0);  // the scheme damps the vibration visibly ...
  CHECK(worst < 1e-12 * E0);                        // ... and D_theta is exactly what the budget missed
}
