// UTF-8 validity, for the deck (which YAML requires to be UTF-8) and for JSON output (which must be).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace tribo::io {

// The length (1-4) of the valid UTF-8 sequence starting at text[i], or 0 when the bytes there are not one
// (a stray continuation byte, a truncated sequence, an overlong form, a surrogate, past U+10FFFF).
inline std::size_t utf8_sequence_at(std::string_view text, std::size_t i) {
  const auto c = static_cast<unsigned char>(text[i]);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  std::uint32_t cp = 0, min = 0;
  if ((c & 0xE0) == 0xC0) {
    n = 1, cp = c & 0x1Fu, min = 0x80;
  } else if ((c & 0xF0) == 0xE0) {
    n = 2, cp = c & 0x0Fu, min = 0x800;
  } else if ((c & 0xF8) == 0xF0) {
    n = 3, cp = c & 0x07u, min = 0x10000;
  } else {
    return 0;
  }
  for (std::size_t k = 1; k <= n; ++k) {
    if (i + k >= text.size()) return 0;
    const auto d = static_cast<unsigned char>(text[i + k]);
    if ((d & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (d & 0x3Fu);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n + 1;
}

// The offset of the first byte of `text` that is not valid UTF-8, or npos.
inline std::size_t invalid_utf8_at(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_sequence_at(text, i);
    if (n == 0) return i;
    i += n;
  }
  return std::string_view::npos;
}

// `text` fit to be echoed in a message: control characters (an ANSI escape, a newline) and bytes that are
// not UTF-8 as '?', at most `max` bytes of it, then "... (N bytes)".
inline std::string printable(std::string_view text, std::size_t max = 120) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && out.size() < max;) {
    const std::size_t n = utf8_sequence_at(text, i);
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (n == 0 || (n == 1 && (c < 0x20 || c == 0x7f))) {
      out += '?';
      ++i;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
  if (out.size() >= max && text.size() > out.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace tribo::io
