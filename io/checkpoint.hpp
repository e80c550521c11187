// Checkpoints: everything the next step of a run needs, and where the run's outputs stood, in one HDF5
// file (OUT/checkpoint.h5, the one before kept as checkpoint.prev.h5), so that `tribosim run --restart`
// continues the run bit for bit.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/prepare.hpp"
#include "core/state.hpp"
#include "io/deck.hpp"
#include "io/snapshot.hpp"
#include "io/summary.hpp"

namespace tribo::io {

// 3: sealed (the FNV-1a hash of every byte after the HDF5 user block, written into it). 4: the heat's carried
// deficits and the cohesion's stored energy (docs/model.md §5, §8); earlier versions are refused (their heat
// and D_contact were booked otherwise, so a restart from one would not continue the same run).
inline constexpr std::int64_t checkpoint_format_version = 4;

// Where the outputs of the run stood at the checkpoint, and its bookkeeping so far.
struct RunProgress {
  std::string run_id;              // the run's (io::new_run_id, also in run.json): a restart continues only it
  std::int64_t series_rows = 0;    // rows in series.csv (header excluded)
  std::int64_t series_bytes = 0;   // its size in bytes
  std::uint64_t series_hash = 0;   // FNV-1a of those bytes (SeriesWriter::hash): a restart checks them
  std::int64_t last_series = -1;   // step of the last row, of the last snapshot
  std::int64_t last_snap = -1;
  std::vector<SnapshotWriter::Entry> snapshots;
  std::int64_t sweeps_total = 0;   // NLGS sweeps over the steps done
  std::int64_t max_sweeps = 0;
  std::int64_t capped_steps = 0;
  double wall_s = 0.0;             // wall time of the earlier segments and this one so far
  std::vector<std::string> segments;  // one JSON object per segment of the run, for run.json
  // The run's preparation as run.json reports it (none: the run had none, or the checkpoint is of an earlier
  // build), so that a restarted run's run.json still has it.
  std::optional<PreparationSummary> preparation;
  friend bool operator==(const RunProgress&, const RunProgress&) = default;
};

// The identity of a deck for restarts: a hash of its resolved keys, except those a restart may change
// (time.duration, time.steps, output.*, limits.*); and the text it was made from.
struct DeckIdentity {
  std::uint64_t hash = 0;
  std::string text;  // "key = value unit" lines
};
DeckIdentity deck_identity(const RunConfig& config);

// What a checkpoint file holds besides the state.
struct CheckpointInfo {
  std::string version;                       // tribosim's
  DeckIdentity deck;
  std::optional<core::PreparedSample> prepared;  // the sample the shear stage was built from
  RunProgress progress;
};

// Writes OUT/checkpoint.h5 atomically, the previous one renamed to checkpoint.prev.h5 first.
void write_checkpoint(const std::filesystem::path& dir, const core::Scene& scene, const core::State& state,
                      const CheckpointInfo& info);

// The newest readable checkpoint of `dir` (checkpoint.h5, else checkpoint.prev.h5), or nullopt when there
// is none. Throws std::runtime_error on a file of another format version.
struct LoadedCheckpoint {
  std::filesystem::path path;
  CheckpointInfo info;
  std::int64_t step = 0;
  std::string skipped;  // why the newer checkpoint.h5 was not used (empty: it was), for a warning
};
std::optional<LoadedCheckpoint> find_checkpoint(const std::filesystem::path& dir);
// One checkpoint file, checked as find_checkpoint checks each (seal, format); std::runtime_error when it is
// missing, not a regular file, damaged or of another format.
LoadedCheckpoint read_checkpoint(const std::filesystem::path& path);

// Restores the checkpoint's state into `state`, which must be the initial state of the same scene (same
// bodies, bonds and thermal nodes: std::runtime_error otherwise).
void restore_state(const std::filesystem::path& checkpoint, const core::Scene& scene, core::State& state);

}  // namespace tribo::io
