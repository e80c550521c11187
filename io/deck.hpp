// Deck loading: YAML deck + --set overrides -> validated, SI, immutable Scene and initial State.
#pragma once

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
};

// The preparation stage of a deck (docs/model.md §6): its own scene (the deck's packing and walls, the
// stage's laws and y drives, no bonds, no heat) and when it ends.
struct PreparationConfig {
  core::Scene scene;
  core::State state;
  core::RestCriterion rest;
  core::Index lower = -1, upper = -1;  // the walls, by index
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
  std::string packing_kind;             // "random", "lattice", "file", or "prepared" (built from a PreparedSample)
  // With a preparation section: the stage to run first. `scene` and `state` are then the shear stage as
  // it would start from the unprepared packing (what `check` describes); after the stage, the run rebuilds
  // them from the prepared sample with load_deck_text(deck_text, deck_path, overrides, &sample).
  std::optional<PreparationConfig> preparation;
  std::string deck_text;
  std::vector<std::string> overrides;
};

// Read, validate and build a deck. `overrides` are "key.path=value" texts (the --set arguments), applied
// before validation; values are YAML scalars. Reads only the deck and its packing file; writes nothing.
// Throws DeckErrors with every error found.
RunConfig load_deck(const std::string& path, const std::vector<std::string>& overrides);

// The same from deck text (`path` names it in messages and locates relative packing files). With
// `prepared`, its disks and wall distance replace the deck's packing and the preparation (already done) is
// not built: the shear stage that starts from a prepared sample.
RunConfig load_deck_text(const std::string& text, const std::string& path,
                         const std::vector<std::string>& overrides, const core::PreparedSample* prepared = nullptr);

}  // namespace tribo::io
