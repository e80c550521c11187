// Helpers of the end-to-end tests (tests/app): run the built tribosim in a directory of its own and read
// what it leaves behind (series.csv, run.json, run.h5, snapshots).
#pragma once

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/h5.hpp"

extern char** environ;

namespace cli_test {

namespace fs = std::filesystem;
namespace h5 = tribo::io::h5;

inline const std::string exe = TRIBOSIM_EXE;
inline const std::string source_dir = TRIBO_SOURCE_DIR;
inline const std::string quickstart = source_dir + "/decks/quickstart.yaml";

// The quickstart deck's time step (decks/quickstart.yaml).
inline constexpr double h = 1e-8;

// A fresh, empty directory for one test: TRIBO_BINARY_DIR/test_cli/<name>.
inline fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(TRIBO_BINARY_DIR) / "test_cli" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline std::string quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// `a` then `b`: a command line and more options.
inline std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct Result {
  int code = -1;  // exit status, or -1 when the process did not exit normally
  std::string out, err;
};

// Runs tribosim with `args` in the working directory `cwd`; stdout and stderr go to files in `dir`. With a
// `shell_prefix` (e.g. "ulimit -f 100;") the command runs through bash after it.
inline Result tribosim(const fs::path& dir, const std::vector<std::string>& args, const fs::path& cwd = {},
                       const std::string& shell_prefix = "") {
  std::string command = shell_prefix + "cd ";
  command += quoted((cwd.empty() ? dir : cwd).string());
  command += " && exec ";
  command += quoted(exe);
  for (const auto& a : args) {
    command += ' ';
    command += quoted(a);
  }
  command += " > " + quoted((dir / "stdout.txt").string()) + " 2> " + quoted((dir / "stderr.txt").string());
  const int status = std::system(shell_prefix.empty() ? command.c_str() : ("bash -c " + cli_test::quoted(command)).c_str());
  Result r;
  r.code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(dir / "stdout.txt");
  r.err = read_text(dir / "stderr.txt");
  return r;
}

inline std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// --- run.json ---

// A small JSON validator (RFC 8259 grammar, no semantic checks): true when `text` is one JSON value.
class JsonChecker {
 public:
  explicit JsonChecker(const std::string& text) : s_(text) {}
  bool valid() {
    ws();
    if (!value()) return false;
    ws();
    return i_ == s_.size();
  }

 private:
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  bool eat(char c) {
    ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool literal(const char* word) {
    const std::string w(word);
    if (s_.compare(i_, w.size(), w) != 0) return false;
    i_ += w.size();
    return true;
  }
  bool string() {
    if (!eat('"')) return false;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (static_cast<unsigned char>(s_[i_]) < 0x20) return false;
      if (s_[i_] == '\\') ++i_;
      ++i_;
    }
    return i_++ < s_.size();
  }
  bool digits() {
    const std::size_t start = i_;
    while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
    return i_ > start;
  }
  bool number() {
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    if (i_ < s_.size() && s_[i_] == '0') {
      ++i_;
    } else if (!digits()) {
      return false;
    }
    if (i_ < s_.size() && s_[i_] == '.' && (++i_, !digits())) return false;
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (!digits()) return false;
    }
    return true;
  }
  bool value() {
    ws();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      if (eat('}')) return true;
      do {
        if (!string() || !eat(':') || !value()) return false;
      } while (eat(','));
      return eat('}');
    }
    if (c == '[') {
      ++i_;
      if (eat(']')) return true;
      do {
        if (!value()) return false;
      } while (eat(','));
      return eat(']');
    }
    if (c == '"') return string();
    if (c == 't') return literal("true");
    if (c == 'f') return literal("false");
    if (c == 'n') return literal("null");
    return number();
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

// The raw text of the value after the first `"key": ` (up to the next ',' '}' or newline; whole string
// literals), or "" when the key is absent. Enough for run.json's scalar fields.
inline std::string json_raw(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\": ";
  const std::size_t at = json.find(tag);
  if (at == std::string::npos) return "";
  std::size_t b = at + tag.size(), e = b;
  if (json[b] == '"') {
    for (e = b + 1; e < json.size() && json[e] != '"'; ++e)
      if (json[e] == '\\') ++e;
    return json.substr(b, e + 1 - b);
  }
  while (e < json.size() && json[e] != ',' && json[e] != '}' && json[e] != '\n') ++e;
  return json.substr(b, e - b);
}

inline double json_number(const std::string& json, const std::string& key) {
  const std::string raw = json_raw(json, key);
  INFO("run.json key " << key << " = '" << raw << "'");
  REQUIRE_FALSE(raw.empty());
  std::size_t used = 0;
  const double value = std::stod(raw, &used);
  REQUIRE(used == raw.size());
  return value;
}

inline std::int64_t json_int(const std::string& json, const std::string& key) {
  const double value = json_number(json, key);
  REQUIRE(value == std::floor(value));
  return static_cast<std::int64_t>(value);
}

inline std::string run_json(const fs::path& out) {
  const std::string json = read_text(out / "run.json");
  INFO(json);
  REQUIRE(JsonChecker(json).valid());
  return json;
}

// --- outputs ---

// series.csv: the header and the rows as numbers.
struct Csv {
  std::string header;
  std::vector<std::vector<double>> rows;
};

inline Csv read_csv(const fs::path& path) {
  const auto lines = lines_of(read_text(path));
  REQUIRE_FALSE(lines.empty());
  Csv csv{lines[0], {}};
  const std::size_t columns = static_cast<std::size_t>(std::count(lines[0].begin(), lines[0].end(), ',')) + 1;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    std::vector<double> row;
    std::istringstream in(lines[k]);
    for (std::string cell; std::getline(in, cell, ',');) row.push_back(std::stod(cell));
    INFO("series.csv line " << k + 1 << ": " << lines[k]);
    REQUIRE(row.size() == columns);
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

// One snapshot file, snap_NNNNNN.h5: its time and per-disk datasets.
struct Snapshot {
  double t = 0;
  std::vector<double> x, y, vx, vy, omega;
  std::vector<std::int32_t> kind;
};

inline Snapshot read_snapshot(const fs::path& out, std::int64_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "snap_%06lld", static_cast<long long>(index));
  const fs::path file_path = out / (std::string(name) + ".h5");
  INFO(file_path);
  REQUIRE(fs::exists(file_path));
  const h5::File file = h5::File::open_read(file_path);
  const h5::Group g = file.open_group(name);
  Snapshot s;
  s.t = g.attr_double("t");
  s.x = g.open_dataset("x").read_doubles();
  s.y = g.open_dataset("y").read_doubles();
  s.vx = g.open_dataset("vx").read_doubles();
  s.vy = g.open_dataset("vy").read_doubles();
  s.omega = g.open_dataset("omega").read_doubles();
  s.kind = g.open_dataset("kind").read_int32();
  return s;
}

inline std::vector<double> run_h5_series(const fs::path& out, const std::string& column) {
  const h5::File file = h5::File::open_read(out / "run.h5");
  return file.open_group("series").open_dataset(column).read_doubles();
}

// No temporary files of the atomic writes left behind.
inline void check_no_temporaries(const fs::path& out) {
  for (const auto& name : names_in(out)) {
    INFO(name);
    CHECK_FALSE(contains(name, ".tmp"));
  }
}

// The quickstart deck's columns (bonded sample: the damage columns; the energy budget always).
inline const std::string series_header =
    "t[s],mu[-],beta[-],broken_bonds[-],third_body_particles[-],H_3c[m],H_3c_d[-],H_3c_over_h[-],I[-],slip_lw[-],"
    "nlgs_sweeps[-],nlgs_residual[-],W_walls[J],W_gravity[J],E_kin[J],E_stored[J],D_damage[J],"
    "D_contact[J],E_coh[J],E_regap[J],energy_residual[-],energy_error[-],contacts[-],active_contacts[-],F_t[N],F_n[N],upper_wall_y[m],lower_wall_x[m]";

// Rows equal value by value, NaN (not measured, e.g. I without a third body) equal to NaN.
inline bool same_row(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!(a[k] == b[k] || (std::isnan(a[k]) && std::isnan(b[k])))) return false;
  }
  return true;
}

// Index of the column `name` (header entry `name[unit]`) in a series.csv header.
inline std::size_t column(const Csv& csv, const std::string& name) {
  std::istringstream in(csv.header);
  std::size_t k = 0;
  for (std::string cell; std::getline(in, cell, ','); ++k) {
    if (cell.substr(0, cell.find('[')) == name) return k;
  }
  FAIL("no column " << name << " in " << csv.header);
  return 0;
}

// A tribosim started in the background (posix_spawn), its stdout and stderr in dir/stdout.txt, stderr.txt.
struct Spawned {
  pid_t pid = -1;
  fs::path dir;
  std::string err() const { return read_text(dir / "stderr.txt"); }
};

inline Spawned spawn_tribosim(const fs::path& dir, const std::vector<std::string>& args) {
  std::vector<std::string> all = {exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  const std::string out_txt = (dir / "stdout.txt").string(), err_txt = (dir / "stderr.txt").string();
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, out_txt.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, STDERR_FILENO, err_txt.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Spawned s;
  s.dir = dir;
  const int spawned = posix_spawn(&s.pid, exe.c_str(), &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  REQUIRE(spawned == 0);
  return s;
}

// Polls until `ready()` or the process exits (then false) or `seconds` pass (FAIL).
template <class Ready>
bool wait_until(const Spawned& p, Ready ready, double seconds = 600.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (!ready()) {
    if (waitpid(p.pid, &status, WNOHANG) == p.pid) return false;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(p.pid, SIGKILL);
      waitpid(p.pid, &status, 0);
      FAIL("tribosim did not reach the expected state in time");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// The exit code of a spawned tribosim (-1 when killed by a signal), within `seconds` (else killed, FAIL).
inline int exit_code(const Spawned& p, double seconds = 300.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (waitpid(p.pid, &status, WNOHANG) != p.pid) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(p.pid, SIGKILL);
      waitpid(p.pid, &status, 0);
      FAIL("tribosim did not end in time");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace cli_test
