// Deck loading: YAML deck + --set overrides -> validated, SI, immutable Scene and initial State.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/prepare.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

namespace tribo::io {

// One problem in a deck, located in the file (1-based line and column; 0 when not located). Overrides are
// located as file "--set", line = which --set (1-based), column in its "key.path=value" text.
struct DeckError {
  std::string file;
  int line = 0, column = 0;
  std::string key;      // dotted key path, may be empty
  std::string message;

  // "file:line:col: key.path: message"
  std::string str() const;
};

// Every error (and the warnings) of a deck, thrown once after the whole deck was checked.
class DeckErrors : public std::runtime_error {
 public:
  DeckErrors(std::vector<DeckError> errors, std::vector<DeckError> warnings);
  std::vector<DeckError> errors;
  std::vector<DeckError> warnings;
};

struct OutputConfig {
  double series_interval = 0;    // s, 0 = no time series
  double snapshot_interval = 0;  // s, 0 = no snapshots
  bool contacts = false;         // contact network in snapshots
  bool prepared = false;         // write the prepared sample to prepared.h5
  bool checkpoint = false;       // the deck asked for checkpoints (output.checkpoint)
  double checkpoint_interval = 0;       // s of simulated time, 0 = none
  double checkpoint_wall_interval = 0;  // s of wall time, 0 = none
  double max_energy_error = 0;          // -, checks.energy_error; 0 = not checked
  bool stop_on_energy_error = false;    // checks.on_energy_error = stop
};

// The preparation stage of a deck (docs/model.md §6): its own scene (the deck's packing and walls, the
// stage's laws and y drives, no bonds, no heat) and when it ends.
struct PreparationConfig {
  core::PreparationSettings settings;  // the deck's preparation section as read (io/settings.hpp)
  core::Scene scene;
  core::State state;
  core::RestCriterion rest;
  core::Index lower = -1, upper = -1;  // the walls, by index
  // m, per wall (lower, upper): the cut of walls.<name>.cut_depth, applied to the compacted sample before
  // it is bonded (core::cut_walls; 0: none)
  std::array<double, 2> cut_depth{};
};

// One schema key as resolved: its value in SI (text; "" when absent) and whether the default was used.
struct ResolvedEntry {
  std::string path;
  std::string value_si;
  std::string unit_si;   // "" for dimensionless or non-numeric keys
  bool defaulted = false;
};

struct RunConfig {
  core::Scene scene;
  core::State state;
  OutputConfig output;
  std::string deck_path;
  std::string title;
  std::vector<ResolvedEntry> resolved;  // every schema key, in schema order
  std::vector<DeckError> warnings;
  double area_fraction = 0;             // -, the packing's, or 0 when not defined
  bool packing_relaxed = true;          // false: a random packing as placed, not relaxed (LoadOptions); only
                                        // for a description, never for a run
  std::string packing_kind;             // "random", "lattice", "file", or "prepared" (built from a PreparedSample)
  // With a preparation section: the stage to run first. `scene` and `state` are then the shear stage as
  // it would start from the unprepared packing (what `check` describes); after the stage, the run rebuilds
  // them from the prepared sample with load_deck_text(deck_text, deck_path, overrides, &sample).
  std::optional<PreparationConfig> preparation;
  std::string deck_text;
  std::vector<std::string> overrides;
  // The disk files the deck read (packing.file, walls.*.file) and the FNV-1a hash of their disks (x, y, r):
  // part of the restart identity, so a file edited between two segments is another deck.
  std::vector<std::pair<std::string, std::uint64_t>> file_hashes;
  // Those files' paths, as opened (absolute, or the deck's folder's): a run never removes one of them.
  std::vector<std::filesystem::path> input_files;
};

// What a deck can be: at most this many bytes, flow collections nested at most this deep, at most this many
// YAML nodes once aliases are expanded (a "billion laughs" deck is refused before it is walked).
inline constexpr std::size_t max_deck_bytes = 4u << 20;
inline constexpr int max_deck_depth = 32;
inline constexpr std::size_t max_deck_nodes = 200000;
// Every real value of a deck, in SI, is 0 or has a magnitude in [min_magnitude_si, max_magnitude_si].
inline constexpr double min_magnitude_si = 1e-60, max_magnitude_si = 1e60;
// A random packing's cell is at most this many mean radii wide and high.
inline constexpr double max_cell_radii = 1e7;
// At most this many time steps in a run (a run of more would take centuries).
inline constexpr double max_steps = 1e13;

// The deck file's text: a regular file (not a directory, FIFO or device) of at most max_deck_bytes (one
// byte more is read to say it is larger). Throws DeckErrors naming the file.
std::string read_deck_file(const std::string& path);

// Refuses (DeckErrors, located) a text that cannot be a deck: larger than max_deck_bytes, a NUL byte,
// invalid UTF-8, flow collections nested deeper than max_deck_depth.
void check_deck_text(const std::string& text, const std::string& path);

// The memory a run of a scene of `n_disks` disks needs at its peak, in bytes (state, workspace, contact
// lists, the packing generator, snapshot buffers; `heat`: the thermal network and its factorization).
// `check` prints it; a deck whose estimate exceeds limits.memory is refused before anything is allocated.
// Measured peaks (VmHWM, build/native, 2 us runs): 18.5 MB for the quickstart (232 disks), 27 MB for cell.yaml
// (6518 disks, heat), 78 MB for a 300 x 300 lattice, 112 MB for the 300 x 300 plate (implicit heat): the
// estimate is 1.2-1.8 times these.
inline constexpr double base_bytes = 20e6, per_disk_bytes = 1200.0, per_disk_heat_bytes = 800.0;
double estimated_memory_bytes(double n_disks, bool heat);
// How many random packings this process has generated (a load whose packing keys equal the last load's
// reuses its packing, bit for bit: what keeps a sweep's validation of many points fast).
std::int64_t random_packings_generated();
// A packing file's disks may overlap by at most this fraction of the smaller radius (a compacted sample
// has overlaps of a few % up to ~16 % of a radius here; more than half a radius is a broken file).
inline constexpr double max_file_overlap = 0.5;

// Steps between two outputs at `interval` (0: never): round(interval / h), at least 1, and clamped so
// that an interval longer than any run never overflows. run and check count outputs with it.
std::int64_t output_every_steps(double interval, double h);
// Outputs of a run of `n_steps`: at step 0, every `every` steps, and at the end when it is not one of those.
std::int64_t output_count(std::int64_t every, std::int64_t n_steps);

// What loading builds beyond validating: a run needs all of it; `check` describes the scene without relaxing
// a random packing (its radii, counts and area fraction are the same; its centres overlap) unless asked.
struct LoadOptions {
  bool relax_packing = true;
};

// Read, validate and build a deck. `overrides` are "key.path=value" texts (the --set arguments), applied
// before validation; values are YAML scalars. Reads only the deck and its packing file; writes nothing.
// Throws DeckErrors with every error found.
RunConfig load_deck(const std::string& path, const std::vector<std::string>& overrides, const LoadOptions& options = {});

// The same from deck text (`path` names it in messages and locates relative packing files). With
// `prepared`, its disks and wall distance replace the deck's packing and the preparation (already done) is
// not built: the shear stage that starts from a prepared sample.
RunConfig load_deck_text(const std::string& text, const std::string& path,
                         const std::vector<std::string>& overrides, const core::PreparedSample* prepared = nullptr,
                         const LoadOptions& options = {});

}  // namespace tribo::io
