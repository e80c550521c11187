// Phases 1 and 2 of loading a deck: its text checked and read into a tree with locations, then the --set
// overrides applied to the tree (io/deck.cpp validates and builds from it).
#include "io/deck_tree.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <unordered_map>

#include "io/utf8.hpp"

namespace tribo::io {

const Node* Node::find(std::string_view key) const {
  for (const auto& e : entries) {
    if (e.key == key) return &e.value;
  }
  return nullptr;
}
Node* Node::find(std::string_view key) {
  for (auto& e : entries) {
    if (e.key == key) return &e.value;
  }
  return nullptr;
}

std::vector<std::string> split_path(std::string_view path) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    out.emplace_back(path.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
    if (dot == std::string_view::npos) return out;
    start = dot + 1;
  }
}

std::string parent_of(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  return dot == std::string::npos ? std::string() : path.substr(0, dot);
}
std::string leaf_of(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

const char* kind_word(Node::Kind k) {
  switch (k) {
    case Node::Kind::null: return "nothing";
    case Node::Kind::scalar: return "a value";
    case Node::Kind::map: return "a map";
    case Node::Kind::sequence: return "a list";
  }
  return "?";
}

namespace {

// Reads the YAML text into a tree and applies the overrides, collecting errors.
class TreeReader {
 public:
  TreeReader(const std::string& path, std::vector<DeckError>& errors) : path_(path), errors_(errors) {}

  void error(const Mark& m, const std::string& key, const std::string& message) {
    errors_.push_back(DeckError{m.file, m.line, m.column, key, message});
  }

  Mark yaml_mark(const YAML::Mark& m) const {
    if (m.line < 0) return Mark{path_, 1, 1};
    return Mark{path_, m.line + 1, m.column + 1};
  }

  // ---- Phase 1: YAML -> tree ----
  bool read_yaml(const std::string& text) {
    YAML::Node doc;
    try {
      doc = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      error(yaml_mark(e.mark), "", "malformed YAML: " + e.msg);
      return false;
    }
    if (doc.IsNull()) {
      error(Mark{path_, 1, 1}, "", "empty deck");
      return false;
    }
    if (!doc.IsMap()) {
      error(yaml_mark(doc.Mark()), "", std::string("the deck must be a map of keys, got ") +
                                           (doc.IsSequence() ? "a list" : "a value"));
      return false;
    }
    convert(doc, root_, "", yaml_mark(doc.Mark()), 0);
    root_.mark = Mark{path_, 1, 1};
    return true;
  }

  void convert(const YAML::Node& in, Node& out, const std::string& path, const Mark& fallback, int depth) {
    out.mark = in.Mark().line < 0 ? fallback : yaml_mark(in.Mark());
    // Aliases are expanded here: a few hundred bytes of nested aliases ("billion laughs") would be
    // billions of nodes, so the walk stops at max_deck_nodes.
    if (++nodes_ > max_deck_nodes) {
      if (nodes_ == max_deck_nodes + 1) {
        error(out.mark, path, "more than " + std::to_string(max_deck_nodes) +
                                  " YAML nodes (aliases expanded): too large for a deck");
      }
      out.kind = Node::Kind::null;
      return;
    }
    switch (in.Type()) {
      case YAML::NodeType::Null:
      case YAML::NodeType::Undefined:
        out.kind = Node::Kind::null;
        out.mark = fallback;  // yaml-cpp puts a null's mark on the next token
        return;
      case YAML::NodeType::Scalar:
        out.kind = Node::Kind::scalar;
        out.text = in.Scalar();
        out.quoted = in.Tag() == "!";
        return;
      case YAML::NodeType::Sequence:
        out.kind = Node::Kind::sequence;
        return;
      case YAML::NodeType::Map:
        out.kind = Node::Kind::map;
        break;
    }
    if (depth > max_deck_depth) {
      error(out.mark, path, "nesting too deep");
      out.kind = Node::Kind::null;
      return;
    }
    // Map entries; the first of duplicated keys wins (as in yaml-cpp), the others are errors.
    std::unordered_map<std::string, int> first_line;  // key -> line of its first occurrence
    for (auto it = in.begin(); it != in.end() && nodes_ <= max_deck_nodes; ++it) {
      const Mark key_mark = yaml_mark(it->first.Mark());
      if (!it->first.IsScalar()) {
        error(key_mark, path, "keys must be plain names");
        continue;
      }
      const std::string key = it->first.Scalar();
      const std::string full = path.empty() ? key : path + "." + key;
      if (const auto [first, fresh] = first_line.try_emplace(key, key_mark.line); !fresh) {
        error(key_mark, full, "duplicate key '" + key + "' (first at line " + std::to_string(first->second) + ")");
        continue;
      }
      Entry entry;
      entry.key = key;
      entry.key_mark = key_mark;
      convert(it->second, entry.value, full, key_mark, depth + 1);
      out.entries.push_back(std::move(entry));
    }
  }

  // ---- Phase 2: --set key.path=value ----
  void apply_overrides() {
    for (std::size_t i = 0; i < overrides_.size(); ++i) {
      const std::string& text = overrides_[i];
      const int line = static_cast<int>(i) + 1;
      auto at = [&](std::size_t offset) { return Mark{"--set", line, static_cast<int>(offset) + 1}; };
      const std::size_t eq = text.find('=');
      if (eq == std::string::npos || eq == 0) {
        error(at(0), "", "expected key.path=value, got '" + text + "'");
        continue;
      }
      const std::string key_path = text.substr(0, eq);
      const std::vector<std::string> segments = split_path(key_path);
      // the column of each segment, for errors about it
      std::vector<std::size_t> seg_offset;
      bool empty_segment = false;
      std::size_t offset = 0;
      for (const auto& s : segments) {
        seg_offset.push_back(offset);
        empty_segment = empty_segment || s.empty();
        offset += s.size() + 1;
      }
      if (empty_segment) {
        error(at(0), key_path, "empty key name in '" + key_path + "'");
        continue;
      }
      // the value, as a YAML scalar
      const std::string value_text = text.substr(eq + 1);
      YAML::Node value;
      try {
        value = YAML::Load(value_text);
      } catch (const YAML::Exception& e) {
        error(at(eq + 1 + static_cast<std::size_t>(std::max(0, e.mark.column))), key_path,
              "malformed value: " + e.msg);
        continue;
      }
      if (!value.IsNull() && !value.IsScalar()) {
        error(at(eq + 1), key_path, "expected a single value, got " + std::string(value.IsMap() ? "a map" : "a list"));
        continue;
      }
      // walk/create the sections, then set the leaf
      Node* cur = &root_;
      for (std::size_t k = 0; k < segments.size(); ++k) {
        Node* next = cur->find(segments[k]);
        if (next == nullptr) {
          Entry e;
          e.key = segments[k];
          e.key_mark = at(seg_offset[k]);
          e.value.mark = at(seg_offset[k]);
          e.value.kind = Node::Kind::map;
          cur->entries.push_back(std::move(e));
          next = &cur->entries.back().value;
        } else if (k + 1 == segments.size()) {
          for (auto& e : cur->entries) {
            if (e.key == segments[k]) e.key_mark = at(seg_offset[k]);
          }
        }
        if (k + 1 == segments.size()) {
          Node leaf;
          leaf.kind = value.IsNull() ? Node::Kind::null : Node::Kind::scalar;
          if (value.IsScalar()) {
            leaf.text = value.Scalar();
            leaf.quoted = value.Tag() == "!";
          }
          leaf.mark = at(eq + 1);
          *next = std::move(leaf);
        } else if (next->kind != Node::Kind::map) {
          next->kind = Node::Kind::map;
          next->entries.clear();
          next->mark = at(seg_offset[k]);
        }
        cur = next;
      }
    }
  }

  Node root_;
  std::vector<std::string> overrides_;

 private:
  const std::string& path_;
  std::vector<DeckError>& errors_;
  std::size_t nodes_ = 0;  // YAML nodes converted so far (convert)
};

}  // namespace

bool read_deck_tree(const std::string& text, const std::string& path, const std::vector<std::string>& overrides,
                    Node& root, std::vector<DeckError>& errors) {
  TreeReader reader(path, errors);
  reader.overrides_ = overrides;
  if (!reader.read_yaml(text)) return false;
  reader.apply_overrides();
  root = std::move(reader.root_);
  return true;
}

namespace {

[[noreturn]] void deck_file_error(const std::string& path, int line, int column, const std::string& message) {
  throw DeckErrors({DeckError{path, line, column, "", message}}, {});
}

// 1-based line and column (in bytes) of offset `at` in `text`.
std::pair<int, int> line_column(std::string_view text, std::size_t at) {
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t k = 0; k < at && k < text.size(); ++k) {
    if (text[k] == '\n') {
      ++line;
      line_start = k + 1;
    }
  }
  return {line, static_cast<int>(at - line_start) + 1};
}

// The deepest bracket nesting of a flow collection ({...} or [...]) outside quotes and comments, and where
// it first passes `limit` (npos when it does not): yaml-cpp recurses per level and gives up past ~2000
// with a bare "bad file", so deeper texts are refused here with a location.
std::size_t flow_nesting_past(std::string_view text, int limit) {
  int depth = 0;
  char quote = 0;
  bool comment = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (comment) {
      comment = c != '\n';
    } else if (quote != 0) {
      if (c == '\\' && quote == '"') ++k;
      else if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (k == 0 || text[k - 1] == ' ' || text[k - 1] == '\t' || text[k - 1] == '\n')) {
      comment = true;
    } else if (c == '{' || c == '[') {
      if (++depth > limit) return k;
    } else if (c == '}' || c == ']') {
      depth = std::max(0, depth - 1);
    }
  }
  return std::string_view::npos;
}

}  // namespace

void check_deck_text(const std::string& text, const std::string& path) {
  if (text.size() > max_deck_bytes) {
    deck_file_error(path, 0, 0, "the deck is " + std::to_string(text.size()) + " bytes, more than a deck can be (" +
                                    std::to_string(max_deck_bytes) + " bytes): not a deck?");
  }
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    const auto [line, column] = line_column(text, nul);
    deck_file_error(path, line, column, "a NUL byte: the deck must be a YAML text file");
  }
  if (const std::size_t bad = invalid_utf8_at(text); bad != std::string_view::npos) {
    const auto [line, column] = line_column(text, bad);
    deck_file_error(path, line, column, "not valid UTF-8 (a YAML deck is UTF-8 text)");
  }
  if (const std::size_t deep = flow_nesting_past(text, max_deck_depth); deep != std::string_view::npos) {
    const auto [line, column] = line_column(text, deep);
    deck_file_error(path, line, column, "nesting deeper than " + std::to_string(max_deck_depth) + " levels");
  }
}

std::string read_deck_file(const std::string& path) {
  // Only a regular file is a deck: a directory, a FIFO (which would block) or a device (/dev/zero, never
  // ending) is refused before it is opened for reading; O_NONBLOCK so that a FIFO swapped in meanwhile
  // does not block the open either.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) deck_file_error(path, 0, 0, std::string("cannot open the deck: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) deck_file_error(path, 0, 0, "is a directory, not a deck file");
  if (!S_ISREG(st.st_mode)) deck_file_error(path, 0, 0, "is not a regular file (a FIFO, socket or device): not a deck");
  if (static_cast<std::uintmax_t>(st.st_size) > max_deck_bytes) {
    deck_file_error(path, 0, 0, "the deck is " + std::to_string(st.st_size) + " bytes, more than a deck can be (" +
                                    std::to_string(max_deck_bytes) + " bytes): not a deck?");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) deck_file_error(path, 0, 0, std::string("cannot open the deck: ") + std::strerror(errno));
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      deck_file_error(path, 0, 0, std::string("cannot read the deck: ") + std::strerror(err));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > max_deck_bytes) break;  // check_deck_text says so
  }
  ::close(fd);
  return text;
}

}  // namespace tribo::io
