// Text for humans from the deck machinery: `tribosim check` (the resolved scene), `tribosim schema` (every
// key) and docs/deck.md (the schema as markdown).
#pragma once

#include <cstdint>
#include <string>

#include "io/deck.hpp"

namespace tribo::io {

// Rough sizes of a run, for `tribosim check`.
struct RunEstimate {
  std::int64_t series_rows = 0;      // time-series rows (t = 0 included)
  std::int64_t snapshots = 0;        // snapshots (t = 0 included)
  double memory_bytes = 0;           // B, ~200 B per disk + 200 B per expected contact (3 per disk)
  double output_bytes = 0;           // B, see estimate_run
};

RunEstimate estimate_run(const RunConfig& config);

// The resolved scene: particle and wall counts, laws, h, theta, steps, simulated time, outputs and their
// counts, estimated memory and output size, area fraction, warnings.
std::string describe_scene(const RunConfig& config);

// Every deck key with type, unit, default, range and doc (plain text, for `tribosim schema`).
std::string schema_text();

// The schema as markdown: docs/deck.md is exactly this (`tribosim schema --markdown > docs/deck.md`).
std::string schema_markdown();

}  // namespace tribo::io
