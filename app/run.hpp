// Runs a validated deck: the time loop, the outputs it asked for, progress, failure and interruption.
#pragma once

#include <filesystem>
#include <string>

#include "core/team.hpp"
#include "io/deck.hpp"

namespace tribo::app {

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

// SIGINT, SIGTERM and SIGHUP set core::stop_request from now on (call once, before reading the deck);
// SIGXFSZ is ignored, so a file-size limit is an error of the write, not a kill.
void install_stop_signals();

}  // namespace tribo::app
