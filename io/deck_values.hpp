// Phase 3-5 of loading a deck, shared by the checks (io/deck_check.cpp) and the scene builder (io/deck.cpp):
// the checked values of every key with its location, the error bookkeeping, and the questions both ask of a
// deck (which walls, which laws, which drives). Internal to io/.
#pragma once

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/assemble.hpp"
#include "core/prepare.hpp"
#include "io/deck.hpp"
#include "io/deck_tree.hpp"
#include "io/drive_params.hpp"
#include "io/settings.hpp"
#include "io/units.hpp"

namespace tribo::io {

// One key's value once checked: the SI number (reals), the integer, the flag or the text.
struct Value {
  double real = 0.0;       // SI
  long long integer = 0;
  bool boolean = false;
  std::string text;        // raw scalar text (strings, choices, paths; echo of the others)
  Mark mark;               // where the value is (a default: the parent's mark)
  bool defaulted = false;
};

inline constexpr long long max_integer = 2147483647;

// The deck's tree and its checked values (given or defaulted), with the errors and warnings found so far.
// check_deck fills it; the scene builder reads it (and may add errors of what only building finds).
class DeckValues {
 public:
  DeckValues(std::string path, const core::PreparedSample* prepared) : path_(std::move(path)), prepared_(prepared) {}

 protected:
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

  // ---- accessors ----
  // A settings section's values into its record (io/settings.hpp's tables); a key with no value (none given,
  // no default) leaves its field as it is.
  template <class R, std::size_t N>
  void read_settings(const std::string& section, const std::array<Setting<R>, N>& table, R& out) const {
    for (const Setting<R>& s : table) {
      const std::string p = section + "." + std::string(s.key);
      if (!valid(p)) continue;
      switch (s.type) {
        case Type::real: out.*s.real = real(p); break;
        case Type::integer: out.*s.integer = static_cast<int>(integer(p)); break;
        case Type::boolean: out.*s.boolean = value(p).boolean; break;
        case Type::choice:
          for (std::size_t k = 0; k < s.choices.size(); ++k)
            if (text(p) == s.choices[k]) s.set_choice(out, k);
          break;
        default: break;
      }
    }
  }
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

  bool wall_exists(const std::string& name) const { return section_exists("walls." + name); }

  // The deck prepares its sample (docs/model.md §6): a preparation section, not switched off.
  bool preparing() const {
    return section_exists("preparation") && !(valid("preparation.enabled") && !value("preparation.enabled").boolean);
  }

  // The drive given under the wall dof section `q` (d: its dof; a preparation's drives only), the first in
  // io/drive_params.hpp's order (the check refuses two), or nullptr.
  const DriveKind* given_drive(const std::string& q, std::size_t d, bool preparation) const {
    for (const DriveKind& k : drive_kinds) {
      if ((k.dofs & dof_bit(d)) && (!preparation || k.preparation) && present(q + "." + std::string(k.key))) return &k;
    }
    return nullptr;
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

  Mark value_or_section_mark(const std::string& p) const {
    if (valid(p)) return value(p).mark;
    return mark_of_section(parent_of(p));
  }

  std::string path_;
  const core::PreparedSample* prepared_ = nullptr;  // the shear stage of a prepared sample
  Node root_;
  std::vector<DeckError> errors_, warnings_;
  std::set<std::string> present_;        // keys and sections written in the deck or --set
  std::set<std::string> invalid_;        // keys given with a wrong value (already reported)
  std::set<std::string> misspelled_;     // sections an unknown key probably meant
  std::map<std::string, Value> values_;  // checked values, given or defaulted
};

// Phases 1-5: the text (checked by check_deck_text) as a tree, the --set overrides, every key against the
// schema (io/schema.hpp), the defaults, and the rules between keys. Throws DeckErrors with every error found.
DeckValues check_deck(const std::string& text, const std::string& path, const std::vector<std::string>& overrides,
                      const core::PreparedSample* prepared);

}  // namespace tribo::io
