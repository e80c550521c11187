// A run of a deck: its output folder, the preparation, the shear driven by core::drive with the outputs as its
// observers (io/run_observers.hpp: series, snapshots, checkpoints, the energy check, progress), restarts, and
// check --probe.
#include "io/run.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "core/driver.hpp"
#include "core/measure.hpp"
#include "core/prepare.hpp"
#include "core/step.hpp"
#include "core/stop.hpp"
#include "io/checkpoint.hpp"
#include "io/columns.hpp"
#include "io/disk_file.hpp"
#include "io/output_dir.hpp"
#include "io/run_observers.hpp"
#include "io/run_snapshots.hpp"
#include "io/series.hpp"
#include "io/summary.hpp"
#include "tribo/version.hpp"

namespace tribo::io {
namespace {

using Clock = std::chrono::steady_clock;

std::atomic<int>& stop_signal = core::stop_request;

// The preparation stage (docs/model.md §6): compacts the deck's packing until it is at rest, writes the
// prepared sample when asked, and replaces `config` with the shear stage built from that sample. Returns
// exit_ok, or the exit code with summary.status and summary.message saying why not.
int run_preparation(io::RunConfig& config, const RunOptions& options, io::RunSummary& summary,
                    std::optional<core::PreparedSample>& prepared) {
  io::PreparationConfig& prep = *config.preparation;
  const core::Scene& scene = prep.scene;
  core::State& state = prep.state;
  io::PreparationSummary& ps = summary.preparation;
  const auto start = Clock::now();
  const std::size_t lower = static_cast<std::size_t>(scene.n_particles + prep.lower);
  const std::size_t upper = static_cast<std::size_t>(scene.n_particles + prep.upper);
  ps.done = true;
  ps.h = scene.h;
  ps.rest_fraction = prep.rest.fraction;
  ps.height_before = state.y[upper] - state.y[lower];

  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last_report = start;
  auto progress = [&](const core::State& s, double E_kin) {
    const auto now = Clock::now();
    if (!options.progress || std::chrono::duration<double>(now - last_report).count() < progress_seconds(options, tty)) return;
    std::fprintf(stderr, "%spreparing: step %lld t = %.4g s  E_kin %.3g J (at rest below %.3g J)%s", tty ? "\r" : "",
                 static_cast<long long>(s.step), s.t, E_kin, prep.rest.fraction * core::load_energy_scale(scene),
                 tty ? "   " : "\n");
    last_report = now;
  };
  core::Workspace ws;
  ws.team = options.team;
  const core::CompactionResult r = core::compact(scene, state, ws, prep.rest, &stop_signal, progress);
  if (options.progress && tty) std::fprintf(stderr, "\n");
  ps.at_rest = r.at_rest;
  ps.steps = r.steps;
  ps.t_end = state.t;
  ps.E_kin = r.E_kin;
  ps.E_ref = r.E_ref;
  ps.height_after = state.y[upper] - state.y[lower];
  ps.mean_sweeps = r.steps > 0 ? static_cast<double>(r.sweeps) / static_cast<double>(r.steps) : 0.0;
  ps.capped_steps = r.capped_steps;
  ps.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (r.status != core::StepStatus::ok) {
    summary.status = io::RunStatus::preparation_failed;
    summary.message = "preparation, step " + std::to_string(state.step + 1) + " (t = " +
                      format_6g(state.t + scene.h) + " s): " + std::string(core::describe(r.status));
    return exit_numerical;
  }
  if (r.stopped) {
    summary.status = io::RunStatus::interrupted;
    summary.message = "interrupted by signal " + std::to_string(stop_signal.load()) + " while preparing, at step " +
                      std::to_string(state.step) + " (no checkpoint: a restart prepares again)";
    return exit_restart;
  }
  if (!r.at_rest) {
    summary.status = io::RunStatus::preparation_failed;
    summary.message = "the preparation did not come to rest within preparation.max_time (" + format_6g(state.t) +
                      " s, " + std::to_string(r.steps) + " steps): kinetic energy " + format_6g(r.E_kin) +
                      " J, at rest below " + format_6g(prep.rest.fraction * r.E_ref) + " J";
    return exit_numerical;
  }
  if (options.progress) {
    std::fprintf(stderr, "tribosim: prepared in %lld steps (%.4g s simulated, %.1f s): wall rows %.6g -> %.6g m apart\n",
                 static_cast<long long>(r.steps), state.t, ps.wall_s, ps.height_before, ps.height_after);
  }

  // The compacted sample, with its rough walls cut (walls.<name>.cut_depth) before it is bonded.
  core::PreparedSample sample = core::prepared_sample(scene, state, prep.lower, prep.upper);
  const std::array<std::size_t, 2> glued = core::cut_walls(sample, prep.cut_depth);
  ps.glued_lower = static_cast<std::int64_t>(glued[0]);
  ps.glued_upper = static_cast<std::int64_t>(glued[1]);
  if (options.progress && glued[0] + glued[1] > 0) {
    std::fprintf(stderr, "tribosim: rough walls cut from the sample: %zu particles glued into the lower wall, %zu into the upper\n",
                 glued[0], glued[1]);
  }
  if (config.output.prepared || options.prepare_only) {
    const io::PackingGeometry geometry{sample.width, sample.height,
                                       std::string("tribosim ") + tribo::version + ", preparation of " + config.deck_path,
                                       sample.walls};
    io::write_disk_file(options.out_dir / "prepared.h5", sample.particles, &geometry);
  }
  if (options.prepare_only) return exit_ok;
  prepared = sample;
  config = io::load_deck_text(config.deck_text, config.deck_path, config.overrides, &*prepared);
  return exit_ok;
}

io::RunInfo run_info(const io::RunConfig& config, const RunOptions& options) {
  io::RunInfo info{tribo::version, config.deck_path, options.command_line, {}};
  for (const auto& e : config.resolved) info.resolved.push_back({e.path, e.value_si, e.unit_si});
  return info;
}

int run_stages(io::RunConfig& config, const RunOptions& options, const io::OutputDir& dir, io::RunSummary& summary,
               const io::DeckIdentity& identity, const std::optional<io::LoadedCheckpoint>& resume);

// Where the run stands, for run.json: the step and time reached, the wall time of every segment so far and
// the mean sweeps per step over the steps done.
void record_standing(io::RunSummary& summary, const core::State& state, std::int64_t sweeps_total, double wall_s) {
  summary.steps_done = state.step;
  summary.t_end = state.t;
  summary.wall_s = wall_s;
  summary.mean_sweeps = state.step > 0 ? static_cast<double>(sweeps_total) / static_cast<double>(state.step) : 0.0;
}

// A checkpoint that passed the deck check but cannot be restored (damaged, or its series.csv is not the
// run's): a bad input, not an output failure.
class RestartFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace

double progress_seconds(const RunOptions& options, bool tty) {
  return options.progress_interval > 0.0 ? options.progress_interval : tty ? 1.0 : 60.0;
}

int run_deck(io::RunConfig& config, const RunOptions& options) {
  const auto& out = options.out_dir;
  // The directory is this run's (created, locked) before anything is written in it.
  std::optional<io::OutputDir> dir;
  try {
    dir.emplace(out, options.command_line);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tribosim: %s; nothing was run\n", e.what());
    return exit_bad_input;
  }
  io::RunSummary summary;
  summary.performance.threads = options.team != nullptr ? options.team->size() : 1;
  for (const auto& w : config.warnings) summary.warnings.push_back(w.str());
  if (stop_signal.load() != 0) {
    std::fprintf(stderr, "tribosim: interrupted by signal %d before the run started; nothing was run\n", stop_signal.load());
    return exit_interrupted;
  }
  // A restart continues from the directory's newest checkpoint, if it is this deck's.
  const io::DeckIdentity identity = io::deck_identity(config);
  std::optional<io::LoadedCheckpoint> resume;
  if (options.restart) {
    try {
      resume = io::find_checkpoint(out);
      if (resume && resume->info.deck.hash != identity.hash) {
        // Name the keys that differ (up to 4: a changed key drags the keys derived from it along, e.g. a
        // pressure its walls' eta, and the one the user changed must be among those named).
        const auto lines = [](const std::string& text) {
          std::map<std::string, std::string> m;
          std::istringstream in(text);
          for (std::string l; std::getline(in, l);) m[l.substr(0, l.find(" = "))] = l;
          return m;
        };
        const std::map<std::string, std::string> had = lines(resume->info.deck.text), has = lines(identity.text);
        std::string it_has, this_has;
        int named = 0;
        for (const auto& [key, line] : has) {
          const auto old = had.find(key);
          if (old != had.end() && old->second == line) continue;
          if (named++ == 4) break;
          it_has += (it_has.empty() ? "" : ", ") + (old == had.end() ? key + " unset" : old->second);
          this_has += (this_has.empty() ? "" : ", ") + line;
        }
        for (const auto& [key, line] : had) {
          if (named < 4 && !has.count(key)) {
            ++named;
            it_has += (it_has.empty() ? "" : ", ") + line;
            this_has += (this_has.empty() ? "" : ", ") + key + " unset";
          }
        }
        throw std::runtime_error(resume->path.string() + " is the checkpoint of another deck (it has " +
                                 (it_has.empty() ? std::string("?") : it_has) + ", this deck " +
                                 (this_has.empty() ? std::string("?") : this_has) +
                                 "); only time.duration, time.steps, output.* and limits.* may change on a restart");
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tribosim: cannot restart: %s; nothing was run\n", e.what());
      return exit_bad_input;
    }
    if (resume && !resume->skipped.empty()) {
      std::fprintf(stderr, "tribosim: warning: %s; continuing from %s, the checkpoint before it\n",
                   resume->skipped.c_str(), resume->path.string().c_str());
      summary.warnings.push_back(resume->skipped + "; continued from " + resume->path.string());
    }
    if (resume && !resume->info.progress.run_id.empty()) {
      // The checkpoint must be the folder's run's: one left by an earlier run (or copied in) would cut or
      // continue another run's files.
      const std::string folder_run = io::run_json_id(out);
      if (!folder_run.empty() && folder_run != resume->info.progress.run_id) {
        std::fprintf(stderr,
                     "tribosim: cannot restart: %s belongs to run %s, but %s/run.json is run %s (a later run into "
                     "this folder, or a checkpoint copied in); nothing was run\n",
                     resume->path.string().c_str(), resume->info.progress.run_id.c_str(), out.string().c_str(),
                     folder_run.c_str());
        return exit_bad_input;
      }
    }
    if (resume && resume->info.progress.series_rows == 0 && config.output.series_interval > 0.0 &&
        std::filesystem::exists(out / "series.csv")) {
      std::fprintf(stderr,
                   "tribosim: cannot restart: %s covers no series (its run wrote none), but %s/series.csv exists: "
                   "it is another run's; move it away to restart; nothing was run\n",
                   resume->path.string().c_str(), out.string().c_str());
      return exit_bad_input;
    }
    // A completed run (its run.json says so, and the checkpoint, if any, is its own) is done unless the
    // deck's end is later than where it ended.
    const bool completed = io::run_json_value(out, "status") == "completed" &&
                           (!resume || resume->info.progress.run_id.empty() ||
                            io::run_json_id(out) == resume->info.progress.run_id);
    const std::int64_t done = completed ? std::atoll(io::run_json_value(out, "steps_done").c_str()) : 0;
    if (completed && done >= config.scene.n_steps) {
      std::fprintf(stderr, "tribosim: %s is a completed run (step %lld, t = %s s), the deck's end is step %lld: "
                           "nothing to do (extend it with --set time.duration=...)\n",
                   out.string().c_str(), static_cast<long long>(done),
                   io::run_json_value(out, "simulated_time_s").c_str(), static_cast<long long>(config.scene.n_steps));
      return exit_ok;
    }
    if (!resume) {
      // (a campaign point's first start is a --restart into a folder with only its deck: nothing to warn of)
      if (!io::run_outputs(out).empty()) {
        std::fprintf(stderr, "tribosim: warning: no checkpoint in %s: the run starts from the beginning%s\n",
                     out.string().c_str(), completed ? " (its earlier run kept no checkpoint)" : "");
      }
    } else if (resume->step >= config.scene.n_steps) {
      std::fprintf(stderr, "tribosim: the checkpoint is at step %lld, the deck's end is step %lld: nothing to do "
                           "(extend the run with --set time.duration=...)\n",
                   static_cast<long long>(resume->step), static_cast<long long>(config.scene.n_steps));
      return exit_ok;
    } else if (completed && resume->step < done) {
      std::fprintf(stderr, "tribosim: warning: the newest checkpoint of %s is at step %lld, before the run's end at "
                           "step %lld (output.checkpoint is off): steps %lld to %lld are computed again\n",
                   out.string().c_str(), static_cast<long long>(resume->step), static_cast<long long>(done),
                   static_cast<long long>(resume->step), static_cast<long long>(done));
    }
  } else if (const std::vector<std::string> found = io::run_outputs(out); !found.empty() && !options.overwrite) {
    // One run per folder: a fresh run does not mix its files with another run's.
    const std::string id = io::run_json_id(out), status = io::run_json_value(out, "status");
    std::string listed;
    for (std::size_t k = 0; k < found.size() && k < 4; ++k) listed += (k > 0 ? ", " : "") + found[k];
    if (found.size() > 4) listed += ", ...";
    std::fprintf(stderr,
                 "tribosim: %s holds another run's outputs (%zu files: %s%s%s%s); --overwrite removes them first, "
                 "--restart %s continues that run; nothing was run\n",
                 out.string().c_str(), found.size(), listed.c_str(), status.empty() ? "" : "; run.json: ",
                 status.c_str(), id.empty() ? "" : (", run " + id).c_str(), out.string().c_str());
    return exit_bad_input;
  }
  // The run's id: a restart continues the checkpoint's run; a fresh run is a new one, and the checkpoints an
  // earlier run left in the folder are retired (a later --restart must not continue them over this run).
  summary.run_id = resume && !resume->info.progress.run_id.empty() ? resume->info.progress.run_id : io::new_run_id();
  if (!resume) {
    // (--overwrite, or a --restart with no checkpoint to continue: the folder's earlier outputs go first, so
    // none of its later snapshots or checkpoints is left beside this run's; not a file this run reads)
    const std::vector<std::string> earlier = io::run_outputs(out);
    for (const std::filesystem::path& file : config.input_files) {
      for (const std::string& name : earlier) {
        std::error_code ec;
        if (std::filesystem::equivalent(file, out / name, ec)) {
          std::fprintf(stderr, "tribosim: %s is an input of this deck and an output of the run in %s: it is "
                               "not removed; move it out of the folder or choose another -o; nothing was run\n",
                       file.c_str(), out.string().c_str());
          return exit_bad_input;
        }
      }
    }
    try {
      io::remove_run_outputs(out);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tribosim: %s (the earlier run's output); nothing was run\n", e.what());
      return exit_output;
    }
  }
  // A newest checkpoint that reads but cannot be restored into this scene (its seal holds, its contents do
  // not fit: a crafted or foreign file) is skipped for the one before it, when that one is the same run's.
  // (RestartFailed is thrown before anything is written: run_stages restarts from the deck's config.)
  std::optional<io::RunConfig> pristine;
  if (resume && resume->path.filename() == "checkpoint.h5") pristine = config;
  try {
    try {
      return run_stages(config, options, *dir, summary, identity, resume);
    } catch (const RestartFailed& e) {
      std::optional<io::LoadedCheckpoint> prev;
      if (pristine) {
        try {
          prev = io::read_checkpoint(out / "checkpoint.prev.h5");
        } catch (const std::exception&) {
          prev.reset();  // (no prev, or an unreadable one: the first reason is the one to give)
        }
      }
      if (!prev || prev->info.deck.hash != identity.hash || prev->info.progress.run_id != resume->info.progress.run_id) {
        std::fprintf(stderr, "tribosim: cannot restart: %s; nothing was run\n", e.what());
        return exit_bad_input;
      }
      std::fprintf(stderr, "tribosim: warning: %s; continuing from %s, the checkpoint before it\n", e.what(),
                   prev->path.string().c_str());
      summary.warnings.push_back(std::string(e.what()) + "; continued from " + prev->path.string());
      config = std::move(*pristine);
      try {
        return run_stages(config, options, *dir, summary, identity, prev);
      } catch (const RestartFailed& again) {
        std::fprintf(stderr, "tribosim: cannot restart: %s; and %s; nothing was run\n", e.what(), again.what());
        return exit_bad_input;
      }
    }
  } catch (const std::exception& e) {
    // An output could not be written (a full disk, the directory removed): what is on disk stays as
    // written (every file is whole), run.json says why when the directory is still there.
    summary.status = io::RunStatus::output_failure;
    summary.message = e.what();
    std::fprintf(stderr, "tribosim: output failure: %s; the run stopped at step %lld\n", e.what(),
                 static_cast<long long>(config.state.step));
    if (dir->alive()) {
      try {
        summary.steps_done = config.state.step;
        summary.t_end = config.state.t;
        io::write_run_json(out, run_info(config, options), summary);
      } catch (const std::exception& again) {
        std::fprintf(stderr, "tribosim: run.json not written either: %s\n", again.what());
      }
    }
    return exit_output;
  }
}

namespace {

int run_stages(io::RunConfig& config, const RunOptions& options, const io::OutputDir& dir, io::RunSummary& summary,
               const io::DeckIdentity& identity, const std::optional<io::LoadedCheckpoint>& resume) {
  const auto& out = options.out_dir;
  // run.json says "running" (with the pid and host) from the start, so that a run killed before its end is
  // not taken for the folder's earlier, finished one (a restart says so once its checkpoint is restored).
  auto announce = [&] {
    summary.status = io::RunStatus::running;
    dir.check();
    io::write_run_json(out, run_info(config, options), summary);
    summary.status = io::RunStatus::completed;
  };
  if (!resume) announce();
  // The sample the shear stage starts from: the checkpoint's (a restart does not prepare again), or the
  // preparation's.
  std::optional<core::PreparedSample> prepared;
  if (resume && resume->info.prepared) {
    prepared = resume->info.prepared;
    try {
      config = io::load_deck_text(config.deck_text, config.deck_path, config.overrides, &*prepared);
    } catch (const io::DeckErrors& e) {
      // (the checkpoint's sample is not one this deck accepts: a damaged or foreign checkpoint, a bad input)
      throw RestartFailed(resume->path.string() + ": its prepared sample is refused: " +
                          (e.errors.empty() ? std::string("?") : e.errors.front().message));
    }
  } else if (config.preparation) {
    const int code = run_preparation(config, options, summary, prepared);
    if (code != exit_ok || options.prepare_only) {
      summary.wall_s = summary.preparation.wall_s;
      dir.check();
      io::write_run_json(out, run_info(config, options), summary);
      if (code != exit_ok) std::fprintf(stderr, "tribosim: %s\n", summary.message.c_str());
      return code;
    }
  }

  const core::Scene& scene = config.scene;
  core::State& state = config.state;
  const io::RunInfo info = run_info(config, options);
  summary.steps_planned = scene.n_steps;

  // The observers (io/run_observers.hpp): the solver's figures, the outputs the deck asked for with the energy
  // check, the checkpoints, the progress line with run.h5's flush.
  core::Workspace ws;
  ws.team = options.team;
  Segment segment;
  ShearOutputs outputs(config, dir, summary);
  ws.track_energy = outputs.has_series();
  std::int64_t sweeps_before = 0;
  if (resume) {
    // The state and the outputs as they stood at the checkpoint: rows and snapshots after it are dropped.
    const io::RunProgress& p = resume->info.progress;
    try {
      io::restore_state(resume->path, scene, state);
      outputs.resume(p, state);
    } catch (const std::exception& e) {
      throw RestartFailed(e.what());
    }
    sweeps_before = p.sweeps_total;
    summary.max_sweeps = static_cast<int>(p.max_sweeps);
    summary.capped_steps = p.capped_steps;
    summary.series_rows = p.series_rows;
    summary.snapshots = static_cast<std::int64_t>(p.snapshots.size());
    segment.earlier_wall = p.wall_s;
    segment.earlier = p.segments;
    // run.json says where the run stands from its announcement on: a restart killed before its first
    // checkpoint still shows the steps, time and segments of the checkpoint it continues, not zero; and a
    // restarted run keeps its preparation's record.
    record_standing(summary, state, p.sweeps_total, p.wall_s);
    summary.segments = p.segments;
    if (p.preparation) summary.preparation = *p.preparation;
    summary.checkpoint = true;
    if (options.progress) {
      std::fprintf(stderr, "tribosim: restarting from %s at step %lld (t = %s s)\n", resume->path.string().c_str(),
                   static_cast<long long>(state.step), format_6g(state.t).c_str());
    }
    announce();
  } else {
    // The energy budget (docs/model.md §8) from t = 0: its initial terms now, its increments in every step
    // when a time series reports it.
    core::record_initial_energy(scene, state);
  }
  segment.first_step = state.step;
  SolverTally tally(summary, sweeps_before);
  Checkpointer checkpoints(config, options, dir, identity, prepared, summary, outputs, tally, segment);
  ProgressReporter progress(config, options, info, outputs, checkpoints, segment);
  outputs.start(scene, state, ws);
  // run.h5 from the start, then every minute and at the end (it is rebuilt from series.csv each time).
  outputs.flush_run_file(info);

  // The shear: core::drive steps it, showing each step to the observers in this order (then the stop signal).
  int code = exit_ok;
  ws.times = {};
  core::StepObserver* const observers[] = {&tally, &outputs, &checkpoints, &progress};
  const core::DriveResult driven = core::drive(scene, state, ws, scene.n_steps, observers, &stop_signal);
  if (driven.end == core::DriveEnd::failed) {
    const core::StepStatus status = driven.status;
    summary.status = io::RunStatus::numerical_failure;
    if (status == core::StepStatus::thermal_bound && scene.mechanics) {
      // The thermal step comes last: the step's mechanics are done and good, its conduction is not.
      summary.message = "step " + std::to_string(state.step) + " (t = " + format_6g(state.t) +
                        " s): " + std::string(core::describe(status)) +
                        "; the state after its mechanics, temperatures not conducted over its thermal step, is saved";
    } else {
      // The state is still the last good one (t_n): keep it on disk, say why, stop.
      summary.message = "step " + std::to_string(state.step + 1) + " (t = " + format_6g(state.t + scene.h) +
                        " s): " + std::string(core::describe(status)) + "; the last good state (step " +
                        std::to_string(state.step) + ", t = " + format_6g(state.t) + " s) is saved";
    }
    outputs.ensure_snapshots(scene);
    outputs.write(scene, state, ws, true, status == core::StepStatus::thermal_bound);
    code = exit_numerical;
  } else if (driven.end == core::DriveEnd::observer) {
    // The energy check ended it: the row that crossed is written; the snapshot is of the last good state (the
    // row before).
    outputs.restore_good(scene, state);
    code = exit_numerical;
  } else if (driven.end == core::DriveEnd::signal) {
    summary.status = io::RunStatus::interrupted;
    summary.message = std::string("interrupted by signal ") + std::to_string(driven.signal) + " at step " +
                      std::to_string(state.step) + "; checkpoint written: continue with tribosim run " +
                      config.deck_path + " --restart " + out.string();
    // The checkpoint first: the row and snapshot of the stop are extra, and a restart drops them, so
    // that the restarted series is the one an uninterrupted run writes.
    checkpoints.write(scene, state, "interrupted");
    outputs.write(scene, state, ws, true);
    code = exit_restart;
  }
  if (options.progress && progress.tty()) std::fprintf(stderr, "\n");
  if (code == exit_ok) {
    // As on a stop: a run extended from this checkpoint drops the end's extra row and snapshot.
    if (config.output.checkpoint) checkpoints.write(scene, state, "completed");
    outputs.write(scene, state, ws, true);
  }

  io::Performance& perf = summary.performance;
  for (int k = 0; k < static_cast<int>(core::Phase::count); ++k) {
    perf.phase_s.emplace_back(core::phase_names[static_cast<std::size_t>(k)], ws.times.seconds[static_cast<std::size_t>(k)]);
  }
  const double wall = segment.wall_now();
  record_standing(summary, state, tally.sweeps_total(), segment.earlier_wall + wall);
  std::vector<std::string> segments = segment.earlier;
  segments.push_back(segment_json(options, segment.first_step, state.step, wall, io::to_string(summary.status)));
  if (resume) summary.segments = segments;
  summary.series_rows = outputs.series_rows();
  summary.snapshots = outputs.snapshots();
  outputs.flush_run_file(info);
  dir.check();
  io::write_run_json(out, info, summary);
  if (code == exit_numerical) std::fprintf(stderr, "tribosim: numerical failure: %s\n", summary.message.c_str());
  if (code == exit_restart) std::fprintf(stderr, "tribosim: %s\n", summary.message.c_str());
  std::fprintf(stderr, "tribosim: %lld steps in %.2f s (%.0f steps/s), NLGS sweeps/step mean %.1f max %d, capped %lld\n",
               static_cast<long long>(state.step), summary.wall_s,
               summary.wall_s > 0 ? static_cast<double>(state.step) / summary.wall_s : 0.0, summary.mean_sweeps,
               summary.max_sweeps, static_cast<long long>(summary.capped_steps));
  return code;
}

}  // namespace

int probe_deck(io::RunConfig& config, std::int64_t steps, const RunOptions& options) {
  double prep_s = 0.0;
  const bool preparing = config.preparation.has_value();
  if (preparing) {
    io::RunSummary summary;
    std::optional<core::PreparedSample> prepared;
    config.output.prepared = false;  // the probe writes nothing
    const auto start = Clock::now();
    if (const int code = run_preparation(config, options, summary, prepared); code != exit_ok) {
      std::fprintf(stderr, "tribosim: probe: %s; nothing was written\n", summary.message.c_str());
      return code;
    }
    prep_s = std::chrono::duration<double>(Clock::now() - start).count();
  }
  const core::Scene& scene = config.scene;
  core::State state = config.state;
  core::Workspace ws;
  ws.team = options.team;
  const std::int64_t n = std::min<std::int64_t>(steps, scene.n_steps);
  std::int64_t sweeps = 0;
  core::ObserverFn count([&](const core::Scene&, const core::State&, const core::Workspace& w) {
    sweeps += w.stats.sweeps;
    return true;
  });
  core::StepObserver* const observers[] = {&count};
  const auto start = Clock::now();
  const core::DriveResult driven = core::drive(scene, state, ws, state.step + n, observers, &stop_signal);
  if (driven.end == core::DriveEnd::failed) {
    std::fprintf(stderr, "tribosim: probe: step %lld failed: %s\n", static_cast<long long>(state.step + 1),
                 std::string(core::describe(driven.status)).c_str());
    return exit_numerical;
  }
  if (driven.end == core::DriveEnd::signal) {
    std::fprintf(stderr, "tribosim: probe interrupted by signal %d; nothing was written\n", driven.signal);
    return exit_interrupted;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const double per_step = n > 0 ? wall / static_cast<double>(n) : 0.0;
  const double total = prep_s + per_step * static_cast<double>(scene.n_steps);
  const int threads = options.team != nullptr ? options.team->size() : 1;
  std::printf("probe: %lld steps in %.3g s on %d thread%s: %.3g ms/step, %.1f sweeps/step", static_cast<long long>(n),
              wall, threads, threads == 1 ? "" : "s", 1e3 * per_step,
              n > 0 ? static_cast<double>(sweeps) / static_cast<double>(n) : 0.0);
  if (preparing) std::printf("; preparation %.3g s", prep_s);
  std::printf("\nprojected wall time: %s for %lld steps%s\n", format_duration(total).c_str(),
              static_cast<long long>(scene.n_steps), preparing ? " and the preparation" : "");
  std::printf("  (the cost of a step grows with the sweeps as the third body forms: the first millisecond of the\n"
              "   paper's cells averaged 1.2-1.3 times the sweeps of their first 4000-5000 steps; take the\n"
              "   projection as a lower bound, and a longer probe as a better one)\n");
  return exit_ok;
}

}  // namespace tribo::io
