// Run-level files: run.h5 (provenance, resolved deck, time series) and run.json (the run summary).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/series.hpp"

namespace tribo::io {

// One resolved deck key in SI: `value` as text (a number, true/false, or any text), `unit` its SI unit
// ("" when it has none, e.g. a choice or a dimensionless number).
struct ResolvedValue {
  std::string path;   // deck key path, e.g. "time.h"
  std::string value;  // e.g. "1e-08"
  std::string unit;   // e.g. "s"
};

// What identifies a run: written into run.h5 and run.json.
struct RunInfo {
  std::string version;
  std::string deck_path;
  std::string command_line;
  std::vector<ResolvedValue> resolved;
};

// Writes `dir`/run.h5 atomically (run.h5.tmp, then rename): root attributes `version`, `deck`,
// `command_line`; group /deck with one string attribute per resolved key ("value unit"); and, when
// `series` is given, group /series with one 1D double dataset per column (attribute `unit`).
// Creates `dir` if missing. Call it again to refresh the file (the run does so at each flush).
void write_run_h5(const std::filesystem::path& dir, const RunInfo& info, const SeriesWriter* series);

// `running`: written at a run's start (with its pid and host), replaced when it ends; a run.json that still
// says running with no live process holding the directory's lock is a run that was killed.
enum class RunStatus { completed, interrupted, numerical_failure, preparation_failed, output_failure, running };
std::string_view to_string(RunStatus status);

// The preparation stage's figures (docs/model.md §6), for run.json.
struct PreparationSummary {
  bool done = false;                  // false: the run had no preparation (no "preparation" object)
  bool at_rest = false;
  std::int64_t steps = 0;
  double t_end = 0.0;                 // s, simulated time of the stage
  double h = 0.0;                     // s, its time step
  double E_kin = 0.0;                 // J, kinetic energy of the moving bodies at the end
  double E_ref = 0.0;                 // J, the load's energy scale; at rest: E_kin < rest_fraction E_ref
  double rest_fraction = 0.0;         // -
  double height_before = 0.0;         // m, distance between the wall rows before
  double height_after = 0.0;          // m, and after
  double mean_sweeps = 0.0;           // -, NLGS sweeps per step
  std::int64_t capped_steps = 0;
  double wall_s = 0.0;                // s
  std::int64_t glued_lower = 0, glued_upper = 0;  // particles cut into the walls (walls.<name>.cut_depth)
  friend bool operator==(const PreparationSummary&, const PreparationSummary&) = default;
};

// The figures of a run for run.json.
// The speed of this segment's shear steps (a restart's own segment only), from core::step's phase timers.
struct Performance {
  int threads = 1;
  std::int64_t steps = 0;                                 // shear steps timed
  std::vector<std::pair<std::string, double>> phase_s;    // s, per phase (core::phase_names order)
  double sweeps = 0.0;                                    // NLGS sweeps, summed over the steps
  double contact_sweeps = 0.0;                            // sum over steps of sweeps x (contacts + bonds)
  double checks = 0.0;                                    // Quad check passes, summed over the steps
  double damage_passes = 0.0;                             // checks at which the damage changed, summed
  double first_converged = 0.0;                           // sweeps to a step's first converged check, summed
  std::int64_t refresh_limited = 0;                       // steps that ended at core::max_refreshes (damage
                                                          // possibly not converged to solver.damage_tol)
  std::int64_t quad_unmet = 0;                            // steps that ended below the cap on a state failing
                                                          // Quad on its final operators (core::StepStats)
  double restarts = 0.0;                                  // accelerated solves: history drops, summed
  double solve_s() const;                                 // s, the "solve" phase
  double step_s() const;                                  // s, all phases
};

struct RunSummary {
  RunStatus status = RunStatus::completed;
  std::string run_id;                 // the run's (new_run_id); its checkpoints carry it too
  std::string message;                // why it stopped (empty when completed)
  double wall_s = 0.0;                // s, wall-clock time of the run
  std::int64_t steps_done = 0;
  std::int64_t steps_planned = 0;
  double t_end = 0.0;                 // s, simulated time reached
  double mean_sweeps = 0.0;           // -, NLGS sweeps per step, mean over the steps done
  int max_sweeps = 0;                 // -, most NLGS sweeps in one step
  std::int64_t capped_steps = 0;      // steps that reached the sweep cap
  std::int64_t series_rows = 0;       // rows written to series.csv
  std::int64_t snapshots = 0;         // snapshot files written
  std::vector<std::string> warnings;  // deck and run warnings, as printed
  PreparationSummary preparation;
  // The segments of a restarted run, oldest first, each a JSON object {"command_line", "first_step",
  // "last_step", "wall_time_s", "status"}; empty for a run of one segment.
  std::vector<std::string> segments;
  bool checkpoint = false;            // a checkpoint of the last state is in the output directory
  Performance performance;
};

// Writes `dir`/run.json atomically. Layout: {"status", "run_id", ("pid", "host" while running), "message", "version", "command_line", "deck",
// "wall_time_s", "steps_done", "steps_planned", "simulated_time_s", "nlgs": {"mean_sweeps", "max_sweeps",
// "capped_steps"}, "series_rows", "snapshots", "warnings": [...], with a preparation "preparation": {"at_rest",
// "steps", "simulated_time_s", "h_s", "E_kin_J", "E_ref_J", "rest_fraction", "height_before_m",
// "height_after_m", "mean_sweeps", "capped_steps", "wall_time_s"}, "checkpoint" (bool), "segments": [...],
// "performance": {"threads", "steps", "ms_per_step", "sweeps_per_step", "ns_per_contact_sweep",
// "rest_in_sweeps" (the time of everything but the solve, in sweeps), "sweeps_to_first_converged" (per step, the
// sweeps before its first check that met tol; the rest of its sweeps re-converge after a damage refresh), "checks_per_step",
// "damage_passes_per_step", "refresh_limited_steps" (steps whose damage was refreshed core::max_refreshes
// times, the last one still changing bonds), "quad_unmet_steps" (steps that ended below the cap on a state failing
// Quad on its final operators: 0 by construction, a witness), "restarts_per_step" (accelerated solves), "phase_s": {"<phase>": s}},
// and "resolved": {"path": {"value", "unit"}}}.
// A resolved value is written as a JSON number when its text is a JSON number, as a boolean for
// true/false, as a string otherwise. Non-finite numbers are written as null. Creates `dir` if missing.
void write_run_json(const std::filesystem::path& dir, const RunInfo& info, const RunSummary& summary);

// A new run id: 16 hex digits from std::random_device, the clock and the pid (what tells two runs into one
// folder apart).
std::string new_run_id();
// The "run_id" of `dir`/run.json; empty when there is none (no file, or one of an earlier build).
std::string run_json_id(const std::filesystem::path& dir);
// A top-level scalar of `dir`/run.json as text (a string's contents, a number's digits), e.g. "status",
// "steps_done"; empty when the file or the key is missing.
std::string run_json_value(const std::filesystem::path& dir, std::string_view key);

// JSON helpers, exposed for tests: a quoted, escaped string literal; a number (shortest exact
// round-trip text, null if not finite).
std::string json_string(std::string_view text);
std::string json_number(double value);

}  // namespace tribo::io
