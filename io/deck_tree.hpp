// Phases 1 and 2 of loading a deck: the YAML text (checked by check_deck_text) as a tree with the location
// of every key and value, and the --set overrides applied to it, before any key is checked.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "io/deck.hpp"

namespace tribo::io {

struct Mark {
  std::string file;
  int line = 0, column = 0;  // 1-based, 0 = unknown
};

// The deck as a tree with locations (yaml-cpp's nodes lose duplicates' order and can't be edited const).
struct Entry;
struct Node {
  enum class Kind { null, scalar, map, sequence };
  Kind kind = Kind::null;
  std::string text;      // scalars
  bool quoted = false;   // the scalar was quoted in the YAML (its mark is at the quote)
  Mark mark;
  std::vector<Entry> entries;  // maps, in document order, duplicates removed

  const Node* find(std::string_view key) const;
  Node* find(std::string_view key);
};
struct Entry {
  std::string key;
  Mark key_mark;
  Node value;
};

// Dotted key paths: "a.b.c" -> {"a", "b", "c"}; parent "a.b", leaf "c".
std::vector<std::string> split_path(std::string_view path);
std::string parent_of(const std::string& path);
std::string leaf_of(const std::string& path);
// "nothing", "a value", "a map", "a list".
const char* kind_word(Node::Kind k);

// Reads `text` (YAML; at most max_deck_nodes nodes once aliases are expanded, duplicate keys refused)
// into `root`, then applies the "key.path=value" overrides (located as file "--set", line = which
// override). Errors are appended to `errors`; false when the text is not a map of keys at all.
bool read_deck_tree(const std::string& text, const std::string& path, const std::vector<std::string>& overrides,
                    Node& root, std::vector<DeckError>& errors);

}  // namespace tribo::io
