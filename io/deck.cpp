// Deck loading: the tree with marks and the --set overrides (io/deck_tree) -> per-key checks against the
// schema -> cross-field checks -> Scene and initial State. Every error is collected and thrown once.
#include "io/deck.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "core/assemble.hpp"
#include "core/measure.hpp"
#include "core/packing.hpp"
#include "core/stop.hpp"
#include "io/deck_tree.hpp"
#include "io/disk_file.hpp"
#include "io/schema.hpp"
#include "io/units.hpp"

namespace tribo::io {

std::string DeckError::str() const {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line) + ":" + std::to_string(column);
  out += ": ";
  if (!key.empty()) out += key + ": ";
  return out + message;
}

namespace {

std::string join_errors(const std::vector<DeckError>& errors) {
  std::string out;
  for (const auto& e : errors) {
    if (!out.empty()) out += '\n';
    out += e.str();
  }
  return out;
}

}  // namespace

DeckErrors::DeckErrors(std::vector<DeckError> errors_, std::vector<DeckError> warnings_)
    : std::runtime_error(join_errors(errors_)), errors(std::move(errors_)), warnings(std::move(warnings_)) {}

namespace {


// Optimal-string-alignment edit distance (a transposition costs 1), case-insensitive.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> d((n + 1) * (m + 1));
  auto at = [&](std::size_t i, std::size_t j) -> std::size_t& { return d[i * (m + 1) + j]; };
  for (std::size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (std::size_t j = 0; j <= m; ++j) at(0, j) = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      at(i, j) = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1])) {
        at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);
      }
    }
  }
  return at(n, m);
}

// One key's value once checked: the SI number (reals), the integer, the flag or the text.
struct Value {
  double real = 0.0;       // SI
  long long integer = 0;
  bool boolean = false;
  std::string text;        // raw scalar text (strings, choices, paths; echo of the others)
  Mark mark;               // where the value is (a default: the parent's mark)
  bool defaulted = false;
};

constexpr long long max_integer = 2147483647;

// ---------------------------------------------------------------------------------------------------------
// The loader: one pass per phase, errors collected in `errors`.

class Loader {
 public:
  Loader(std::string path, std::vector<std::string> overrides, const core::PreparedSample* prepared)
      : path_(std::move(path)), overrides_(std::move(overrides)), prepared_(prepared) {}

  RunConfig run(const std::string& text) {
    // Phases 1 and 2 (io/deck_tree): the YAML into our tree, then the --set overrides, before any check.
    if (!read_deck_tree(text, path_, overrides_, root_, errors_)) throw_errors();
    // Phase 3: every key against the schema; Phase 4: defaults.
    walk(root_, "");
    apply_defaults();
    // Phase 5: rules between keys.
    check_requirements();
    check_walls();
    check_preparation();
    check_laws();
    check_time_and_outputs();
    check_packing_fraction();
    if (!errors_.empty()) throw_errors();
    // Phase 6: the scene.
    RunConfig config = build();
    if (!errors_.empty()) throw_errors();
    config.warnings = sorted(warnings_);
    return config;
  }

 private:
  // ---- error bookkeeping ----
  void error(const Mark& m, const std::string& key, const std::string& message) {
    errors_.push_back(DeckError{m.file, m.line, m.column, key, message});
  }
  void warning(const Mark& m, const std::string& key, const std::string& message) {
    warnings_.push_back(DeckError{m.file, m.line, m.column, key, message});
  }
  std::vector<DeckError> sorted(std::vector<DeckError> list) const {
    std::stable_sort(list.begin(), list.end(), [&](const DeckError& a, const DeckError& b) {
      const bool a_set = a.file != path_, b_set = b.file != path_;
      if (a_set != b_set) return !a_set;
      if (a.line != b.line) return a.line < b.line;
      return a.column < b.column;
    });
    return list;
  }
  [[noreturn]] void throw_errors() { throw DeckErrors(sorted(errors_), sorted(warnings_)); }

  // ---- Phase 3: keys against the schema ----
  void walk(const Node& map, const std::string& prefix) {
    for (const auto& e : map.entries) {
      const std::string full = prefix.empty() ? e.key : prefix + "." + e.key;
      if (const KeySpec* spec = find_key(full)) {
        present_.insert(full);
        if (auto v = parse_leaf(*spec, e.value)) {
          values_[full] = std::move(*v);
        } else {
          invalid_.insert(full);
        }
      } else if (is_section(full)) {
        present_.insert(full);
        if (e.value.kind == Node::Kind::map) {
          walk(e.value, full);
        } else if (e.value.kind != Node::Kind::null) {
          error(e.value.mark, full, std::string("expected a section of keys (") + join(children_of(full)) +
                                        "), got " + describe_node(e.value));
          invalid_.insert(full);
        }
      } else {
        error(e.key_mark, full, unknown_key_message(e.key, prefix));
      }
    }
  }

  static std::string join(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
  }

  static std::string describe_node(const Node& n) {
    if (n.kind == Node::Kind::scalar) return "'" + n.text + "'";
    return kind_word(n.kind);
  }

  std::string unknown_key_message(const std::string& key, const std::string& prefix) {
    const std::vector<std::string> valid = children_of(prefix);
    const std::size_t limit = key.size() <= 3 ? 1 : (key.size() <= 8 ? 2 : 3);
    std::string best;
    std::size_t best_d = limit + 1;
    for (const auto& v : valid) {
      const std::size_t d = edit_distance(key, v);
      if (d < best_d) {
        best_d = d;
        best = v;
      }
    }
    if (!best.empty()) {
      // a misspelled section: don't also report its keys as missing
      misspelled_.insert(prefix.empty() ? best : prefix + "." + best);
      return "unknown key '" + key + "'; did you mean '" + best + "'?";
    }
    return "unknown key '" + key + "'; valid keys here: " + join(valid);
  }

  // Check one value against its spec; nullopt (with an error) when wrong.
  std::optional<Value> parse_leaf(const KeySpec& spec, const Node& node) {
    Value v;
    v.mark = node.mark;
    if (node.kind != Node::Kind::scalar) {
      error(node.mark, spec.path, "expected " + expected_phrase(spec) + ", got " + kind_word(node.kind));
      return std::nullopt;
    }
    v.text = node.text;
    const Problem problem = parse_text(spec, node.text, v);
    if (!problem.message.empty()) {
      Mark at = node.mark;
      if (problem.offset >= 0) at.column += problem.offset + (node.quoted ? 1 : 0);
      error(at, spec.path, problem.message);
      return std::nullopt;
    }
    return v;
  }

  static std::string expected_phrase(const KeySpec& spec) {
    switch (spec.type) {
      case Type::real: return "a number";
      case Type::integer: return "an integer";
      case Type::boolean: return "true or false";
      case Type::string: return "a text";
      case Type::choice: return "one of " + join(spec.choices);
      case Type::path: return "a file path";
    }
    return "a value";
  }

  // What is wrong with a scalar: the message ("" = fine) and, for unit errors, the offending character.
  struct Problem {
    std::string message;
    int offset = -1;  // byte offset in the scalar, -1 = report at the value
  };

  // Parse scalar text into `v` by the spec's type, unit and range.
  static Problem parse_text(const KeySpec& spec, const std::string& t, Value& v) {
    switch (spec.type) {
      case Type::real: {
        Quantity q;
        try {
          q = parse_quantity(t);
        } catch (const UnitError& e) {
          if (std::string_view(e.what()) == "expected a number") return {"expected a number, got '" + t + "'"};
          return {"cannot read '" + t + "': " + e.what(), static_cast<int>(e.offset)};
        }
        if (!(q.dim == spec.dim)) {
          if (q.dim.dimensionless()) {
            std::string number = t;
            while (!number.empty() && (number.back() == ' ' || number.back() == '\t')) number.pop_back();
            return {"needs a unit, e.g. '" + number + " " + spec.unit_hint + "'"};
          }
          return {"expected " + dimension_phrase(spec.dim) + ", got " + dimension_phrase(q.dim)};
        }
        v.real = q.value_si;
        // Far outside any physical scale of the model, a value only overflows or underflows the products it
        // enters (a mass r^2 rho L_z, an energy C T0): refused whatever the key's own range.
        if (v.real != 0.0 && !(std::fabs(v.real) >= min_magnitude_si && std::fabs(v.real) <= max_magnitude_si)) {
          return {"'" + t + "' is " + format_si(v.real, spec.dim) + ": outside what tribosim computes with (a magnitude in SI from " +
                  format_g(min_magnitude_si) + " to " + format_g(max_magnitude_si) + ")"};
        }
        return {range_error(spec, v.real, t)};
      }
      case Type::integer: {
        const std::size_t sign = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
        const bool digits = t.size() > sign && std::all_of(t.begin() + static_cast<std::ptrdiff_t>(sign), t.end(),
                                                           [](char c) { return c >= '0' && c <= '9'; });
        if (!digits) return {"expected an integer, got '" + t + "'"};
        long long n = 0;
        const char* begin = t.data() + (t[0] == '+' ? 1 : 0);
        const auto res = std::from_chars(begin, t.data() + t.size(), n);
        if (res.ec != std::errc() || n > max_integer || n < -max_integer) {
          return {"integer too large, got '" + t + "'"};
        }
        v.integer = n;
        return {range_error(spec, static_cast<double>(n), t)};
      }
      case Type::boolean: {
        if (t == "true" || t == "True" || t == "TRUE") {
          v.boolean = true;
        } else if (t == "false" || t == "False" || t == "FALSE") {
          v.boolean = false;
        } else {
          return {"expected true or false, got '" + t + "'"};
        }
        return {};
      }
      case Type::choice: {
        if (std::find(spec.choices.begin(), spec.choices.end(), t) == spec.choices.end()) {
          return {"expected one of " + join(spec.choices) + ", got '" + t + "'"};
        }
        return {};
      }
      case Type::path:
        if (t.empty()) return {"expected a file path, got ''"};
        return {};
      case Type::string: return {};
    }
    return {};
  }

  static std::string range_error(const KeySpec& spec, double value, const std::string& t) {
    const bool below = std::isfinite(spec.min) && (spec.min_exclusive ? value <= spec.min : value < spec.min);
    const bool over = std::isfinite(spec.max) && (spec.max_exclusive ? value >= spec.max : value > spec.max);
    if (!below && !over) return "";
    const std::string name = leaf_of(spec.path);
    const std::string range = range_text(spec);
    if (std::isfinite(spec.min) && std::isfinite(spec.max)) return name + " must be in " + range + ", got " + t;
    return "must be " + range + ", got " + t;
  }

  // ---- Phase 4: fixed defaults for keys not given ----
  void apply_defaults() {
    for (const auto& spec : schema()) {
      if (!spec.default_text || spec.derived || present_.count(spec.path) != 0) continue;
      Value v;
      v.text = *spec.default_text;
      v.defaulted = true;
      const Problem problem = parse_text(spec, v.text, v);
      if (!problem.message.empty()) {
        throw std::logic_error("schema default of " + spec.path + " does not parse: " + problem.message);
      }
      v.mark = mark_of_section(parent_of(spec.path));
      values_[spec.path] = std::move(v);
    }
  }

  // ---- accessors ----
  bool given(const std::string& p) const { return present_.count(p) != 0 && values_.count(p) != 0; }
  bool present(const std::string& p) const { return present_.count(p) != 0; }
  bool valid(const std::string& p) const { return values_.count(p) != 0; }
  bool bad(const std::string& p) const { return invalid_.count(p) != 0; }
  const Value& value(const std::string& p) const { return values_.at(p); }
  double real(const std::string& p) const { return values_.at(p).real; }
  long long integer(const std::string& p) const { return values_.at(p).integer; }
  const std::string& text(const std::string& p) const { return values_.at(p).text; }

  // The node of a section, or nullptr.
  const Node* section_node(const std::string& path) const {
    if (path.empty()) return &root_;
    const Node* cur = &root_;
    for (const auto& s : split_path(path)) {
      if (cur->kind != Node::Kind::map) return nullptr;
      cur = cur->find(s);
      if (cur == nullptr) return nullptr;
    }
    return cur;
  }
  bool section_exists(const std::string& path) const { return section_node(path) != nullptr; }

  // Where to report something about a section: the section itself, else its nearest existing ancestor.
  Mark mark_of_section(const std::string& path) const {
    std::string p = path;
    for (;;) {
      if (const Node* n = section_node(p)) return n->mark;
      if (p.empty()) return root_.mark;
      p = parent_of(p);
    }
  }
  bool under_bad_section(const std::string& path) const {
    for (std::string p = parent_of(path); !p.empty(); p = parent_of(p)) {
      if (invalid_.count(p) != 0 || (misspelled_.count(p) != 0 && !present(p))) return true;
    }
    return false;
  }
  void missing(const std::string& key_path, const std::string& detail = "") {
    if (under_bad_section(key_path)) return;
    error(mark_of_section(parent_of(key_path)), key_path,
          "missing required key '" + leaf_of(key_path) + "'" + (detail.empty() ? "" : " (" + detail + ")"));
  }

  std::string packing_kind() const { return valid("packing.kind") ? text("packing.kind") : ""; }

  static bool contains(const std::vector<std::string>& list, const std::string& s) {
    return std::find(list.begin(), list.end(), s) != list.end();
  }

  // ---- Phase 5: requirements by packing kind ----
  void check_requirements() {
    const std::string kind = packing_kind();
    for (const auto& spec : schema()) {
      const bool needed = spec.required || (!kind.empty() && contains(spec.required_for, kind));
      if (needed && !present(spec.path) && !valid(spec.path)) missing(spec.path);
    }
    if (kind.empty()) return;
    // keys another packing kind uses are ignored (walls: see check_walls)
    for (const auto& spec : schema()) {
      if (spec.kinds.empty() || contains(spec.kinds, kind) || !present(spec.path)) continue;
      if (spec.path.rfind("walls.", 0) == 0) continue;
      warning(value_or_section_mark(spec.path), spec.path, "ignored by a " + kind + " packing");
    }
  }

  Mark value_or_section_mark(const std::string& p) const {
    if (valid(p)) return value(p).mark;
    return mark_of_section(parent_of(p));
  }

  bool wall_exists(const std::string& name) const { return section_exists("walls." + name); }

  // The deck prepares its sample (docs/model.md §6): a preparation section, not switched off.
  bool preparing() const {
    return section_exists("preparation") && !(valid("preparation.enabled") && !value("preparation.enabled").boolean);
  }

  // Walls: only with random (both) and file (optional) packings; one drive per degree of freedom.
  void check_walls() {
    const std::string kind = packing_kind();
    const bool any_wall = section_exists("walls");
    if (kind == "lattice" && any_wall) {
      error(key_mark_of("walls"), "walls", "walls are not allowed with a lattice packing");
      return;
    }
    if (kind == "random") {
      for (const std::string name : core::cell_walls) {
        if (!wall_exists(name)) {
          error(mark_of_section("walls"), "walls." + name,
                "missing required section '" + name + "' (a random packing needs both walls)");
        }
      }
    }
    // (a file packing with walls needs packing.width and packing.height unless the file carries them:
    // checked once the file is read, in build())
    for (const std::string name : core::cell_walls) {
      if (!wall_exists(name)) continue;
      const std::string p = "walls." + name;
      for (const auto& [dof, drives] : dof_drives()) {
        one_drive(p + "." + dof, drives);
        if (present(p + "." + dof + ".ramp") && !present(p + "." + dof + ".force") &&
            !(dof == "y" && present(p + ".y.pressure"))) {
          warning(key_mark_of(p + "." + dof + ".ramp"), p + "." + dof + ".ramp",
                  "ignored: a ramp applies to a force or a pressure");
        }
      }
    }
  }

  // At most one of `drives` under the section `p`.
  void one_drive(const std::string& p, const std::vector<std::string>& drives) {
    std::vector<std::string> given_drives;
    for (const auto& d : drives) {
      if (present(p + "." + d)) given_drives.push_back(d);
    }
    if (given_drives.size() > 1) error(mark_of_section(p), p, "give only one of " + join(drives));
  }

  // Preparation (docs/model.md §6): a random or file packing between walls lower and upper; one y drive per
  // wall; a shear-stage ramp would unload the prepared sample at t = 0.
  void check_preparation() {
    if (!preparing() || prepared_ != nullptr) return;
    const std::string kind = packing_kind();
    if (kind != "random" && kind != "file") return;  // (kind-specific keys already warned about)
    if (!wall_exists(core::wall_role_lower) || !wall_exists(core::wall_role_upper)) {
      error(key_mark_of("preparation"), "preparation", "a preparation needs both walls, lower and upper");
      return;
    }
    for (const std::string name : core::cell_walls) {
      one_drive("preparation.walls." + name + ".y", dof_drives()[1].second);
      if (present("walls." + name + ".y.ramp")) {
        warning(key_mark_of("walls." + name + ".y.ramp"), "walls." + name + ".y.ramp",
                "with a preparation the sample is already under its load at t = 0; this ramp unloads it first");
      }
    }
  }

  static const std::vector<std::pair<std::string, std::vector<std::string>>>& dof_drives() {
    static const std::vector<std::pair<std::string, std::vector<std::string>>> drives{
        {"x", {"velocity", "force"}},
        {"y", {"velocity", "force", "pressure"}},
        {"rotation", {"velocity", "force"}}};
    return drives;
  }

  // The mark of a key (not its value) in the tree.
  Mark key_mark_of(const std::string& path) const {
    const Node* parent = section_node(parent_of(path));
    if (parent != nullptr) {
      for (const auto& e : parent->entries) {
        if (e.key == leaf_of(path)) return e.key_mark;
      }
    }
    return mark_of_section(parent_of(path));
  }

  // The law prefixes in use: the sample law, then each existing wall's.
  std::vector<std::string> law_prefixes() const {
    std::vector<std::string> out{"laws.sample"};
    if (packing_kind() != "lattice") {
      for (const std::string name : core::cell_walls) {
        if (wall_exists(name)) out.push_back("walls." + name + ".law");
      }
    }
    return out;
  }

  // The first wall (upper, then lower) whose y is pressure-driven, or "".
  std::string pressure_wall() const {
    for (const std::string name : {core::wall_role_upper, core::wall_role_lower}) {
      if (wall_exists(name) && present("walls." + name + ".y.pressure")) return name;
    }
    return "";
  }

  // Laws: gamma or eta, CZM parameters, parameters meaningless for the kind (warnings).
  void check_laws() {
    for (const auto& p : law_prefixes()) {
      if (!valid(p + ".kind")) continue;
      const std::string kind = text(p + ".kind");
      if (present(p + ".gamma") && present(p + ".eta")) {
        error(key_mark_of(p + ".eta"), p + ".eta", "give gamma or eta, not both");
      }
      if (present(p + ".eta") && pressure_wall().empty()) {
        error(key_mark_of(p + ".eta"), p + ".eta",
              "eta needs a wall with y.pressure (gamma = eta P d_mean depth)");
      }
      if (kind == "czm") {
        for (const std::string k : {"C_n", "C_t", "w"}) {
          if (!present(p + "." + k)) missing(p + "." + k, "a czm law needs it");
        }
      }
      std::vector<std::string> unused;
      if (kind == "coulomb") {
        unused = {"gamma", "eta", "d_w", "C_n", "C_t", "w", "b", "beta_break", "bond_distance", "loss_gap"};
      }
      if (kind == "cohesive") unused = {"C_n", "C_t", "w", "b", "beta_break", "bond_distance", "loss_gap"};
      for (const auto& k : unused) {
        if (present(p + "." + k)) {
          warning(key_mark_of(p + "." + k), p + "." + k, "ignored by a " + kind + " law");
        }
      }
    }
  }

  // Time: duration or steps; outputs no more often than the step.
  void check_time_and_outputs() {
    const bool has_duration = present("time.duration"), has_steps = present("time.steps");
    if (has_duration && has_steps) {
      error(key_mark_of("time.steps"), "time.steps", "give time.duration or time.steps, not both");
    } else if (!has_duration && !has_steps) {
      missing("time.duration", "or 'steps'");
    }
    if (has_steps && valid("time.steps") && static_cast<double>(integer("time.steps")) > max_steps) {
      error(value("time.steps").mark, "time.steps", "too many steps (more than 1e13)");
    }
    if (!valid("time.h")) return;
    const double h = real("time.h");
    if (has_duration && valid("time.duration") && real("time.duration") / h > max_steps) {
      error(value("time.duration").mark, "time.duration", "too many steps (duration / h > 1e13)");
    } else if (has_duration && valid("time.duration") && std::llround(real("time.duration") / h) < 1) {
      error(value("time.duration").mark, "time.duration",
            "duration " + format_si(real("time.duration"), dim::time) + " is shorter than the time step " +
                format_si(h, dim::time));
    }
    for (const std::string p : {"output.series.interval", "output.snapshots.interval"}) {
      if (valid(p) && real(p) < h) {
        error(value(p).mark, p,
              "output interval " + format_si(real(p), dim::time) + " is shorter than the time step " +
                  format_si(h, dim::time));
      }
    }
  }

  // Radius of a wall's disks: given, or the reference radius.
  double wall_disk_radius(const std::string& name, double r_ref) const {
    const std::string p = "walls." + name + ".disk_radius";
    return valid(p) ? real(p) : r_ref;
  }

  // Disks in a wall row: round(width / (2 r)); 0 (with an error) when none or absurdly many.
  int wall_disk_count(double width, double r, const std::string& name) {
    const double n = width / (2.0 * r);
    const std::string key = "walls." + name + ".disk_radius";
    if (n > 1e8) {
      error(value_or_section_mark(key), key, "too many wall disks (width / (2 disk_radius) > 1e8)");
      return 0;
    }
    if (std::lround(n) < 1) {
      error(value_or_section_mark(key), key, "the wall's disks are wider than the cell");
      return 0;
    }
    return static_cast<int>(std::lround(n));
  }

  // Random packings: room between the walls and the implied area fraction (jamming near 0.84).
  void check_packing_fraction() {
    if (packing_kind() != "random") return;
    for (const std::string p : {"packing.count", "packing.r_mean", "packing.r_spread", "packing.width",
                                "packing.height"}) {
      if (!valid(p)) return;
    }
    for (const std::string name : core::cell_walls) {
      if (!wall_exists(name) || bad("walls." + name + ".disk_radius")) return;
    }
    const double r_mean = real("packing.r_mean"), s = real("packing.r_spread");
    const double width = real("packing.width"), height = real("packing.height");
    // A cell of more than max_cell_radii radii across is not a DEM cell (and its grids would overflow).
    for (const auto& [key, size] : {std::pair{"packing.width", width}, std::pair{"packing.height", height}}) {
      if (size > max_cell_radii * r_mean) {
        error(value(key).mark, key, format_si(size, dim::length) + " is " + format_g(size / r_mean, 3) +
                                        " mean radii: a cell is at most " + format_g(max_cell_radii, 3) + " radii across");
        return;
      }
    }
    const double y_min = wall_disk_radius(core::wall_role_lower, r_mean);
    const double y_max = height - wall_disk_radius(core::wall_role_upper, r_mean);
    if (y_max <= y_min) {
      error(value("packing.height").mark, "packing.height",
            "height " + format_si(height, dim::length) + " leaves no room between the walls' disks");
      return;
    }
    for (const std::string name : core::cell_walls) {
      if (wall_disk_count(width, wall_disk_radius(name, r_mean), name) < 1) return;
    }
    const double count = static_cast<double>(integer("packing.count"));
    const double fraction =
        count * std::numbers::pi * r_mean * r_mean * (1.0 + s * s / 3.0) / (width * (y_max - y_min));
    if (fraction > 0.84) {
      error(value("packing.count").mark, "packing.count",
            "impossible packing fraction " + format_g(fraction, 3) +
                " (random dense packings of disks jam near 0.84)");
    }
  }

  // ---- Phase 6: Scene and State ----
  RunConfig build() {
    RunConfig config;
    config.deck_path = path_;
    config.packing_kind = packing_kind();
    config.title = valid("title") ? text("title") : "";
    const std::string kind = packing_kind();

    // scalar settings
    core::SceneInput in;
    in.depth = real("depth");
    in.material.rho = real("material.rho");
    in.material.E = real("material.E");
    in.material.nu = real("material.nu");
    in.material.k_th = real("material.k_th");
    in.material.c = real("material.c");
    in.gravity_x = real("gravity.x");
    in.gravity_y = real("gravity.y");
    in.h = real("time.h");
    in.theta = real("time.theta");
    in.bond_theta = real("time.bond_theta");
    in.n_steps = present("time.steps") ? integer("time.steps") : std::llround(real("time.duration") / in.h);
    if (present("time.duration")) {
      const double steps = real("time.duration") / in.h;
      if (std::fabs(steps - static_cast<double>(in.n_steps)) > 1e-6 * steps) {
        warning(value("time.duration").mark, "time.duration",
                "not a whole number of steps: running " + std::to_string(in.n_steps) + " steps (" +
                    format_si(static_cast<double>(in.n_steps) * in.h, dim::time) + ")");
      }
    }
    in.solver.tol = real("solver.tol");
    in.solver.max_sweeps = static_cast<int>(integer("solver.max_sweeps"));
    in.solver.check_every = static_cast<int>(integer("solver.check_every"));
    in.solver.relaxation = real("solver.relaxation");
    in.solver.cap_is_error = text("solver.on_cap") == "error";
    in.mechanics = value("time.mechanics").boolean;
    if (section_exists("thermal")) {
      core::ThermalSettings& t = in.thermal;
      t.enabled = true;
      t.T0 = real("thermal.T0");
      t.psi = real("thermal.psi");
      const std::string integ = text("thermal.integrator");
      t.integrator = integ == "implicit" ? core::ThermalIntegrator::implicit_euler : core::ThermalIntegrator::explicit_euler;
      t.integrator_auto = integ == "auto";
      t.every = static_cast<int>(integer("thermal.every"));
      t.nu = present("thermal.nu") ? real("thermal.nu") : 0.0;
      t.nu_pair = text("thermal.coordination") == "pair";
      t.max_substeps = static_cast<int>(integer("thermal.max_substeps"));
      if (present("thermal.hold_below") != present("thermal.hold_T")) {
        error(mark_of_section("thermal"), present("thermal.hold_below") ? "thermal.hold_T" : "thermal.hold_below",
              "thermal.hold_below and thermal.hold_T go together");
      } else if (present("thermal.hold_below")) {
        t.hold_below = real("thermal.hold_below");
        t.hold_T = real("thermal.hold_T");
      }
      if (present("thermal.domains.height")) {
        t.domains = true;
        t.domain_height = real("thermal.domains.height");
        t.domain_cells_x = present("thermal.domains.cells_x") ? static_cast<int>(integer("thermal.domains.cells_x")) : 0;
        t.domain_first_dy = present("thermal.domains.first_dy") ? real("thermal.domains.first_dy") : 0.0;
        t.domain_growth = real("thermal.domains.growth");
      }
    }

    // the sample's disks, and the reference radius r_ref of the derived defaults; the cell's width and the
    // distance between the wall rows (a prepared sample or a prepared-sample file fixes them)
    double r_ref = 0.0;
    double width = valid("packing.width") ? real("packing.width") : 0.0;
    double height = valid("packing.height") ? real("packing.height") : 0.0;
    bool file_is_prepared = false;  // a packing file with the cell it was prepared in (docs/model.md §6)
    if (prepared_ != nullptr) {
      in.particles = prepared_->particles;
      double sum = 0.0;
      for (double r : in.particles.r) sum += r;
      r_ref = in.particles.size() > 0 ? sum / static_cast<double>(in.particles.size()) : 0.0;
      if (std::abs(prepared_->width - width) > 1e-12 * width) {
        error(mark_of_section("packing"), "packing.width", "the prepared sample's width differs from the deck's");
        return config;
      }
      height = prepared_->height;
    } else if (kind == "lattice") {
      const double r = real("packing.radius");
      if (!check_size(static_cast<std::size_t>(integer("packing.nx")) * static_cast<std::size_t>(integer("packing.ny")),
                      "packing.nx")) {
        return config;
      }
      in.particles = core::square_lattice(static_cast<int>(integer("packing.nx")),
                                          static_cast<int>(integer("packing.ny")), r, r, r);
      r_ref = r;
      config.area_fraction = std::numbers::pi / 4.0;
    } else if (kind == "file") {
      PackingGeometry geometry;
      try {
        in.particles = read_disk_file(packing_file_path(), &geometry);
      } catch (const std::exception& e) {
        error(value("packing.file").mark, "packing.file", e.what());
        return config;
      }
      double sum = 0.0;
      for (double r : in.particles.r) sum += r;
      r_ref = in.particles.size() > 0 ? sum / static_cast<double>(in.particles.size()) : 0.0;
      // A prepared-sample file fixes the cell it was compacted in.
      for (auto [key, file_value, deck_value] :
           {std::tuple{"packing.width", geometry.width, &width}, std::tuple{"packing.height", geometry.height, &height}}) {
        if (file_value <= 0.0) continue;
        if (present(key) && std::abs(*deck_value - file_value) > 1e-9 * file_value) {
          warning(value(key).mark, key,
                  "ignored: the packing file fixes it at " + format_si(file_value, dim::length) + " (" +
                      (geometry.source.empty() ? std::string("a prepared sample") : geometry.source) + ")");
        }
        *deck_value = file_value;
      }
      // A prepared sample is not prepared again.
      file_is_prepared = geometry.height > 0.0;
      if (file_is_prepared && preparing()) {
        warning(key_mark_of("preparation"), "preparation",
                "skipped: the packing file is a prepared sample (" +
                    (geometry.source.empty() ? std::string("it carries its cell's height") : geometry.source) + ")");
      }
      if (wall_exists(core::wall_role_lower) || wall_exists(core::wall_role_upper)) {
        if (height <= 0.0) missing("packing.height", "a file packing with walls needs it");
        if (width <= 0.0) missing("packing.width", "a file packing with walls needs it");
        if (width <= 0.0 || height <= 0.0) return config;
      }
    } else {
      r_ref = real("packing.r_mean");
    }
    if (kind == "file" && in.particles.size() > 0 && !check_size(in.particles.size(), "packing.file")) return config;

    // walls: rows of disks at y = 0 (lower) and y = height (upper)
    const bool periodic = kind == "random" ? value("packing.periodic").boolean
                                           : (kind == "file" && width > 0.0) || prepared_ != nullptr;
    in.period_x = periodic ? width : 0.0;
    if (kind != "lattice") {
      for (const std::string name : core::cell_walls) {
        if (!wall_exists(name)) continue;
        const double r = wall_disk_radius(name, r_ref);
        const int count = wall_disk_count(width, r, name);
        if (count < 1) return config;
        const double y0 = name == core::wall_role_lower ? 0.0 : height;
        in.walls.push_back(build_wall(name, core::wall_row(count, r, width, y0), width, in.depth));
        resolved_["walls." + name + ".disk_radius"] = {format_full(r), "m", !given("walls." + name + ".disk_radius")};
      }
    }

    // the random sample fills the band between the walls' inner tangents
    if (kind == "random" && prepared_ == nullptr) {
      std::size_t wall_disks = 0;
      for (const auto& w : in.walls) wall_disks += w.disks.size();
      if (!check_size(static_cast<std::size_t>(integer("packing.count")) + wall_disks, "packing.count")) return config;
      core::RandomPackingParams p;
      p.count = static_cast<int>(integer("packing.count"));
      p.r_mean = r_ref;
      p.r_spread = real("packing.r_spread");
      p.width = width;
      p.y_min = wall_disk_radius(core::wall_role_lower, r_ref);
      p.y_max = real("packing.height") - wall_disk_radius(core::wall_role_upper, r_ref);
      p.periodic_x = periodic;
      p.seed = static_cast<std::uint64_t>(integer("packing.seed"));
      core::DiskSet obstacles;
      for (const auto& w : in.walls) {
        obstacles.x.insert(obstacles.x.end(), w.disks.x.begin(), w.disks.x.end());
        obstacles.y.insert(obstacles.y.end(), w.disks.y.begin(), w.disks.y.end());
        obstacles.r.insert(obstacles.r.end(), w.disks.r.begin(), w.disks.r.end());
      }
      core::PackingReport report;
      try {
        in.particles = core::dense_random_packing(p, obstacles, &report);
      } catch (const core::Interrupted&) {
        throw;
      } catch (const std::exception& e) {
        error(value("packing.count").mark, "packing.count", std::string("the random packing failed: ") + e.what());
        return config;
      }
      config.area_fraction = report.area_fraction;
    } else if (kind == "file" && prepared_ == nullptr && !check_file_disks(in, width, height, periodic)) {
      return config;
    }
    if ((kind == "file" || prepared_ != nullptr) && !in.walls.empty()) {
      // the file's disks over the band between the walls' inner tangents
      const double y_min = wall_exists(core::wall_role_lower) ? wall_disk_radius(core::wall_role_lower, r_ref) : 0.0;
      const double y_max = height - (wall_exists(core::wall_role_upper) ? wall_disk_radius(core::wall_role_upper, r_ref) : 0.0);
      double area = 0.0;
      for (double r : in.particles.r) area += std::numbers::pi * r * r;
      config.area_fraction = (width > 0.0 && y_max > y_min) ? area / (width * (y_max - y_min)) : 0.0;
    }

    // laws: the sample's (law 0) and each wall's (d_mean = 2 r_ref for eta)
    in.sample_law = build_law("laws.sample", r_ref, 2.0 * r_ref);
    for (auto& w : in.walls) w.law = build_law("walls." + w.name + ".law", r_ref, 2.0 * r_ref);

    // detection distances (derived from the reference radius unless given; 0 is a valid alert)
    const double alert = derived_length("detection.alert", 0.05 * r_ref);
    const double skin = derived_length("detection.skin", 0.5 * r_ref);
    in.alert = alert;
    in.skin = skin;

    // held walls (heat): thermal.fixed.<wall>
    if (in.thermal.enabled) {
      in.thermal.wall_T.assign(in.walls.size(), std::nan(""));
      for (const std::string name : core::cell_walls) {
        if (!present("thermal.fixed." + name)) continue;
        const auto it = std::find_if(in.walls.begin(), in.walls.end(), [&](const auto& w) { return w.name == name; });
        if (it == in.walls.end()) {
          error(value("thermal.fixed." + name).mark, "thermal.fixed." + name, "the deck has no wall " + name);
        } else {
          in.thermal.wall_T[static_cast<std::size_t>(it - in.walls.begin())] = real("thermal.fixed." + name);
        }
      }
    }

    // the contact detection's cell: a period must hold two cells of 2 r_max + alert + skin
    if (periodic) {
      double r_max = 0.0;
      for (double r : in.particles.r) r_max = std::max(r_max, r);
      for (const auto& w : in.walls)
        for (double r : w.disks.r) r_max = std::max(r_max, r);
      const double cell = 2.0 * r_max + alert + skin;
      if (width < 2.0 * cell) {
        error(present("packing.width") ? value("packing.width").mark : mark_of_section("packing"), "packing.width",
              "the periodic width " + format_si(width, dim::length) + " is less than twice the detection cell 2 r_max + alert + skin = " +
                  format_si(cell, dim::length) + " (r_max " + format_si(r_max, dim::length) + ")");
        return config;
      }
    }

    // bodies, masses, wall frames, initial state: core::assemble
    try {
      core::assemble(in, config.scene, config.state);
    } catch (const std::invalid_argument& e) {
      error(mark_of_section("packing"), "packing", e.what());
      return config;
    }
    for (const core::Wall& w : config.scene.walls) {
      const std::string key = "walls." + w.name + ".mass";
      resolved_[key] = {format_full(w.mass), "kg", !given(key)};
    }
    if (!check_finite_scene(config.scene)) return config;
    if (prepared_ != nullptr) config.packing_kind = "prepared";
    if (preparing() && prepared_ == nullptr && !file_is_prepared && (kind == "random" || kind == "file")) {
      config.preparation = build_preparation(in, width);
      if (!config.preparation) return config;
    }

    // outputs
    config.output.series_interval = valid("output.series.interval") ? real("output.series.interval") : 0.0;
    config.output.snapshot_interval = valid("output.snapshots.interval") ? real("output.snapshots.interval") : 0.0;
    config.output.contacts = value("output.contacts").boolean;
    config.output.prepared = value("output.prepared").boolean;
    config.output.checkpoint = present("output.checkpoint");
    config.output.checkpoint_interval = valid("output.checkpoint.interval") ? real("output.checkpoint.interval") : 0.0;
    config.output.checkpoint_wall_interval =
        valid("output.checkpoint.wall_interval") ? real("output.checkpoint.wall_interval") : 0.0;
    if (config.output.prepared && !config.preparation && prepared_ == nullptr) {
      warning(value("output.prepared").mark, "output.prepared", "ignored: nothing is prepared");
      config.output.prepared = false;
    }

    config.resolved = resolved_list();
    return config;
  }

  // The preparation stage (docs/model.md §6) from the shear stage's input `in`: the same disks and walls,
  // Coulomb laws with the stage's mu, walls held in x and rotation and driven in y as the stage says (else by
  // the shear stage's force or pressure, else at rest), its own time step, no bonds, no heat.
  std::optional<PreparationConfig> build_preparation(const core::SceneInput& in, double width) {
    core::SceneInput prep = in;
    const auto coulomb = [&](const char* group) {
      core::Law law;
      law.kind = core::LawKind::coulomb;
      law.mu = real(std::string("preparation.laws.") + group + ".mu");
      return law;
    };
    prep.sample_law = coulomb("sample");
    double ramp_end = 0.0;
    for (core::WallInput& w : prep.walls) {
      w.law = coulomb(w.name.c_str());
      const core::WallDof shear_y = w.dof[1];
      w.dof[0] = w.dof[2] = core::WallDof{};
      const std::string q = "preparation.walls." + w.name + ".y";
      if (present(q + ".force") || present(q + ".pressure") || present(q + ".velocity")) {
        w.dof[1] = y_drive(q, w.name, width, in.depth);
      } else {
        w.dof[1] = shear_y.mode == core::DofMode::force ? core::WallDof{core::DofMode::force, shear_y.value}
                                                         : core::WallDof{};
      }
      w.dof[1].ramp = w.dof[1].mode == core::DofMode::force && valid(q + ".ramp") ? real(q + ".ramp") : 0.0;
      ramp_end = std::max(ramp_end, w.dof[1].ramp);
    }
    prep.h = valid("preparation.h") ? real("preparation.h") : in.h;
    resolved_["preparation.h"] = {format_full(prep.h), "s", !given("preparation.h")};
    const double max_time = real("preparation.max_time");
    const double prep_steps = std::ceil(max_time / prep.h * (1.0 - 1e-12));
    if (!(prep_steps <= max_steps)) {
      error(key_mark_of("preparation.max_time"), "preparation.max_time",
            "max_time / h = " + format_g(prep_steps, 3) + " steps: more than a run can take (" + format_g(max_steps, 3) + ")");
      return std::nullopt;
    }
    prep.n_steps = static_cast<std::int64_t>(prep_steps);
    prep.thermal = core::ThermalSettings{};
    prep.mechanics = true;

    PreparationConfig out;
    core::assemble(prep, out.scene, out.state);
    out.rest.fraction = real("preparation.rest");
    out.rest.not_before = ramp_end;
    out.rest.max_steps = prep.n_steps;
    out.lower = out.scene.lower_wall;
    out.upper = out.scene.upper_wall;
    if (core::load_energy_scale(out.scene) <= 0.0) {
      error(key_mark_of("preparation"), "preparation",
            "nothing compacts the sample: give a wall a y force or pressure (preparation.walls.<wall>.y)");
      return std::nullopt;
    }
    if (ramp_end > max_time) {
      error(key_mark_of("preparation.max_time"), "preparation.max_time", "shorter than the load ramp");
      return std::nullopt;
    }
    return out;
  }

  // A y drive under the section `q` (q.force, q.pressure or q.velocity): pressure P is the force P width depth
  // towards the sample.
  core::WallDof y_drive(const std::string& q, const std::string& wall, double width, double depth) const {
    if (present(q + ".force")) return {core::DofMode::force, real(q + ".force")};
    if (present(q + ".pressure")) {
      const double sign = wall == core::wall_role_upper ? -1.0 : 1.0;
      return {core::DofMode::force, sign * real(q + ".pressure") * width * depth};
    }
    return {core::DofMode::velocity, valid(q + ".velocity") ? real(q + ".velocity") : 0.0};
  }

  // One wall from its row of disks: mass (given, or the disks'; the inertia scales with it) and, per degree
  // of freedom, velocity (default 0), force, or (y) pressure P: force P width depth towards the sample.
  core::WallInput build_wall(const std::string& name, core::DiskSet disks, double width, double depth) {
    const std::string p = "walls." + name;
    core::WallInput w;
    w.name = name;
    w.disks = std::move(disks);
    // The mass: given, or the disks' (core::assemble computes it, and the inertia, once).
    w.mass = valid(p + ".mass") ? real(p + ".mass") : 0.0;
    for (std::size_t d = 0; d < 3; ++d) {
      const std::string q = p + "." + dof_drives()[d].first;
      if (present(q + ".force")) {
        w.dof[d] = {core::DofMode::force, real(q + ".force")};
        resolved_[q + ".velocity"] = {};
      } else if (present(q + ".pressure")) {
        w.dof[d] = y_drive(q, name, width, depth);
        resolved_[q + ".velocity"] = {};
      } else {
        w.dof[d] = {core::DofMode::velocity, real(q + ".velocity")};
      }
      if (w.dof[d].mode == core::DofMode::force && valid(q + ".ramp")) w.dof[d].ramp = real(q + ".ramp");
    }
    return w;
  }

  std::filesystem::path packing_file_path() const {
    const std::filesystem::path file(text("packing.file"));
    if (file.is_absolute()) return file;
    return std::filesystem::path(path_).parent_path() / file;
  }

  // The memory a scene of `n_disks` needs, against limits.memory (docs/deck.md): false, with an error at
  // `key`, when it is larger. Called before the disks are generated (random, lattice) or assembled (file).
  bool check_size(std::size_t n_disks, const std::string& key) {
    const double bytes = estimated_memory_bytes(static_cast<double>(n_disks), present("thermal"));
    const double limit_gib = memory_limit_gib();
    if (bytes <= limit_gib * 1073741824.0) return true;
    const Mark m = valid(key) ? value(key).mark : mark_of_section("packing");
    error(m, key, "the scene would have " + std::to_string(n_disks) + " disks and need about " +
                      format_g(bytes / 1073741824.0, 3) + " GiB, more than limits.memory = " +
                      format_g(limit_gib, 3) + " GiB" +
                      (given("limits.memory") ? std::string() : " (half of this machine's memory)") +
                      "; make the scene smaller or raise limits.memory");
    return false;
  }

  // limits.memory in GiB: given, or half the machine's physical memory (recorded in `resolved`).
  double memory_limit_gib() {
    double gib = 0.0;
    if (valid("limits.memory")) {
      gib = real("limits.memory");
    } else {
      const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES)), page = static_cast<double>(sysconf(_SC_PAGESIZE));
      gib = pages > 0 && page > 0 ? 0.5 * pages * page / 1073741824.0 : 4.0;
    }
    resolved_["limits.memory"] = {format_full(gib), "", !given("limits.memory")};
    return gib;
  }

  // A packing file's disks (packing.file): radii in range; with walls, inside the cell and not larger than
  // it; no two overlapping by more than max_file_overlap of the smaller radius (wall disks included). False
  // with an error at packing.file when not.
  bool check_file_disks(const core::SceneInput& in, double width, double height, bool periodic) {
    const Mark m = value("packing.file").mark;
    const core::DiskSet& d = in.particles;
    const std::size_t n = d.size();
    double r_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = d.r[i];
      if (!(r >= min_magnitude_si && r <= max_magnitude_si)) {
        error(m, "packing.file", "disk " + std::to_string(i) + ": r = " + format_si(r, dim::length) +
                                     " is outside what tribosim computes with (from " + format_g(min_magnitude_si) +
                                     " to " + format_g(max_magnitude_si) + " m)");
        return false;
      }
      if (height > 0.0 && (2.0 * r > height || (width > 0.0 && 2.0 * r > width))) {
        error(m, "packing.file", "disk " + std::to_string(i) + " (r = " + format_si(r, dim::length) +
                                     ") is larger than the cell (" + format_si(width, dim::length) + " x " +
                                     format_si(height, dim::length) + ")");
        return false;
      }
      const bool x_out = periodic ? !(d.x[i] >= 0.0 && d.x[i] < width) : !(d.x[i] >= 0.0 && d.x[i] <= width);
      if (!in.walls.empty() && (x_out || !(d.y[i] > 0.0 && d.y[i] < height))) {
        error(m, "packing.file", "disk " + std::to_string(i) + " at (" + format_si(d.x[i], dim::length) + ", " +
                                     format_si(d.y[i], dim::length) + ") is outside the cell [0, " +
                                     format_si(width, dim::length) + "] x [0, " + format_si(height, dim::length) + "]");
        return false;
      }
      r_max = std::max(r_max, r);
    }
    // Every disk, the walls' after the file's, on a grid of cells of 2 r_max.
    std::vector<double> x(d.x), y(d.y), r(d.r);
    for (const auto& w : in.walls) {
      x.insert(x.end(), w.disks.x.begin(), w.disks.x.end());
      y.insert(y.end(), w.disks.y.begin(), w.disks.y.end());
      r.insert(r.end(), w.disks.r.begin(), w.disks.r.end());
      for (double rw : w.disks.r) r_max = std::max(r_max, rw);
    }
    const double cell = 2.0 * r_max;
    const double x0 = *std::min_element(x.begin(), x.end()), y0 = *std::min_element(y.begin(), y.end());
    std::unordered_map<std::int64_t, std::vector<std::size_t>> grid;
    auto key_of = [](std::int64_t cx, std::int64_t cy) { return cx * 4000037 + cy; };
    const std::int64_t ncx = periodic ? std::max<std::int64_t>(1, static_cast<std::int64_t>(width / cell)) : 0;
    auto cell_x = [&](double xv) {
      const auto c = static_cast<std::int64_t>(std::floor((xv - x0) / cell));
      return periodic ? ((c % ncx) + ncx) % ncx : c;
    };
    for (std::size_t i = 0; i < x.size(); ++i)
      grid[key_of(cell_x(x[i]), static_cast<std::int64_t>(std::floor((y[i] - y0) / cell)))].push_back(i);
    for (std::size_t i = 0; i < n; ++i) {
      const std::int64_t cx = cell_x(x[i]), cy = static_cast<std::int64_t>(std::floor((y[i] - y0) / cell));
      for (std::int64_t ox = -1; ox <= 1; ++ox) {
        for (std::int64_t oy = -1; oy <= 1; ++oy) {
          std::int64_t nx = cx + ox;
          if (periodic) nx = ((nx % ncx) + ncx) % ncx;
          const auto it = grid.find(key_of(nx, cy + oy));
          if (it == grid.end()) continue;
          for (const std::size_t j : it->second) {
            if (j <= i && j < n) continue;  // each sample pair once; sample-wall pairs from the sample disk
            double dx = x[j] - x[i];
            if (periodic) dx -= width * std::round(dx / width);
            const double dy = y[j] - y[i];
            const double dist = std::sqrt(dx * dx + dy * dy);
            const double overlap = r[i] + r[j] - dist;
            if (overlap > max_file_overlap * std::min(r[i], r[j])) {
              const std::string other = j < n ? "disk " + std::to_string(j) : "a wall disk";
              error(m, "packing.file",
                    dist < 1e-9 * std::min(r[i], r[j])
                        ? "disk " + std::to_string(i) + " and " + other + " coincide"
                        : "disk " + std::to_string(i) + " and " + other + " overlap by " +
                              format_g(100.0 * overlap / std::min(r[i], r[j]), 3) + " % of the smaller radius (at most " +
                              format_g(100.0 * max_file_overlap, 3) + " %)");
              return false;
            }
          }
        }
      }
    }
    return true;
  }

  // The assembled scene's derived numbers are finite: the masses and inertias of the bodies. A deck can
  // pass every key's range and still overflow a product (r^2 rho L_z).
  bool check_finite_scene(const core::Scene& s) {
    for (core::Index b = 0; b < s.n_bodies(); ++b) {
      const auto k = static_cast<std::size_t>(b);
      const double m = s.mass[k], inv_I = s.inv_I[k];
      if (!(std::isfinite(m) && m > 0.0 && std::isfinite(inv_I) && std::isfinite(s.inv_mx[k]) && std::isfinite(s.inv_my[k]) &&
            (inv_I > 0.0 || b >= s.n_particles))) {
        error(mark_of_section("material"), "material.rho",
              std::string(b < s.n_particles ? "particle " : "wall ") + std::to_string(b) + ": mass " + format_g(m) +
                  " kg, inverse inertia " + format_g(inv_I) +
                  " 1/(kg m^2): not finite positive numbers (from material.rho, depth and the radii)");
        return false;
      }
    }
    return true;
  }

  // A length key with a default derived from the reference radius; recorded in `resolved`.
  double derived_length(const std::string& p, double fallback) {
    const double v = valid(p) ? real(p) : fallback;
    resolved_[p] = {format_full(v), "m", !given(p)};
    return v;
  }

  // One law from its keys; gamma may come from eta = gamma / (P d_mean L_z) (docs/model.md §4.2).
  core::Law build_law(const std::string& p, double r_ref, double d_mean) {
    core::Law law;
    const std::string kind = text(p + ".kind");
    law.kind = kind == "czm" ? core::LawKind::czm : kind == "cohesive" ? core::LawKind::cohesive : core::LawKind::coulomb;
    law.mu = real(p + ".mu");
    if (present(p + ".eta")) {
      const std::string wall = pressure_wall();
      const double P = real("walls." + wall + ".y.pressure");
      law.gamma = real(p + ".eta") * P * d_mean * real("depth");
      resolved_[p + ".gamma"] = {format_full(law.gamma), "N", false};
    } else {
      law.gamma = real(p + ".gamma");
    }
    law.d_w = derived_length(p + ".d_w", 0.005 * r_ref);
    law.C_n = valid(p + ".C_n") ? real(p + ".C_n") : 0.0;
    law.C_t = valid(p + ".C_t") ? real(p + ".C_t") : 0.0;
    law.w = valid(p + ".w") ? real(p + ".w") : 0.0;
    law.b = real(p + ".b");
    law.beta_break = real(p + ".beta_break");
    law.loss_gap = valid(p + ".loss_gap") ? real(p + ".loss_gap") : HUGE_VAL;
    law.bond_distance = derived_length(p + ".bond_distance", 0.01 * r_ref);
    return law;
  }

  // Shortest text that reads back to the same double.
  static std::string format_full(double v) {
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
  }

  // Every schema key with its SI value (or "" when absent or not used).
  std::vector<ResolvedEntry> resolved_list() const {
    std::vector<ResolvedEntry> out;
    const std::string kind = packing_kind();
    const std::vector<std::string> laws = law_prefixes();
    for (const auto& spec : schema()) {
      ResolvedEntry e;
      e.path = spec.path;
      const bool used_by_kind = spec.kinds.empty() || contains(spec.kinds, kind);
      bool in_use = used_by_kind;
      if (spec.path.rfind("walls.", 0) == 0) {
        const std::string name = split_path(spec.path)[1];
        in_use = in_use && wall_exists(name);
      }
      if (const auto it = resolved_.find(spec.path); it != resolved_.end()) {
        if (!in_use || it->second.value_si.empty()) {
          out.push_back(e);
          continue;
        }
        e.value_si = it->second.value_si;
        e.unit_si = it->second.unit_si;
        e.defaulted = it->second.defaulted;
      } else if (in_use && valid(spec.path)) {
        const Value& v = value(spec.path);
        e.defaulted = v.defaulted;
        switch (spec.type) {
          case Type::real:
            e.value_si = format_full(v.real);
            if (!spec.dim.dimensionless()) e.unit_si = si_unit(spec.dim);
            break;
          case Type::integer: e.value_si = std::to_string(v.integer); break;
          case Type::boolean: e.value_si = v.boolean ? "true" : "false"; break;
          case Type::path: e.value_si = packing_file_path().string(); break;
          case Type::string:
          case Type::choice: e.value_si = v.text; break;
        }
      }
      out.push_back(e);
    }
    return out;
  }

  struct Resolved {
    std::string value_si, unit_si;
    bool defaulted = false;
  };

  std::string path_;
  std::vector<std::string> overrides_;
  const core::PreparedSample* prepared_ = nullptr;  // the shear stage of a prepared sample
  Node root_;
  std::vector<DeckError> errors_, warnings_;
  std::set<std::string> present_;        // keys and sections written in the deck or --set
  std::set<std::string> invalid_;        // keys given with a wrong value (already reported)
  std::set<std::string> misspelled_;     // sections an unknown key probably meant
  std::map<std::string, Value> values_;  // checked values, given or defaulted
  std::map<std::string, Resolved> resolved_;  // derived values computed while building
};

}  // namespace

RunConfig load_deck_text(const std::string& text, const std::string& path, const std::vector<std::string>& overrides,
                         const core::PreparedSample* prepared) {
  check_deck_text(text, path);
  RunConfig config = Loader(path, overrides, prepared).run(text);
  config.deck_text = text;
  config.overrides = overrides;
  return config;
}

double estimated_memory_bytes(double n_disks, bool heat) {
  return base_bytes + n_disks * (per_disk_bytes + (heat ? per_disk_heat_bytes : 0.0));
}

std::int64_t output_every_steps(double interval, double h) {
  if (!(interval > 0.0) || !(h > 0.0)) return 0;
  return static_cast<std::int64_t>(std::clamp(std::round(interval / h), 1.0, 4.0 * max_steps));
}

std::int64_t output_count(std::int64_t every, std::int64_t n_steps) {
  if (every <= 0) return 0;
  return n_steps / every + 1 + (n_steps % every != 0 ? 1 : 0);
}

RunConfig load_deck(const std::string& path, const std::vector<std::string>& overrides) {
  return load_deck_text(read_deck_file(path), path, overrides);
}

}  // namespace tribo::io
