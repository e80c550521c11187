// The output directory of one run: creation, lock, watch.
#include "io/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <string>
#include <system_error>

namespace tribo::io {
namespace {

std::string errno_text() { return std::strerror(errno); }

bool same_file(const struct stat& a, const struct stat& b) { return a.st_dev == b.st_dev && a.st_ino == b.st_ino; }

std::string holder_text(const std::string& command_line) {
  char host[256] = "?";
  gethostname(host, sizeof host - 1);
  char when[64] = "?";
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  if (gmtime_r(&now, &utc) != nullptr) std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return "pid " + std::to_string(getpid()) + " on " + host + ", started " + when + ": " + command_line + "\n";
}

std::string read_all(int fd) {
  std::string text;
  char buf[1024];
  ssize_t n = 0;
  while ((n = pread(fd, buf, sizeof buf, static_cast<off_t>(text.size()))) > 0 && text.size() < 4096) {
    text.append(buf, static_cast<std::size_t>(n));
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

}  // namespace

OutputDir::OutputDir(std::filesystem::path path, const std::string& command_line) : path_(std::move(path)) {
  const std::string name = path_.string();
  struct stat st {};
  if (lstat(path_.c_str(), &st) == 0 && S_ISLNK(st.st_mode) && stat(path_.c_str(), &st) != 0) {
    std::error_code ec;
    const auto target = std::filesystem::read_symlink(path_, ec);
    throw std::runtime_error("output directory " + name + " is a symbolic link to " +
                             (ec ? std::string("?") : target.string()) + ", which does not exist");
  }
  std::error_code ec;
  std::filesystem::create_directories(path_, ec);
  if (ec) throw std::runtime_error("cannot create the output directory " + name + ": " + ec.message());
  if (stat(path_.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    throw std::runtime_error("output path " + name + " exists and is not a directory");
  }
  dir_fd_ = open(path_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd_ < 0) throw std::runtime_error("cannot open the output directory " + name + ": " + errno_text());

  // The lock: open (never through a link), flock, and make sure the file locked is still the one at the
  // path (a run ending meanwhile removes it), else again.
  const std::filesystem::path lock = path_ / lock_name;
  for (int attempt = 0;; ++attempt) {
    lock_fd_ = openat(dir_fd_, lock_name, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (lock_fd_ < 0) {
      const std::string why = errno_text();
      close(dir_fd_);
      throw std::runtime_error("cannot create the lock file " + lock.string() + ": " + why);
    }
    if (flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      const std::string holder = read_all(lock_fd_);
      close(lock_fd_);
      close(dir_fd_);
      throw OutputBusy("output directory " + name + " is in use by another run (" + lock.string() + ": " +
                       (holder.empty() ? std::string("starting") : holder) +
                       "); wait for it to end or choose another -o");
    }
    struct stat locked {}, at_path {};
    if (fstat(lock_fd_, &locked) == 0 && fstatat(dir_fd_, lock_name, &at_path, AT_SYMLINK_NOFOLLOW) == 0 &&
        same_file(locked, at_path)) {
      break;
    }
    close(lock_fd_);
    if (attempt > 100) {
      close(dir_fd_);
      throw OutputBusy("cannot lock " + lock.string() + ": it keeps being replaced");
    }
  }
  const std::string holder = holder_text(command_line);
  if (ftruncate(lock_fd_, 0) != 0 || pwrite(lock_fd_, holder.data(), holder.size(), 0) < 0) {
    // The lock holds without its text; a second run then reports the holder as "starting".
  }
}

OutputDir::~OutputDir() {
  if (lock_fd_ >= 0) {
    if (alive_) unlinkat(dir_fd_, lock_name, 0);
    close(lock_fd_);
  }
  if (dir_fd_ >= 0) close(dir_fd_);
}

void OutputDir::check() const {
  struct stat now {}, mine {};
  if (!alive_) throw OutputGone("output directory " + path_.string() + " was removed or replaced during the run");
  if (stat(path_.c_str(), &now) != 0 || fstat(dir_fd_, &mine) != 0 || !same_file(now, mine)) {
    alive_ = false;
    throw OutputGone("output directory " + path_.string() + " was removed or replaced during the run");
  }
}

namespace {

bool is_run_output(std::string name) {
  if (name.size() > 4 && name.ends_with(".tmp")) name.resize(name.size() - 4);
  for (const char* fixed : {"run.json", "run.h5", "series.csv", "snapshots.xdmf", "contacts.xdmf", "checkpoint.h5", "checkpoint.prev.h5",
                            "prepared.h5"}) {
    if (name == fixed) return true;
  }
  // snap_NNNNNN.h5 (six digits or more)
  if (!name.starts_with("snap_") || !name.ends_with(".h5") || name.size() < 14) return false;
  const std::string digits = name.substr(5, name.size() - 8);
  return digits.find_first_not_of("0123456789") == std::string::npos;
}

}  // namespace

std::vector<std::string> run_outputs(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::string name = it->path().filename().string();
    if (is_run_output(name)) names.push_back(std::move(name));
  }
  std::sort(names.begin(), names.end());
  return names;
}

void remove_run_outputs(const std::filesystem::path& dir) {
  for (const std::string& name : run_outputs(dir)) {
    std::error_code ec;
    std::filesystem::remove(dir / name, ec);
    if (ec) throw std::runtime_error("cannot remove " + (dir / name).string() + ": " + ec.message());
  }
}

}  // namespace tribo::io
