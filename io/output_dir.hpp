// The output directory of one run: created (never through a dangling link), locked against a second run,
// and watched so that a run whose directory is removed or replaced stops instead of recreating it.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace tribo::io {

// Another run holds the directory's lock: the message names the lock file and its holder.
class OutputBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The directory was removed or replaced (another inode at its path) while the run wrote into it.
class OutputGone : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OutputDir {
 public:
  // The lock file's name in the directory.
  static constexpr const char* lock_name = "tribosim.lock";

  // Creates `path` (and its parents) unless it exists; refuses a path that is a symbolic link to nothing
  // or not a directory (std::runtime_error), and one whose lock another live process holds (OutputBusy).
  // The lock is flock(2) on `path`/tribosim.lock, released by the kernel when the process dies, so a
  // crashed run never blocks the next one; the file records the holder (pid, host, start, command).
  OutputDir(std::filesystem::path path, const std::string& command_line);
  ~OutputDir();  // removes the lock file and releases the lock
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Throws OutputGone when the directory at path() is no longer the one this run created or opened.
  void check() const;
  // False once check() has failed: nothing more can be written there.
  bool alive() const { return alive_; }

 private:
  std::filesystem::path path_;
  int dir_fd_ = -1, lock_fd_ = -1;
  mutable bool alive_ = true;
};

// The files a run writes into its directory that are present in `dir` (file names, sorted): run.json, run.h5,
// series.csv, snapshots.xdmf, contacts.xdmf, snap_NNNNNN.h5, checkpoint.h5, checkpoint.prev.h5, prepared.h5 and their
// ".tmp" siblings. Other files (a campaign point's deck.yaml and tribosim.log, the user's own) are not a
// run's outputs.
std::vector<std::string> run_outputs(const std::filesystem::path& dir);

// Removes run_outputs(dir); throws std::runtime_error naming the file that could not be removed.
void remove_run_outputs(const std::filesystem::path& dir);

}  // namespace tribo::io
