// FNV-1a, 64 bits: what tells one run's bytes from another's (a series prefix a checkpoint covers, a sealed
// checkpoint, the disks of a packing file). Not cryptographic: it finds damage and mix-ups, not attackers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace tribo::io {

inline constexpr std::uint64_t fnv_offset = 14695981039346656037ull;

inline std::uint64_t fnv1a(std::uint64_t h, const char* data, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) h = (h ^ static_cast<unsigned char>(data[k])) * 1099511628211ull;
  return h;
}

// A 64-bit hash (or id) as the 16 lower-case hex digits it is written as everywhere.
inline std::string hex16(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

}  // namespace tribo::io
