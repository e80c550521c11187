// Atomic file replacement through a temporary file and rename(2).
#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

namespace tribo::io {

std::filesystem::path temp_path(const std::filesystem::path& path) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  return tmp;
}

void replace_file_atomic(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& tmp)>& write) {
  const std::filesystem::path tmp = temp_path(path);
  // A leftover temporary (or a link someone put there) is removed, so that the writer creates a new file
  // and never writes through a link; rename(2) below replaces a link at `path` itself, not its target.
  std::error_code gone;
  std::filesystem::remove(tmp, gone);
  // Produce the temporary file; on any failure leave no temporary behind.
  try {
    write(tmp);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  // rename(2) replaces the target atomically.
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  }
}

void write_file_atomic(const std::filesystem::path& path, std::string_view contents) {
  replace_file_atomic(path, [contents](const std::filesystem::path& tmp) {
    // Write every byte, then close and check that the close succeeded too (it flushes).
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    std::FILE* raw = fd >= 0 ? ::fdopen(fd, "wb") : nullptr;
    if (raw == nullptr && fd >= 0) ::close(fd);
    if (raw == nullptr)
      throw std::runtime_error("cannot create " + tmp.string() + ": " + std::strerror(errno));
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(raw, std::fclose);
    if (!contents.empty() && std::fwrite(contents.data(), 1, contents.size(), file.get()) != contents.size())
      throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
    if (std::fclose(file.release()) != 0)
      throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
  });
}

}  // namespace tribo::io
