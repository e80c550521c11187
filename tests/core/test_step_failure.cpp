// A failed step leaves the state at t_n: every failure (the sweep cap as an error, a runaway, a non-finite
// velocity) is found before the state is written, whatever the step had done to its workspace (a rebuilt
// Verlet list, the damage, the heat of its dissipation).
#include <catch2/catch.hpp>

#include <limits>

#include "bench/cell_scene.hpp"
#include "core/thermal.hpp"
#include "fp_traps.hpp"

using namespace tribo;

namespace {

// The bonded, sheared 1200-disk cell with heat, stepped until its bonds damage and its list was rebuilt.
bench::Cell damaging_cell() {
  bench::Cell cell;
  bench::make_cell(cell, 0.3, 0, 1200, 1.4e-3, true);
  cell.scene.thermal.enabled = true;
  cell.scene.thermal.every = 1;
  core::init_thermal(cell.scene, cell.state);
  for (int k = 0; k < 30; ++k) REQUIRE(core::step(cell.scene, cell.state, cell.ws) == core::StepStatus::ok);
  return cell;
}

}  // namespace

TEST_CASE("step: a failed step leaves the state at t_n, every field, with a rebuilt list, damage and heat",
          "[step][faults]") {
  bench::Cell cell = damaging_cell();
  REQUIRE(cell.state.bonds.size() > 1000);
  REQUIRE(cell.state.heat.enabled());
  // The failing step rebuilds its Verlet list (the list marked stale).
  auto stale = [&] { cell.state.contacts.valid = false; };
  SECTION("the sweep cap as an error") {
    cell.scene.solver.max_sweeps = 2;
    cell.scene.solver.cap_is_error = true;
    stale();
    const core::State before = cell.state;
    CHECK(core::step(cell.scene, cell.state, cell.ws) == core::StepStatus::sweep_cap);
    CHECK(cell.ws.stats.rebuilt);
    CHECK(cell.ws.stats.sweeps == 2);
    CHECK(cell.ws.contacts.size() > 0);  // the step had contacts and impulses to store: it did not
    CHECK(cell.state == before);
  }
  SECTION("a runaway sample") {
    // A body force of 1e12 m/s^2 along x: 1e4 m/s in one step, ten times the runaway speed 0.5 r / h.
    stale();
    cell.scene.gravity_x = 1e12;
    const core::State before = cell.state;
    CHECK(core::step(cell.scene, cell.state, cell.ws) == core::StepStatus::runaway);
    CHECK(cell.ws.stats.rebuilt);
    CHECK(cell.state == before);
  }
  SECTION("a non-finite velocity") {
    stale();
    cell.scene.gravity_y = std::numeric_limits<double>::infinity();
    const core::State before = cell.state;
    {
      const test::FpTrapsOff off;  // (the infinite body force would raise SIGFPE in the tests)
      CHECK(core::step(cell.scene, cell.state, cell.ws) == core::StepStatus::non_finite);
    }
    CHECK(cell.state == before);
  }
  // A good step after: the state moves (the comparison can fail).
  SECTION("a good step changes the state") {
    const core::State before = cell.state;
    REQUIRE(core::step(cell.scene, cell.state, cell.ws) == core::StepStatus::ok);
    CHECK_FALSE(cell.state == before);
    CHECK(cell.state.step == before.step + 1);
  }
}
