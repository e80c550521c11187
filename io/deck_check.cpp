// Phases 3-5 of loading a deck: every key against the schema, the defaults, the rules between keys. Every
// error is collected and thrown once.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

#include "io/deck_values.hpp"
#include "io/law_params.hpp"
#include "io/schema.hpp"

namespace tribo::io {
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

class DeckChecker : public DeckValues {
 public:
  using DeckValues::DeckValues;

  void run(const std::string& text, const std::vector<std::string>& overrides) {
    // Phases 1 and 2 (io/deck_tree): the YAML into our tree, then the --set overrides, before any check.
    if (!read_deck_tree(text, path_, overrides, root_, errors_)) throw_errors();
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
  }

 private:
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
        // Hz and rad/s share the dimension 1/s but differ by 2 pi: a frequency (its unit Hz) refuses rad, an
        // angular velocity (rad/s) refuses Hz, rather than read one as the other.
        if (spec.dim == dim::angular_velocity) {
          const bool frequency = spec.unit_hint == "Hz";
          const std::size_t at = t.find(frequency ? "rad" : "Hz");
          if (at != std::string::npos) {
            return {frequency ? "a frequency, in cycles per second: give it in Hz (rad/s is 2 pi times as many)"
                              : "an angular velocity: give it in rad/s (1 Hz is 2 pi rad/s)",
                    static_cast<int>(at)};
          }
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
      // Rough walls: a file or a generated row (count or spacing, not both).
      if (present(p + ".count") && present(p + ".spacing")) {
        error(key_mark_of(p + ".spacing"), p + ".spacing", "give " + p + ".count or " + p + ".spacing, not both");
      }
      if (present(p + ".file")) {
        for (const std::string k : {"disk_radius", "count", "spacing", "r_spread", "y_spread", "seed"}) {
          if (present(p + "." + k)) {
            warning(key_mark_of(p + "." + k), p + "." + k, "ignored: the wall's disks come from " + p + ".file");
          }
        }
      } else if (present(p + ".seed") && !present(p + ".r_spread") && !present(p + ".y_spread")) {
        warning(key_mark_of(p + ".seed"), p + ".seed", "ignored: the row is regular (no r_spread or y_spread)");
      }
      for (std::size_t d = 0; d < dof_keys.size(); ++d) check_drive(p + "." + std::string(dof_keys[d]), d, false);
    }
  }

  // One drive under the dof section `q` (d: its dof; a preparation's y drives only), its modifiers needed by
  // its mode and ignored by another mode (io/drive_params.hpp). A shear dof that names no drive is at velocity 0;
  // a preparation's takes the shear's force or rest, whose modifiers are not checked here.
  void check_drive(const std::string& q, std::size_t d, bool preparation) {
    const std::vector<std::string> keys = drive_keys(d, preparation);
    one_drive(q, keys);
    const DriveKind* kind = given_drive(q, d, preparation);
    if (kind == nullptr && !preparation) kind = &drive_kinds.front();
    if (kind == nullptr) return;
    for (const DriveParam& p : drive_params) {
      const std::string key = q + "." + std::string(p.key);
      if (present(key) && !(p.read_by & mode_bit(kind->mode))) {
        std::string with;
        const std::vector<std::string> readers = drive_keys(d, preparation, p.read_by);
        for (std::size_t i = 0; i < readers.size(); ++i) with += (i == 0 ? "" : i + 1 == readers.size() ? " or " : ", ") + readers[i];
        warning(key_mark_of(key), key, "ignored: " + std::string(p.key) + " applies only with " + with);
      } else if (!present(key) && (p.required_by & mode_bit(kind->mode))) {
        const std::string by = q + "." + std::string(kind->key);
        error(key_mark_of(by), key, "required with " + by);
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
      check_drive("preparation.walls." + name + ".y", 1, true);
      if (present("walls." + name + ".y.ramp")) {
        warning(key_mark_of("walls." + name + ".y.ramp"), "walls." + name + ".y.ramp",
                "with a preparation the sample is already under its load at t = 0; this ramp unloads it first");
      }
    }
  }

  // Laws: gamma or eta, CZM parameters, parameters meaningless for the kind (warnings).
  void check_laws() {
    // gamma or eta under `p` (a law, or the cohesion section): not both, and eta only with a pressure
    const auto gamma_or_eta = [&](const std::string& p) {
      if (present(p + ".gamma") && present(p + ".eta")) {
        error(key_mark_of(p + ".eta"), p + ".eta", "give gamma or eta, not both");
      }
      if (present(p + ".eta") && pressure_wall().empty()) {
        error(key_mark_of(p + ".eta"), p + ".eta", "eta needs a wall with y.pressure (gamma = eta P d_mean depth)");
      }
    };
    const bool cohesion = present("cohesion.gamma") || present("cohesion.eta");
    gamma_or_eta("cohesion");
    for (const auto& p : law_prefixes()) {
      if (!valid(p + ".kind")) continue;
      const std::string kind = text(p + ".kind");
      // What the cohesion section gives the kind, what it needs and what it ignores, from the parameters'
      // declarations (io/law_params.hpp).
      const LawKinds bit = kind_bit(law_kind_of(kind));
      const auto key_of = [&](const LawParam& q) { return p + "." + std::string(q.key); };
      for (const LawParam& q : law_params) {
        if (q.cohesion && cohesion && (q.read_by & bit) != 0 && present(key_of(q))) {
          error(key_mark_of(key_of(q)), key_of(q),
                "the deck's cohesion section sets every cohesive and czm law's gamma; give it there only");
        }
      }
      gamma_or_eta(p);
      for (const LawParam& q : law_params) {
        const std::string key = key_of(q);
        if ((q.required_by & bit) != 0 && !present(key)) missing(key, "a " + kind + " law needs it");
        if ((q.read_by & bit) == 0 && present(key)) warning(key_mark_of(key), key, "ignored by a " + kind + " law");
      }
    }
  }

  // Time: duration or steps; outputs no more often than the step; an energy check needs the series it reads.
  // Over-relaxation and an accelerated iteration do not mix (docs/model.md §3): measured on cell-medium,
  // Anderson with relaxation 1.6 needs more sweeps than with 1, and a step of cell-small stalls at the cap.
  void check_solver() {
    if (!valid("solver.relaxation") || !valid("solver.acceleration") || !present("solver.relaxation")) return;
    if (text("solver.acceleration") != "none" && real("solver.relaxation") != 1.0) {
      warning(value("solver.relaxation").mark, "solver.relaxation",
              "over-relaxed sweeps under solver.acceleration " + text("solver.acceleration") +
                  ": the extrapolation assumes the plain sweep (relaxation 1); measured, this needs more sweeps "
                  "and can stall at the sweep cap");
    }
    if (present("solver.depth") && valid("solver.acceleration") && text("solver.acceleration") != "anderson") {
      warning(key_mark_of("solver.depth"), "solver.depth", "ignored: solver.acceleration is not anderson");
    }
  }

  void check_time_and_outputs() {
    check_solver();
    if (present("checks.energy_error") && !present("output.series.interval")) {
      error(key_mark_of("checks.energy_error"), "checks.energy_error",
            "needs output.series: the energy balance is measured at the series' rows");
    }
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

};

}  // namespace

DeckValues check_deck(const std::string& text, const std::string& path, const std::vector<std::string>& overrides,
                      const core::PreparedSample* prepared) {
  DeckChecker checker(path, prepared);
  checker.run(text, overrides);
  return DeckValues(std::move(checker));
}

}  // namespace tribo::io
