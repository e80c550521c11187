// The deck schema: one declaration per key (type, unit, default, range, doc) that validation, `tribosim
// check`, `tribosim schema` and docs/deck.md all read.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/units.hpp"

namespace tribo::io {

enum class Type { real, integer, boolean, string, choice, path };

// Name of a type as printed in the schema ("real", "integer", ...).
const char* type_name(Type t);

inline constexpr double no_limit = std::numeric_limits<double>::infinity();

struct KeySpec {
  std::string path;                         // dotted key path, e.g. "time.h"
  Type type = Type::real;
  Dimension dim;                            // for reals: the dimension the value must have
  std::string unit_hint;                    // unit shown in docs and in "needs a unit" messages, e.g. "mm"
  std::optional<std::string> default_text;  // default in deck units (or a rule, when `derived`)
  double min = -no_limit, max = no_limit;   // allowed range, SI
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;         // for Type::choice
  std::string doc;                          // one line
  bool required = false;                    // must always be given
  std::vector<std::string> required_for;    // packing kinds for which the key must be given
  std::vector<std::string> kinds;           // packing kinds that use the key (empty: all)
  bool derived = false;                     // default_text is a rule computed from other keys
  double per_r_mean = 0.0;                  // > 0: the rule is this fraction of the mean particle radius
};

// Every key of a deck, in document order.
const std::vector<KeySpec>& schema();

// The spec of a key path, or nullptr.
const KeySpec* find_key(std::string_view path);

// True when `path` is a section (a map holding keys), e.g. "walls.lower" or "walls.lower.law".
bool is_section(std::string_view path);

// The names directly under a section ("" is the root), in schema order: keys and sub-sections.
std::vector<std::string> children_of(std::string_view section);

// The range as text, e.g. "> 0", "[0.5, 1]", "[0, 0.5)", or "" when unbounded.
std::string range_text(const KeySpec& spec);

// A value in SI as text, %g style, with the SI unit when dimensional ("1e-08 s").
std::string format_si(double value, Dimension d);

// A double printed with %.*g.
std::string format_g(double value, int precision = 6);

}  // namespace tribo::io
