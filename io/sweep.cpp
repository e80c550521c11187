// Parameter sweeps: reading a sweep file, and expanding it into run folders (io/sweep.hpp).
#include "io/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/stop.hpp"
#include "io/atomic_file.hpp"
#include "io/schema.hpp"

namespace tribo::io {
namespace fs = std::filesystem;

namespace {

// Collects located errors of a sweep file; throws them all at the end.
class SweepReader {
 public:
  explicit SweepReader(std::string path) : path_(std::move(path)) {}

  Mark mark(const YAML::Node& n) const {
    return n.Mark().line < 0 ? Mark{path_, 1, 1} : Mark{path_, n.Mark().line + 1, n.Mark().column + 1};
  }
  void error(const Mark& m, const std::string& key, const std::string& message) {
    errors_.push_back(DeckError{m.file, m.line, m.column, key, message});
  }
  void error(const YAML::Node& n, const std::string& key, const std::string& message) { error(mark(n), key, message); }

  // A scalar's text (a YAML scalar: numbers and values with units alike).
  // A control character (a newline, say) is refused: values are written into each point's deck, a line each.
  bool scalar(const YAML::Node& n, const std::string& key, std::string& out) {
    if (!n.IsScalar()) {
      error(n, key, "expected a value");
      return false;
    }
    out = n.Scalar();
    if (std::any_of(out.begin(), out.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; })) {
      error(n, key, "holds a control character (a newline, a tab, ...): a value is one line of text");
      return false;
    }
    return true;
  }

  Sweep read() {
    Sweep sweep;
    sweep.file = path_;
    sweep.text = read_deck_file(path_);  // a regular file of deck size, or DeckErrors naming it
    YAML::Node doc;
    try {
      doc = YAML::Load(sweep.text);
    } catch (const YAML::Exception& e) {
      error(Mark{path_, e.mark.line + 1, e.mark.column + 1}, "", "malformed YAML: " + e.msg);
      throw DeckErrors(errors_, {});
    }
    if (!doc.IsMap()) {
      error(doc, "", "a sweep file is a map with base, axes and optionally set and output");
      throw DeckErrors(errors_, {});
    }
    const fs::path here = fs::path(path_).parent_path();
    std::vector<std::string> set;
    std::vector<Mark> set_marks;
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      const std::string key = it->first.Scalar();
      const YAML::Node v = it->second;
      std::string text;
      if (key == "base") {
        if (scalar(v, key, text)) sweep.base = here / text;
      } else if (key == "output") {
        if (scalar(v, key, text)) sweep.output = here / text;
      } else if (key == "set") {
        if (!v.IsMap()) {
          error(v, key, "expected a map of deck keys and values, as --set key.path=value");
          continue;
        }
        for (auto s = v.begin(); s != v.end(); ++s) {
          if (scalar(s->second, "set." + s->first.Scalar(), text)) {
            set.push_back(s->first.Scalar() + "=" + text);
            set_marks.push_back(mark(s->second));
          }
        }
      } else if (key == "axes") {
        read_axes(v, sweep);
      } else if (key == "limits") {
        read_limits(v, sweep);
      } else {
        error(it->first, key, "unknown key '" + key + "'; valid keys here: base, output, set, axes, limits");
      }
    }
    if (!doc["base"]) error(doc, "base", "missing: the base deck, relative to the sweep file");
    if (!doc["axes"]) error(doc, "axes", "missing: a list of axes, each a map of name: {key, values}");
    if (sweep.output.empty()) sweep.output = fs::path("results") / fs::path(path_).stem();
    if (!errors_.empty()) throw DeckErrors(errors_, {});
    sweep.n_set = set.size();
    expand(sweep, set, set_marks);
    if (!errors_.empty()) throw DeckErrors(errors_, {});
    return sweep;
  }

 private:
  // limits: {points: N}
  void read_limits(const YAML::Node& v, Sweep& sweep) {
    if (!v.IsMap()) {
      error(v, "limits", "expected a map, e.g. {points: 20000}");
      return;
    }
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string key = "limits." + it->first.Scalar();
      std::string text;
      if (it->first.Scalar() != "points") {
        error(it->first, key, "unknown key; valid keys here: points");
      } else if (scalar(it->second, key, text)) {
        const bool digits = !text.empty() && text.size() <= 9 &&
                            std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
        if (!digits || std::stoul(text) == 0) {
          error(it->second, key, "expected a whole number of points, 1 to 999999999");
        } else {
          sweep.max_points = std::stoul(text);
        }
      }
    }
  }

  void read_axes(const YAML::Node& axes, Sweep& sweep) {
    if (!axes.IsSequence() || axes.size() == 0) {
      error(axes, "axes", "expected a list of axes, each a map of name: {key, values}");
      return;
    }
    std::set<std::string> names, keys;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const YAML::Node axis = axes[a];
      const std::string where = "axes[" + std::to_string(a) + "]";
      if (!axis.IsMap() || axis.size() == 0) {
        error(axis, where, "an axis is a map of name: {key, values}");
        continue;
      }
      std::size_t length = 0;
      for (auto it = axis.begin(); it != axis.end(); ++it) {
        SweepParam p;
        p.name = it->first.Scalar();
        const std::string at = where + "." + p.name;
        const bool plain = !p.name.empty() && std::all_of(p.name.begin(), p.name.end(), [](unsigned char c) {
          return std::isalnum(c) || c == '_';
        });
        if (!plain) error(it->first, at, "a parameter name is letters, digits and _ (it names folders and columns)");
        if (!names.insert(p.name).second) error(it->first, at, "parameter '" + p.name + "' named twice");
        const YAML::Node spec = it->second;
        if (!spec.IsMap() || !spec["key"] || !spec["values"]) {
          error(spec, at, "expected {key: deck.key.path, values: [...]}");
          continue;
        }
        for (auto s = spec.begin(); s != spec.end(); ++s) {
          if (s->first.Scalar() != "key" && s->first.Scalar() != "values") {
            error(s->first, at + "." + s->first.Scalar(), "unknown key; valid keys here: key, values");
          }
        }
        if (!scalar(spec["key"], at + ".key", p.key)) continue;
        if (!keys.insert(p.key).second) error(spec["key"], at + ".key", "deck key " + p.key + " swept twice");
        const YAML::Node values = spec["values"];
        if (!values.IsSequence() || values.size() == 0) {
          error(values, at + ".values", "expected a non-empty list of values");
          continue;
        }
        for (std::size_t k = 0; k < values.size(); ++k) {
          std::string text;
          if (!scalar(values[k], at + ".values", text)) continue;
          p.values.push_back(text);
          p.marks.push_back(mark(values[k]));
        }
        if (length != 0 && p.values.size() != length) {
          error(values, at + ".values",
                std::to_string(p.values.size()) + " values; the other parameters of this axis (zipped) have " +
                    std::to_string(length));
        }
        length = p.values.size();
        p.axis = a;
        sweep.params.push_back(std::move(p));
      }
    }
  }

  // The product of the axes (each a zip of its parameters), the first axis outermost.
  void expand(Sweep& sweep, const std::vector<std::string>& set, const std::vector<Mark>& set_marks) {
    std::vector<std::size_t> axis_length;
    for (const auto& p : sweep.params) {
      if (axis_length.size() <= p.axis) axis_length.resize(p.axis + 1, 0);
      axis_length[p.axis] = p.values.size();
    }
    // The count, checked before anything is made of it (four axes of 65,536 values are 2^64 points).
    std::size_t count = 1;
    bool overflow = false;
    for (std::size_t n : axis_length) overflow = overflow || __builtin_mul_overflow(count, n, &count);
    if (overflow || count > sweep.max_points) {
      std::string sizes;
      for (std::size_t n : axis_length) sizes += (sizes.empty() ? "" : " x ") + std::to_string(n);
      error(Mark{path_, 1, 1}, "axes",
            sizes + " values make " + (overflow ? std::string("more than 2^64") : std::to_string(count)) +
                " points, more than limits.points (" + std::to_string(sweep.max_points) +
                "); a sweep that large is set with limits: {points: N} in the sweep file");
      return;
    }
    std::map<std::string, std::size_t> seen;
    for (std::size_t i = 0; i < count; ++i) {
      // index of each axis: the last axis varies fastest
      std::vector<std::size_t> at(axis_length.size());
      std::size_t rest = i;
      for (std::size_t a = axis_length.size(); a-- > 0;) {
        at[a] = rest % axis_length[a];
        rest /= axis_length[a];
      }
      SweepPoint point;
      point.overrides = set;
      point.marks = set_marks;
      for (std::size_t k = 0; k < sweep.params.size(); ++k) {
        const SweepParam& p = sweep.params[k];
        const std::size_t v = at[p.axis];
        point.values.push_back(p.values[v]);
        point.overrides.push_back(p.key + "=" + p.values[v]);
        point.marks.push_back(p.marks[v]);
        point.name += (k == 0 ? "" : "_") + p.name + "=" + name_part(p.values[v]);
      }
      if (const auto [first, fresh] = seen.try_emplace(point.name, i); !fresh) {
        error(point.marks.back(), "axes", "two points are both named " + point.name + " (points " +
                                              std::to_string(first->second + 1) + " and " + std::to_string(i + 1) +
                                              "); give values that differ as text");
      }
      sweep.points.push_back(std::move(point));
    }
  }

  std::string path_;
  std::vector<DeckError> errors_;
};

// Emits a deck tree node (maps in block style, scalars quoted as they were).
void emit(YAML::Emitter& out, const Node& n) {
  switch (n.kind) {
    case Node::Kind::null: out << YAML::Null; return;
    case Node::Kind::scalar:
      if (n.quoted) out << YAML::DoubleQuoted;
      out << n.text;
      return;
    case Node::Kind::sequence: out << YAML::Flow << YAML::BeginSeq << YAML::EndSeq; return;
    case Node::Kind::map:
      out << YAML::BeginMap;
      for (const Entry& e : n.entries) {
        out << YAML::Key << e.key << YAML::Value;
        emit(out, e.value);
      }
      out << YAML::EndMap;
      return;
  }
}

// Path-valued keys are relative to their deck's folder: rebased from `from` to `to`.
void rebase_paths(Node& n, const std::string& path, const fs::path& from, const fs::path& to) {
  if (n.kind == Node::Kind::scalar) {
    const KeySpec* spec = find_key(path);
    if (spec != nullptr && spec->type == Type::path && !n.text.empty() && fs::path(n.text).is_relative()) {
      n.text = fs::relative(fs::weakly_canonical(from / n.text), fs::weakly_canonical(to)).string();
    }
    return;
  }
  for (Entry& e : n.entries) rebase_paths(e.value, path.empty() ? e.key : path + "." + e.key, from, to);
}

// A small text file (a point's run.json), "" when unreadable.
// A CSV field, quoted, its quotes doubled (RFC 4180).
std::string csv_field(const std::string& v) {
  std::string out(1, '"');
  for (const char c : v) {
    out += c;
    if (c == '"') out += c;
  }
  out += '"';
  return out;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A deck's text without its leading comment lines (the header names paths relative to where the sweep
// was expanded from; the deck is the rest).
std::string without_header(const std::string& text) {
  std::size_t at = 0;
  while (at < text.size() && text[at] == '#') {
    const std::size_t eol = text.find('\n', at);
    at = eol == std::string::npos ? text.size() : eol + 1;
  }
  return text.substr(at);
}

// A point's deck errors, relocated: an override's error points at its value in the sweep file (located at
// the value's start, the override's column past "key="), named by the point unless it is one of the set's,
// which every point shares. Appended to `out` once each.
void add_located(const std::vector<DeckError>& errors, const SweepPoint& point, std::size_t n_set,
                 std::vector<DeckError>& out) {
  for (DeckError e : errors) {
    bool shared = false;
    if (e.file == "--set" && e.line >= 1 && static_cast<std::size_t>(e.line) <= point.marks.size()) {
      const std::size_t k = static_cast<std::size_t>(e.line - 1);
      const Mark& m = point.marks[k];
      const std::size_t eq = point.overrides[k].find('=');
      const int past = e.column - 1 - static_cast<int>(eq + 1);  // columns into the value
      e.file = m.file;
      e.line = m.line;
      e.column = m.column + std::max(0, past);
      shared = k < n_set;
    }
    if (!shared) e.message = "point " + point.name + ": " + e.message;
    const std::string text = e.str();
    if (std::none_of(out.begin(), out.end(), [&](const DeckError& x) { return x.str() == text; })) out.push_back(std::move(e));
  }
}

}  // namespace

Sweep read_sweep(const std::string& path) { return SweepReader(path).read(); }

std::string name_part(const std::string& value) {
  std::string out;
  for (const unsigned char c : value) {
    if (c == ' ' || c == '\t') continue;
    out += (std::isalnum(c) || c == '.' || c == '+' || c == '-') ? static_cast<char>(c) : '-';
  }
  return out;
}

std::string deck_yaml(const Node& root, const std::string& header) {
  YAML::Emitter out;
  out.SetIndent(2);
  emit(out, root);
  return header + out.c_str() + "\n";
}

ExpandResult expand_sweep(const Sweep& sweep) {
  const std::string base_text = read_deck_file(sweep.base.string());
  const fs::path base_dir = sweep.base.parent_path();
  // 1. every point's deck, validated in full, before anything is written
  std::vector<DeckError> errors;
  std::vector<std::string> decks;
  for (const SweepPoint& point : sweep.points) {
    core::throw_if_stop_requested("while the sweep's points were validated");
    try {
      load_deck_text(base_text, sweep.base.string(), point.overrides);
    } catch (const DeckErrors& e) {
      add_located(e.errors, point, sweep.n_set, errors);
      continue;
    }
    Node root;
    std::vector<DeckError> tree_errors;
    read_deck_tree(base_text, sweep.base.string(), point.overrides, root, tree_errors);
    const fs::path dir = sweep.output / point.name;
    rebase_paths(root, "", base_dir.empty() ? fs::path(".") : base_dir, dir);
    // (paths relative to the point's folder: the same text whatever folder the sweep is expanded from)
    const auto from_dir = [&](const fs::path& p) { return fs::relative(fs::weakly_canonical(p), fs::weakly_canonical(dir)).string(); };
    std::string header = "# Point " + point.name + " of the sweep " + from_dir(sweep.file) + ", written by `tribosim sweep`:\n" +
                         "# the deck " + from_dir(sweep.base) + " with\n";
    for (const std::string& o : point.overrides) header += "#   " + o + "\n";
    header += "# Rerun alone, in this folder: tribosim run deck.yaml -o .\n";
    decks.push_back(deck_yaml(root, header));
  }
  if (!errors.empty()) throw DeckErrors(errors, {});

  // 2. existing folders: the same deck is kept, another deck refused
  ExpandResult result;
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const fs::path dir = sweep.output / sweep.points[i].name;
    const fs::path deck = dir / "deck.yaml";
    PointState state = PointState::created;
    if (fs::exists(deck)) {
      if (without_header(read_deck_file(deck.string())) != without_header(decks[i])) {
        errors.push_back(DeckError{sweep.file, 0, 0, "",
                                   "point " + sweep.points[i].name + ": " + deck.string() +
                                       " holds another deck; remove the folder to rerun it with this sweep's"});
      }
      const std::string summary = fs::exists(dir / "run.json") ? read_text(dir / "run.json") : "";
      state = summary.find("\"status\": \"completed\"") != std::string::npos ? PointState::finished
                                                                              : PointState::unchanged;
    }
    result.state.push_back(state);
  }
  if (!errors.empty()) throw DeckErrors(errors, {});

  // 3. write: the decks of new points, then the lists
  fs::create_directories(sweep.output);
  std::set<std::string> names;
  std::string csv = "point";
  for (const SweepParam& p : sweep.params) csv += "," + p.name;
  csv += "\n";
  std::string list;
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const SweepPoint& point = sweep.points[i];
    names.insert(point.name);
    if (result.state[i] == PointState::created) {
      fs::create_directories(sweep.output / point.name);
      write_file_atomic(sweep.output / point.name / "deck.yaml", decks[i]);
    }
    csv += point.name;
    for (const std::string& v : point.values) {
      csv += ',';
      csv += csv_field(v);
    }
    csv += "\n";
    list += point.name;  // relative to the campaign folder: the campaign works from anywhere
    list += '\n';
  }
  write_file_atomic(sweep.output / "points.csv", csv);
  write_file_atomic(sweep.output / "points.list", list);
  write_file_atomic(sweep.output / "sweep.yaml", sweep.text);
  for (const auto& entry : fs::directory_iterator(sweep.output)) {
    if (entry.is_directory() && fs::exists(entry.path() / "deck.yaml") && !names.count(entry.path().filename().string())) {
      result.stale.push_back(entry.path().filename().string());
    }
  }
  std::sort(result.stale.begin(), result.stale.end());
  return result;
}

}  // namespace tribo::io
