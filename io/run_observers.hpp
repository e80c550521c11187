// The shear stage's observers (core::drive; docs/architecture.md): each output of a run is a class here, shown
// the state after every step in the order io/run.cpp gives them: the solver's figures, the series and
// snapshots with the energy check, the checkpoints, the progress line.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/driver.hpp"
#include "core/measure.hpp"
#include "core/prepare.hpp"
#include "io/checkpoint.hpp"
#include "io/columns.hpp"
#include "io/deck.hpp"
#include "io/output_dir.hpp"
#include "io/run.hpp"
#include "io/run_snapshots.hpp"
#include "io/series.hpp"
#include "io/summary.hpp"

namespace tribo::io {

using RunClock = std::chrono::steady_clock;

// This segment of a run (a restart is a new one): when it started, the wall time and segments of the ones
// before, its first step.
struct Segment {
  RunClock::time_point start = RunClock::now();
  double earlier_wall = 0.0;           // s
  std::vector<std::string> earlier;    // run.json's "segments" of the ones before
  std::int64_t first_step = 0;
  double wall_now() const { return std::chrono::duration<double>(RunClock::now() - start).count(); }
};

// A number for messages (a time in s, an energy in J): 6 significant digits ("2.7e-07", not
// std::to_string's "0.000000").
std::string format_6g(double t);
// A duration for the progress line: "42s", "12m05s", "3h07m".
std::string format_duration(double s);

// One segment for run.json's "segments" and the checkpoints.
std::string segment_json(const RunOptions& options, std::int64_t first, std::int64_t last, double wall_s,
                         std::string_view status);

// The solver's figures of each step into the summary: sweeps, checks, restarts, the largest sweep count and
// the steps at the sweep cap (the first one warned on stderr).
class SolverTally final : public core::StepObserver {
 public:
  SolverTally(RunSummary& summary, std::int64_t sweeps_total) : summary_(summary), sweeps_total_(sweeps_total) {}
  bool after_step(const core::Scene& scene, const core::State& state, const core::Workspace& ws) override;
  std::int64_t sweeps_total() const { return sweeps_total_; }

 private:
  RunSummary& summary_;
  std::int64_t sweeps_total_;
};

// The series rows and snapshots the deck asked for, at their intervals, and checks.energy_error at each row
// (docs/model.md §8). With on_energy_error = stop it keeps the state and the last step's records of the last row
// below the threshold (assigned in place: no allocation once their sizes settle), so that the stop saves that
// state, not the one that crossed.
class ShearOutputs final : public core::StepObserver {
 public:
  ShearOutputs(const RunConfig& config, const OutputDir& dir, RunSummary& summary);
  bool has_series() const { return series_.has_value(); }
  // Continues a checkpoint's outputs (rows and snapshots after it are dropped); throws when series.csv is not
  // the run's.
  void resume(const RunProgress& p, const core::State& state);
  // The start: the first row and snapshot, the energy check's good state.
  void start(const core::Scene& scene, const core::State& state, const core::Workspace& ws);
  bool after_step(const core::Scene& scene, const core::State& state, const core::Workspace& ws) override {
    write(scene, state, ws, false);
    return energy_ok(state, ws);
  }
  // The row and snapshot due at the state's step (with `force`, both, unless written at this step already);
  // `solved` as SeriesRows::row.
  void write(const core::Scene& scene, const core::State& state, const core::Workspace& ws, bool force,
             bool solved = true);
  // A failure's or a stop's end: its snapshot even when the deck asked for none.
  void ensure_snapshots(const core::Scene& scene);
  // The energy check ended the run: the last good state back into `state`, with its snapshot.
  void restore_good(const core::Scene& scene, core::State& state);
  // The progress line's physics: the last row's mu, beta, broken bonds and dT_max, those the scene has.
  std::string physics_text() const;
  void flush_run_file(const RunInfo& info) const;
  // The outputs' part of a checkpoint's progress.
  void fill_progress(RunProgress& p) const;
  std::int64_t series_rows() const { return series_ ? static_cast<std::int64_t>(series_->rows()) : 0; }
  std::int64_t snapshots() const { return snaps_ ? static_cast<std::int64_t>(snaps_->count()) : 0; }

 private:
  bool energy_ok(const core::State& state, const core::Workspace& ws);

  const RunConfig& config_;
  const OutputDir& dir_;
  RunSummary& summary_;
  std::int64_t series_every_, snap_every_;
  core::DamageMeter meter_;
  SeriesRows measure_;
  std::optional<SeriesWriter> series_;
  std::optional<SnapshotTaker> snaps_;
  std::int64_t last_series_ = -1, last_snap_ = -1;
  struct Shown {
    std::size_t column;
    const char* format;
    double value;
  };
  std::vector<Shown> shown_;
  std::optional<core::State> good_;  // on_energy_error = stop: the last row's state below the threshold
  core::Workspace good_ws_;
  bool energy_warned_ = false;
};

// Checkpoints (io/checkpoint.hpp): every output.checkpoint.interval of simulated time (after a step), and when
// the progress (wall_interval), a stop or the end writes one.
class Checkpointer final : public core::StepObserver {
 public:
  Checkpointer(const RunConfig& config, const RunOptions& options, const OutputDir& dir, const DeckIdentity& identity,
               const std::optional<core::PreparedSample>& prepared, RunSummary& summary, const ShearOutputs& outputs,
               const SolverTally& tally, const Segment& segment);
  bool after_step(const core::Scene& scene, const core::State& state, const core::Workspace& ws) override;
  void write(const core::Scene& scene, const core::State& state, std::string_view status);
  RunClock::time_point last() const { return last_; }

 private:
  const RunOptions& options_;
  const OutputDir& dir_;
  const DeckIdentity& identity_;
  const std::optional<core::PreparedSample>& prepared_;
  RunSummary& summary_;
  const ShearOutputs& outputs_;
  const SolverTally& tally_;
  const Segment& segment_;
  std::int64_t every_;
  RunClock::time_point last_;
};

// Every 64 steps: the progress line (this segment's speed and ETA, the last row's physics), run.h5 rebuilt
// every minute, and the checkpoints of output.checkpoint.wall_interval.
class ProgressReporter final : public core::StepObserver {
 public:
  ProgressReporter(const RunConfig& config, const RunOptions& options, const RunInfo& info, const ShearOutputs& outputs,
                   Checkpointer& checkpoints, const Segment& segment);
  bool after_step(const core::Scene& scene, const core::State& state, const core::Workspace& ws) override;
  bool tty() const { return tty_; }

 private:
  const RunConfig& config_;
  const RunOptions& options_;
  const RunInfo& info_;
  const ShearOutputs& outputs_;
  Checkpointer& checkpoints_;
  const Segment& segment_;
  bool tty_;
  RunClock::time_point last_report_, last_flush_;
};

}  // namespace tribo::io
