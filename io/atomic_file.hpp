// Atomic file replacement: write a temporary file beside the target, then rename it over the target.
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

namespace tribo::io {

// The temporary name used for `path`: the same name with ".tmp" appended, in the same directory (so the
// rename stays on one file system and is atomic).
std::filesystem::path temp_path(const std::filesystem::path& path);

// Removes a leftover temp_path(path) (file or link), calls write(temp_path(path)) to create the new
// contents (the writer must create the file, not open an existing one), then renames it over `path`. A reader sees
// either the old file or the new one, never a half-written one. If `write` throws, the temporary file is
// removed and the exception propagates; the old file is left untouched. Protects against interrupted
// processes, not against power loss (no fsync).
void replace_file_atomic(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& tmp)>& write);

// Writes `contents` to `path` atomically (temporary file + rename); throws std::runtime_error on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

}  // namespace tribo::io
