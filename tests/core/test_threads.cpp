// The thread team and the parallel Gauss-Seidel sweep: a sweep split over threads is the serial sweep.
#include <catch2/catch.hpp>

#include <atomic>
#include <vector>

#include "bench/cell_scene.hpp"
#include "core/team.hpp"
#include "core/thermal.hpp"

using namespace tribo;

TEST_CASE("team: every member runs the job, and no member passes a barrier before all reach it", "[threads]") {
  for (int size : {1, 2, 3}) {
    core::Team team(size);
    constexpr int phases = 2000;
    std::vector<std::atomic<int>> done(static_cast<std::size_t>(size));  // phases each member finished
    std::atomic<int> violations{0};
    team.run([&](int rank) {
      for (int p = 0; p < phases; ++p) {
        done[static_cast<std::size_t>(rank)].store(p + 1);
        if (size > 1) team.barrier();
        // Past the barrier, every member has finished phase p.
        for (int m = 0; m < size; ++m) {
          if (done[static_cast<std::size_t>(m)].load() < p + 1) violations.fetch_add(1);
        }
        if (size > 1) team.barrier();
      }
    });
    INFO("team of " << size);
    CHECK(violations.load() == 0);
    for (const std::atomic<int>& d : done) CHECK(d.load() == phases);
  }
}

TEST_CASE("nlgs: steps solved by a team of two or three threads are the serial steps, bit for bit", "[threads][nlgs]") {
  // A bonded, sheared, frictional cell of 1199 disks (the paper's laws: CZM bonds, cohesion on the lower
  // wall), solved serially and by two and three threads from the same state, the team used however small the step.
  // Each iteration: plain, Anderson and NNCG (their passes between sweeps are split too).
  const auto accel = GENERATE(core::Acceleration::anderson, core::Acceleration::none, core::Acceleration::nncg);
  bench::Cell serial;
  bench::make_cell(serial, 0.3, 0, 1199, 1.4e-3, true);  // (a count no band divides)
  serial.scene.solver.acceleration = accel;
  INFO("acceleration " << static_cast<int>(accel));
  if (accel != core::Acceleration::none) serial.scene.solver.relaxation = 1.0;
  // With heat (the bonds' damage and the contacts' dissipation deposited on the disks, in record order).
  serial.scene.thermal.enabled = true;
  serial.scene.thermal.every = 10;
  core::init_thermal(serial.scene, serial.state);
  const int threads = GENERATE(2, 3);
  INFO("threads " << threads);
  // Bands of 128 particles (8 on this sample; a step's plan depends on the records alone, so the serial run
  // needs them too).
  serial.ws.plan.min_band_particles = 128;
  bench::Cell threaded = serial;
  core::Team team(threads);
  threaded.ws.team = &team;
  threaded.ws.parallel_from = 0;
  std::size_t other_bond_groups = 0, other_contact_groups = 0, waits = 0;
  int damage_passes = 0;
  for (int k = 0; k < 60; ++k) {
    REQUIRE(core::step(serial.scene, serial.state, serial.ws) == core::StepStatus::ok);
    REQUIRE(core::step(threaded.scene, threaded.state, threaded.ws) == core::StepStatus::ok);
    REQUIRE(threaded.ws.stats.sweeps == serial.ws.stats.sweeps);
    REQUIRE(threaded.ws.stats.damage_passes == serial.ws.stats.damage_passes);
    INFO("step " << k << " sweeps " << serial.ws.stats.sweeps << " checks " << serial.ws.stats.checks << " rebuilt " << serial.ws.stats.rebuilt);
    REQUIRE(threaded.state.bonds.R_n == serial.state.bonds.R_n);
    REQUIRE(threaded.state.contacts.cand_R_n == serial.state.contacts.cand_R_n);
    REQUIRE(threaded.state.x == serial.state.x);
    damage_passes += serial.ws.stats.damage_passes;
    for (const auto& g : threaded.ws.plan.groups()) {
      other_bond_groups += g.owner > 0 && g.bond_end > g.bond_begin ? 1 : 0;
      other_contact_groups += g.owner > 0 && g.contact_end > g.contact_begin ? 1 : 0;
      waits += g.before.size() + g.after.size();
    }
  }
  // The split was real: members other than the first swept bonds and contacts, and waited for each other.
  CHECK(serial.ws.plan.bands == 8);
  CHECK(threaded.ws.plan.members == threads);
  CHECK(other_bond_groups > 0);
  CHECK(other_contact_groups > 0);
  CHECK(waits > 0);
  CHECK(serial.state.bonds.size() > 1000);
  CHECK(serial.ws.stats.sweeps > 10);
  CHECK(damage_passes > 0);  // the bonds damaged: the damage updates ran split too
  CHECK(threaded.state.heat.T == serial.state.heat.T);
  CHECK(threaded.state.bonds.damage_dissipated == serial.state.bonds.damage_dissipated);
  CHECK(threaded.state.contacts.cand_deficit == serial.state.contacts.cand_deficit);
  CHECK(threaded.state.bonds.deficit == serial.state.bonds.deficit);
  CHECK(threaded.state.energy == serial.state.energy);
  // The same state, to the last bit.
  CHECK(threaded.state.x == serial.state.x);
  CHECK(threaded.state.y == serial.state.y);
  CHECK(threaded.state.phi == serial.state.phi);
  bool same_v = true;
  for (std::size_t b = 0; b < serial.state.v.size(); ++b) {
    const auto& p = serial.state.v[b];
    const auto& q = threaded.state.v[b];
    same_v = same_v && p.vx == q.vx && p.vy == q.vy && p.omega == q.omega;
  }
  CHECK(same_v);
  CHECK(threaded.state.contacts.cand_R_n == serial.state.contacts.cand_R_n);
  CHECK(threaded.state.bonds.R_n == serial.state.bonds.R_n);
  CHECK(threaded.state.bonds.beta == serial.state.bonds.beta);
  CHECK(threaded.ws.stats.residual == serial.ws.stats.residual);
}
