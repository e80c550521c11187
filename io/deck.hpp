// Deck loading: YAML deck + --set overrides -> validated, SI, immutable Scene and initial State.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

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
  std::string packing_kind;             // "random", "lattice" or "file"
};

// Read, validate and build a deck. `overrides` are "key.path=value" texts (the --set arguments), applied
// before validation; values are YAML scalars. Reads only the deck and its packing file; writes nothing.
// Throws DeckErrors with every error found.
RunConfig load_deck(const std::string& path, const std::vector<std::string>& overrides);

// The same from deck text (`path` names it in messages and locates relative packing files).
RunConfig load_deck_text(const std::string& text, const std::string& path,
                         const std::vector<std::string>& overrides);

}  // namespace tribo::io
