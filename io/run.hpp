// Runs a validated deck: the output folder, the preparation, the shear through core::drive with the outputs it
// asked for as observers, progress, failure, interruption and restart; and check --probe. The command line
// (app/) only calls these.
#pragma once

#include <filesystem>
#include <string>

#include "core/team.hpp"
#include "io/deck.hpp"

namespace tribo::io {

// Exit codes of tribosim (documented in README.md).
inline constexpr int exit_ok = 0;
inline constexpr int exit_bad_input = 2;       // bad deck or usage
inline constexpr int exit_numerical = 3;       // numerical failure: NaN, runaway, solver cap as error
inline constexpr int exit_restart = 75;        // EX_TEMPFAIL: stopped on request (a signal), checkpoint written: restart me
inline constexpr int exit_output = 74;         // EX_IOERR: an output could not be written (full disk, directory gone)
inline constexpr int exit_interrupted = 130;   // a signal before the run started (deck, packing): nothing written

struct RunOptions {
  std::filesystem::path out_dir;   // where the results go (created when the run starts)
  std::string command_line;        // for provenance in run.h5 and run.json
  bool progress = true;            // progress line on stderr
  double progress_interval = 0.0;  // s between progress lines (0: 1 s on a terminal, 60 s otherwise)
  bool prepare_only = false;       // run the deck's preparation only and write prepared.h5 (tribosim prepare)
  bool restart = false;            // continue the run in out_dir from its newest checkpoint (run --restart)
  bool overwrite = false;          // a fresh run into a folder with another run's outputs removes them first
  core::Team* team = nullptr;      // threads the solver splits over (--threads; nullptr: one)
};

// Runs `config` to its end (first its preparation, if the deck has one); returns the process exit code
// (0, 3 numerical failure or a preparation that did not come to rest, 130 interrupted).
int run_deck(io::RunConfig& config, const RunOptions& options);

// Seconds between two progress lines: options.progress_interval, else 1 on a terminal and 60 otherwise (a
// log file).
double progress_seconds(const RunOptions& options, bool tty);

// tribosim check --probe: runs the deck's preparation (if any) and the first `steps` steps of its shear in
// memory, writing nothing, and prints the wall time they took and the projection of the whole run (the
// preparation plus n_steps at the probe's cost per step). Returns the exit code (0; 3, 130 as run_deck).
int probe_deck(io::RunConfig& config, std::int64_t steps, const RunOptions& options);

}  // namespace tribo::io
