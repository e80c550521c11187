// The checkpoint round trip: a state written and restored into the scene's initial state is the state, every
// field of it (core::State's ==), and the run's progress and prepared sample come back as written.
#include <catch2/catch.hpp>

#include <filesystem>

#include "bench/cell_scene.hpp"
#include "core/measure.hpp"
#include "core/thermal.hpp"
#include "io/checkpoint.hpp"

using namespace tribo;
namespace fs = std::filesystem;

namespace {

// The bonded, sheared, frictional 1200-disk cell with heat (boundary domains off), at t = 0.
bench::Cell initial_cell() {
  bench::Cell cell;
  bench::make_cell(cell, 0.3, 0, 1200, 1.4e-3, true);
  cell.scene.thermal.enabled = true;
  cell.scene.thermal.every = 3;  // (heat pending between two thermal steps at the checkpoint)
  core::init_thermal(cell.scene, cell.state);
  return cell;
}

}  // namespace

TEST_CASE("checkpoint: a state restored into the initial state is the state, every field", "[checkpoint]") {
  const fs::path dir = fs::path(TRIBO_BINARY_DIR) / "test_checkpoint";
  fs::remove_all(dir);
  fs::create_directories(dir);
  bench::Cell run = initial_cell();
  run.ws.track_energy = true;
  // 61 steps: the list rebuilt, bonds damaged, heat generated and conducted, one step of heat pending.
  for (int k = 0; k < 61; ++k) REQUIRE(core::step(run.scene, run.state, run.ws) == core::StepStatus::ok);
  REQUIRE(run.state.heat.since > 0);
  double damage = 0.0;
  for (const double b : run.state.bonds.beta) damage += 1.0 - b;
  REQUIRE(damage > 0.0);
  // Heat deficits carried (docs/model.md §5): written and read back with the rest.
  REQUIRE(core::heat_deficit(run.state) < 0.0);

  io::CheckpointInfo info;
  info.version = "test";
  info.deck.text = "time.h = 1e-08 s\n";
  info.deck.hash = 12345;
  info.progress.run_id = "0123456789abcdef";
  info.progress.series_rows = 41;
  info.progress.series_bytes = 9999;
  info.progress.series_hash = 0xfedcba9876543210ULL;
  info.progress.last_series = 40;
  info.progress.last_snap = 40;
  info.progress.snapshots = {{0.0, 1250, {{"x", false}, {"kind", true}}, true, 3, {{"R_n", false}, {"law", true}}},
                             {4e-7, 1250, {{"x", false}, {"kind", true}}, false, 0, {}}};
  info.progress.sweeps_total = 777;
  info.progress.max_sweeps = 55;
  info.progress.capped_steps = 1;
  info.progress.wall_s = 12.5;
  info.progress.segments = {"{\"first_step\": 0}"};
  io::PreparationSummary prep;
  prep.done = true;
  prep.at_rest = true;
  prep.steps = 31871;
  prep.t_end = 3.1871e-3;
  prep.h = 1e-7;
  prep.E_kin = 8.8e-15;
  prep.E_ref = 9.1e-5;
  prep.rest_fraction = 1e-10;
  prep.height_before = 1.2e-3;
  prep.height_after = 1.1747884316259546e-3;
  prep.mean_sweeps = 11.75;
  prep.capped_steps = 2;
  prep.wall_s = 12.5;
  prep.glued_lower = 50;
  prep.glued_upper = 55;
  info.progress.preparation = prep;
  core::PreparedSample sample;
  sample.particles = {{1e-4, 2e-4}, {3e-4, 4e-4}, {1e-5, 2e-5}};
  sample.width = 1.4e-3;
  sample.height = 1.3e-3;
  sample.walls[0] = {{0.0}, {0.0}, {1.9e-5}};
  info.prepared = sample;
  io::write_checkpoint(dir, run.scene, run.state, info);

  // Restored into the initial state of the same scene: the state of step 61, to the last bit.
  bench::Cell fresh = initial_cell();
  REQUIRE_FALSE(fresh.state == run.state);
  io::restore_state(dir / "checkpoint.h5", fresh.scene, fresh.state);
  fresh.state.contacts.generation = run.state.contacts.generation;  // (a cache key of the workspace, not saved)
  CHECK(fresh.state == run.state);
  // ... and it steps on as the run does.
  for (int k = 0; k < 5; ++k) {
    REQUIRE(core::step(run.scene, run.state, run.ws) == core::StepStatus::ok);
    REQUIRE(core::step(fresh.scene, fresh.state, fresh.ws) == core::StepStatus::ok);
  }
  fresh.state.contacts.generation = run.state.contacts.generation;
  CHECK(fresh.state == run.state);

  // The rest of the file: the progress (the snapshot index with its contact grids too) and the sample.
  const io::LoadedCheckpoint loaded = io::read_checkpoint(dir / "checkpoint.h5");
  CHECK(loaded.step == 61);
  CHECK(loaded.info.version == "test");
  CHECK(loaded.info.deck.hash == 12345);
  CHECK(loaded.info.deck.text == info.deck.text);
  CHECK(loaded.info.progress == info.progress);  // the preparation's record too, every field
  REQUIRE(loaded.info.progress.preparation.has_value());
  CHECK(loaded.info.progress.preparation->glued_upper == 55);
  REQUIRE(loaded.info.prepared.has_value());
  CHECK(loaded.info.prepared->particles == sample.particles);
  CHECK(loaded.info.prepared->width == sample.width);
  CHECK(loaded.info.prepared->height == sample.height);
  CHECK(loaded.info.prepared->walls[0] == sample.walls[0]);
  CHECK(loaded.info.prepared->walls[1].size() == 0);
}
