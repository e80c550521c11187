// The shear stage's observers (io/run_observers.hpp).
#include "io/run_observers.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "tribo/version.hpp"

namespace tribo::io {

std::string format_6g(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", t);
  return buf;
}

std::string format_duration(double s) {
  char buf[64];
  if (s < 120) {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  } else if (s < 7200) {
    std::snprintf(buf, sizeof buf, "%.0fm%02.0fs", std::floor(s / 60), std::fmod(s, 60));
  } else {
    std::snprintf(buf, sizeof buf, "%.0fh%02.0fm", std::floor(s / 3600), std::fmod(s / 60, 60));
  }
  return buf;
}

std::string segment_json(const RunOptions& options, std::int64_t first, std::int64_t last, double wall_s,
                         std::string_view status) {
  return "{\"command_line\": " + json_string(options.command_line) + ", \"first_step\": " + std::to_string(first) +
         ", \"last_step\": " + std::to_string(last) + ", \"wall_time_s\": " + json_number(wall_s) +
         ", \"status\": " + json_string(status) + "}";
}

// --- SolverTally ---

bool SolverTally::after_step(const core::Scene& scene, const core::State& state, const core::Workspace& ws) {
  const core::StepStats& st = ws.stats;
  Performance& perf = summary_.performance;
  sweeps_total_ += st.sweeps;
  perf.sweeps += st.sweeps;
  perf.contact_sweeps += static_cast<double>(st.sweeps) * static_cast<double>(st.n_contacts);
  perf.checks += st.checks;
  perf.damage_passes += st.damage_passes;
  perf.first_converged += st.first_converged > 0 ? st.first_converged : st.sweeps;
  perf.refresh_limited += st.refresh_limited ? 1 : 0;
  perf.quad_unmet += st.quad_unmet ? 1 : 0;
  perf.restarts += st.restarts;
  ++perf.steps;
  summary_.max_sweeps = std::max(summary_.max_sweeps, st.sweeps);
  if (st.hit_cap) {
    if (summary_.capped_steps == 0) {
      std::fprintf(stderr, "tribosim: warning: step %lld reached the NLGS sweep cap (%d sweeps, residual %.3g)\n",
                   static_cast<long long>(state.step), scene.solver.max_sweeps, st.residual);
    }
    ++summary_.capped_steps;
  }
  return true;
}

// --- ShearOutputs ---

ShearOutputs::ShearOutputs(const RunConfig& config, const OutputDir& dir, RunSummary& summary)
    : config_(config),
      dir_(dir),
      summary_(summary),
      series_every_(output_every_steps(config.output.series_interval, config.scene.h)),
      snap_every_(output_every_steps(config.output.snapshot_interval, config.scene.h)),
      meter_(config.scene),
      measure_(config.scene, config.state, meter_) {
  const std::filesystem::path& out = dir.path();
  if (series_every_ > 0) series_.emplace(out, measure_.columns());
  if (snap_every_ > 0) snaps_.emplace(config.scene, meter_, out, config.output.contacts);
  if (series_) {
    const std::vector<Column> columns = measure_.columns();
    for (const auto& [name, format] : {std::pair<const char*, const char*>{"mu", "  mu %.3f"}, {"beta", "  beta %.3f"},
                                       {"broken_bonds", "  broken %.0f"}, {"dT_max", "  dT_max %.3g K"}}) {
      for (std::size_t c = 0; c < columns.size(); ++c)
        if (columns[c].name == name) shown_.push_back({c, format, std::nan("")});
    }
  }
}

void ShearOutputs::resume(const RunProgress& p, const core::State& state) {
  // (a checkpoint of an earlier build has no run id and no hash: its series prefix is checked by length)
  if (series_) {
    series_->resume(static_cast<std::size_t>(p.series_rows), p.series_bytes,
                    p.run_id.empty() ? std::nullopt : std::optional<std::uint64_t>(p.series_hash));
  }
  if (snaps_) snaps_->resume(p.snapshots);
  last_series_ = p.last_series;
  last_snap_ = p.last_snap;
  // A restart that turns the series on starts it at the next row: a row at the checkpoint's step would carry
  // no solve (mu, sweeps and residual of a step not made here).
  if (series_ && p.series_rows == 0) last_series_ = state.step;
}

void ShearOutputs::start(const core::Scene& scene, const core::State& state, const core::Workspace& ws) {
  if (config_.output.max_energy_error > 0.0 && config_.output.stop_on_energy_error) good_ = state;
  write(scene, state, ws, false);
  energy_ok(state, ws);
}

void ShearOutputs::write(const core::Scene& scene, const core::State& state, const core::Workspace& ws, bool force,
                         bool solved) {
  if (series_ && (force || state.step % series_every_ == 0) && last_series_ != state.step) {
    dir_.check();
    const std::vector<double>& row = measure_.row(scene, state, ws, solved);
    series_->append(row);
    for (Shown& f : shown_) f.value = row[f.column];
    summary_.series_rows = static_cast<std::int64_t>(series_->rows());
    last_series_ = state.step;
  }
  if (snaps_ && (force || state.step % snap_every_ == 0) && last_snap_ != state.step) {
    dir_.check();
    snaps_->take(scene, state, ws);
    summary_.snapshots = static_cast<std::int64_t>(snaps_->count());
    last_snap_ = state.step;
  }
}

bool ShearOutputs::energy_ok(const core::State& state, const core::Workspace& ws) {
  const double max_error = config_.output.max_energy_error;
  if (max_error <= 0.0 || last_series_ != state.step) return true;
  const bool stop = config_.output.stop_on_energy_error;
  const double err = measure_.energy().error;
  if (!(err > max_error)) {  // (a NaN error crosses)
    if (stop) {
      good_ = state;
      good_ws_.contacts = ws.contacts;
      good_ws_.bonds = ws.bonds;
    }
    return true;
  }
  const std::string what = "step " + std::to_string(state.step) + " (t = " + format_6g(state.t) +
                           " s): energy_error " + format_6g(err) + " is above checks.energy_error " +
                           format_6g(max_error);
  if (!stop) {
    if (!energy_warned_) {
      const std::string w = what + " (the numerical share of the energy balance; a smaller time.h lowers it)";
      std::fprintf(stderr, "tribosim: warning: %s\n", w.c_str());
      summary_.warnings.push_back(w);
      energy_warned_ = true;
    }
    return true;
  }
  summary_.status = RunStatus::numerical_failure;
  summary_.message = what + "; the last good state (step " + std::to_string(good_->step) + ", t = " +
                     format_6g(good_->t) + " s, the row before) is saved";
  return false;
}

void ShearOutputs::ensure_snapshots(const core::Scene& scene) {
  if (!snaps_) snaps_.emplace(scene, meter_, dir_.path(), config_.output.contacts);
}

void ShearOutputs::restore_good(const core::Scene& scene, core::State& state) {
  state = *good_;
  ensure_snapshots(scene);
  snaps_->take(scene, state, good_ws_);
  summary_.snapshots = static_cast<std::int64_t>(snaps_->count());
}

std::string ShearOutputs::physics_text() const {
  std::string text;
  char buf[64];
  for (const Shown& f : shown_) {
    if (std::isnan(f.value)) continue;
    std::snprintf(buf, sizeof buf, f.format, f.value);
    text += buf;
  }
  return text;
}

void ShearOutputs::flush_run_file(const RunInfo& info) const {
  dir_.check();
  write_run_h5(dir_.path(), info, series_ ? &*series_ : nullptr);
}

void ShearOutputs::fill_progress(RunProgress& p) const {
  p.series_rows = series_rows();
  p.series_bytes = series_ ? series_->bytes() : 0;
  p.series_hash = series_ ? series_->hash() : fnv_offset;
  p.last_series = last_series_;
  p.last_snap = last_snap_;
  if (snaps_) p.snapshots = snaps_->entries();
}

// --- Checkpointer ---

Checkpointer::Checkpointer(const RunConfig& config, const RunOptions& options, const OutputDir& dir,
                           const DeckIdentity& identity, const std::optional<core::PreparedSample>& prepared,
                           RunSummary& summary, const ShearOutputs& outputs, const SolverTally& tally,
                           const Segment& segment)
    : options_(options),
      dir_(dir),
      identity_(identity),
      prepared_(prepared),
      summary_(summary),
      outputs_(outputs),
      tally_(tally),
      segment_(segment),
      every_(output_every_steps(config.output.checkpoint_interval, config.scene.h)),
      last_(segment.start) {}

bool Checkpointer::after_step(const core::Scene& scene, const core::State& state, const core::Workspace&) {
  if (every_ > 0 && state.step % every_ == 0) write(scene, state, "running");
  return true;
}

void Checkpointer::write(const core::Scene& scene, const core::State& state, std::string_view status) {
  dir_.check();
  CheckpointInfo ci;
  ci.version = tribo::version;
  ci.deck = identity_;
  ci.prepared = prepared_;
  RunProgress& p = ci.progress;
  p.run_id = summary_.run_id;
  outputs_.fill_progress(p);
  p.sweeps_total = tally_.sweeps_total();
  p.max_sweeps = summary_.max_sweeps;
  p.capped_steps = summary_.capped_steps;
  const double wall = segment_.wall_now();
  p.wall_s = segment_.earlier_wall + wall;
  p.segments = segment_.earlier;
  p.segments.push_back(segment_json(options_, segment_.first_step, state.step, wall, status));
  if (summary_.preparation.done) p.preparation = summary_.preparation;
  write_checkpoint(dir_.path(), scene, state, ci);
  summary_.checkpoint = true;
  last_ = RunClock::now();
}

// --- ProgressReporter ---

ProgressReporter::ProgressReporter(const RunConfig& config, const RunOptions& options, const RunInfo& info,
                                   const ShearOutputs& outputs, Checkpointer& checkpoints, const Segment& segment)
    : config_(config),
      options_(options),
      info_(info),
      outputs_(outputs),
      checkpoints_(checkpoints),
      segment_(segment),
      tty_(isatty(STDERR_FILENO) != 0),
      last_report_(segment.start),
      last_flush_(segment.start) {}

bool ProgressReporter::after_step(const core::Scene& scene, const core::State& state, const core::Workspace& ws) {
  if ((state.step & 63) != 0) return true;
  const auto now = RunClock::now();
  const double since = std::chrono::duration<double>(now - last_report_).count();
  if (options_.progress && since >= progress_seconds(options_, tty_)) {
    // (this segment's speed: a restart's earlier steps are not in `elapsed`)
    const double elapsed = std::chrono::duration<double>(now - segment_.start).count();
    const double frac = static_cast<double>(state.step) / static_cast<double>(scene.n_steps);
    const double here = static_cast<double>(state.step - segment_.first_step);
    const double rate = here / std::max(elapsed, 1e-9);
    const double eta = static_cast<double>(scene.n_steps - state.step) / std::max(rate, 1e-12);
    std::fprintf(stderr, "%sstep %lld/%lld (%.1f%%) t = %.4g s%s  %.0f steps/s  sweeps %d  ETA %s%s",
                 tty_ ? "\r" : "", static_cast<long long>(state.step), static_cast<long long>(scene.n_steps),
                 100.0 * frac, state.t, outputs_.physics_text().c_str(), rate, ws.stats.sweeps,
                 format_duration(eta).c_str(), tty_ ? "   " : "\n");
    last_report_ = now;
  }
  if (std::chrono::duration<double>(now - last_flush_).count() >= 60.0) {
    outputs_.flush_run_file(info_);
    last_flush_ = now;
  }
  if (config_.output.checkpoint_wall_interval > 0.0 &&
      std::chrono::duration<double>(now - checkpoints_.last()).count() >= config_.output.checkpoint_wall_interval) {
    checkpoints_.write(scene, state, "running");
  }
  return true;
}

}  // namespace tribo::io
