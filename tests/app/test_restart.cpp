// Checkpoint and restart, end to end (the issue on runs that outlive their time limit): a run of 2N steps
// and a run of N steps continued for N more are the same run, bit for bit, on cell-small with its
// preparation, heat and broken bonds; a stop on request writes a checkpoint and exits 75; a checkpoint of
// another deck or of another format version is refused.
#include <hdf5.h>
#include <sys/stat.h>
#include <signal.h>

#include <cstdio>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <fstream>

#include "io/checkpoint.hpp"
#include "io/disk_file.hpp"
#include "io/h5.hpp"
#include "io/hash.hpp"
#include "support/cli.hpp"

using namespace cli_test;
namespace fs = std::filesystem;
namespace h5 = tribo::io::h5;

namespace {

const std::string cell_small = source_dir + "/decks/paper/cell-small.yaml";

// cell-small to `duration`, a checkpoint every 10 us, snapshots every 10 us.
std::vector<std::string> cell_run(const std::string& duration, const std::string& out_flag, const fs::path& out) {
  return {"run",   cell_small, out_flag, out.string(), "-q", "--set", "time.duration=" + duration,
          "--set", "output.checkpoint.interval=1e-5 s"};
}

// The datasets of snapshot k of two runs, bit for bit (NaN equal to NaN).
bool same_snapshot(const fs::path& a, const fs::path& b, std::int64_t k) {
  char name[32];
  std::snprintf(name, sizeof name, "snap_%06lld", static_cast<long long>(k));
  const h5::File fa = h5::File::open_read(a / (std::string(name) + ".h5"));
  const h5::File fb = h5::File::open_read(b / (std::string(name) + ".h5"));
  const h5::Group ga = fa.open_group(name), gb = fb.open_group(name);
  if (ga.attr_double("t") != gb.attr_double("t")) return false;
  for (const char* field : {"x", "y", "vx", "vy", "omega", "kind", "beta_i", "T"}) {
    if (ga.has(field) != gb.has(field)) return false;
    if (ga.has(field) && !same_row(ga.open_dataset(field).read_doubles(), gb.open_dataset(field).read_doubles())) {
      return false;
    }
  }
  return ga.has("beta_i") && ga.has("T");
}

}  // namespace

TEST_CASE("restart: 2N steps and N steps continued for N are the same run, bit for bit", "[restart]") {
  const fs::path dir = fresh_dir("restart_exact");
  const fs::path whole = dir / "whole", parts = dir / "parts";
  // 4000 steps at once; 2000, then extended to 4000 (a completed run made longer).
  REQUIRE(tribosim(dir, cell_run("4e-5 s", "-o", whole)).code == 0);
  REQUIRE(tribosim(dir, cell_run("2e-5 s", "-o", parts)).code == 0);
  const Result r = tribosim(dir, cell_run("4e-5 s", "--restart", parts));
  INFO(r.err);
  REQUIRE(r.code == 0);

  // The same series, byte for byte, with bonds broken and heat made along the way.
  const std::string a = read_text(whole / "series.csv"), b = read_text(parts / "series.csv");
  CHECK(a == b);
  const Csv csv = read_csv(whole / "series.csv");
  CHECK(csv.rows.size() == 401);
  CHECK(csv.rows.back()[column(csv, "broken_bonds")] >= 3);
  CHECK(csv.rows.back()[column(csv, "dT_max")] > 0.0);
  // The same snapshots, numbered on from the checkpoint, and the same final state in run.h5.
  const std::string ja = run_json(whole), jb = run_json(parts);
  REQUIRE(json_int(jb, "snapshots") == json_int(ja, "snapshots"));
  for (std::int64_t k = 0; k < json_int(ja, "snapshots"); ++k) {
    INFO("snapshot " << k);
    CHECK(same_snapshot(whole, parts, k));
  }
  CHECK(run_h5_series(whole, "mu") == run_h5_series(parts, "mu"));
  // run.json: the totals of both segments, and each segment.
  CHECK(json_int(jb, "steps_done") == 4000);
  CHECK(json_number(jb, "mean_sweeps") == json_number(ja, "mean_sweeps"));
  CHECK(contains(jb, "\"segments\": [{\"command_line\": "));
  CHECK(contains(jb, "\"first_step\": 0, \"last_step\": 2000"));
  CHECK(contains(jb, "\"first_step\": 2000, \"last_step\": 4000"));
  // The preparation's record survives the restart: the same as the whole run's but for its wall time.
  const auto preparation = [](const std::string& json) {
    const std::size_t a = json.find("\"preparation\": {"), b = json.find("\"wall_time_s\"", a);
    return a == std::string::npos || b == std::string::npos ? std::string() : json.substr(a, b - a);
  };
  CHECK(contains(preparation(jb), "\"at_rest\": true, \"steps\": "));
  CHECK(preparation(jb) == preparation(ja));
  CHECK(fs::exists(parts / "checkpoint.h5"));
  CHECK(fs::exists(parts / "checkpoint.prev.h5"));
  check_no_temporaries(parts);
}

TEST_CASE("restart: SIGTERM and SIGUSR1 write a checkpoint and exit 75, and the restart drops what came after it",
          "[restart]") {
  const fs::path dir = fresh_dir("restart_signal");
  const fs::path whole = dir / "whole";
  REQUIRE(tribosim(dir, cell_run("4e-5 s", "-o", whole)).code == 0);
  for (const int sig : {SIGTERM, SIGUSR1}) {
    INFO("signal " << sig);
    const fs::path out = dir / ("stopped_" + std::to_string(sig));
    const Spawned p = spawn_tribosim(dir, cell_run("4e-5 s", "-o", out));
    // Stopped somewhere in the shear (after a few rows), not at a checkpoint or output step in general.
    REQUIRE(wait_until(p, [&] { return lines_of(read_text(out / "series.csv")).size() >= 30; }));
    kill(p.pid, sig);
    CHECK(exit_code(p) == 75);
    CHECK(contains(p.err(), "checkpoint written: continue with tribosim run " + cell_small + " --restart " + out.string()));
    CHECK(json_raw(run_json(out), "status") == "\"interrupted\"");
    REQUIRE(fs::exists(out / "checkpoint.h5"));
    const Result r = tribosim(dir, cell_run("4e-5 s", "--restart", out));
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(read_text(out / "series.csv") == read_text(whole / "series.csv"));
    CHECK(same_snapshot(whole, out, 4));
  }
}

TEST_CASE("restart: a run killed (SIGKILL) after a checkpoint continues from it, later rows and snapshots dropped",
          "[restart]") {
  const fs::path dir = fresh_dir("restart_killed");
  const fs::path whole = dir / "whole", out = dir / "killed";
  REQUIRE(tribosim(dir, cell_run("4e-5 s", "-o", whole)).code == 0);
  const Spawned p = spawn_tribosim(dir, cell_run("4e-5 s", "-o", out));
  // Past the checkpoint of step 2000 and the snapshot of step 2000 (rows every 10 steps).
  REQUIRE(wait_until(p, [&] { return lines_of(read_text(out / "series.csv")).size() >= 260; }));
  kill(p.pid, SIGKILL);
  CHECK(exit_code(p) == -1);
  CHECK(lines_of(read_text(out / "series.csv")).size() > 202);  // rows after the checkpoint, to be dropped

  // A restart killed as soon as it has announced itself (run.json with its pid, before its first checkpoint
  // at step 3000): run.json still says where the run stands, at the checkpoint's step 2000 with its segment,
  // not at zero (what `scripts/campaign status` reports and projects from).
  const Spawned again = spawn_tribosim(dir, cell_run("4e-5 s", "--restart", out));
  const std::string pid = std::to_string(again.pid);
  REQUIRE(wait_until(again, [&] { return json_raw(run_json(out), "pid") == pid; }));
  kill(again.pid, SIGKILL);
  CHECK(exit_code(again) == -1);
  const std::string announced = run_json(out);
  CHECK(json_raw(announced, "status") == "\"running\"");
  CHECK(json_int(announced, "steps_done") == 2000);
  CHECK(json_number(announced, "simulated_time_s") == Approx(2e-5).epsilon(1e-9));
  CHECK(json_number(announced, "wall_time_s") > 0.0);
  CHECK(json_number(announced, "mean_sweeps") > 1.0);
  CHECK(contains(announced, "\"first_step\": 0, \"last_step\": 2000"));

  const Result r = tribosim(dir, cell_run("4e-5 s", "--restart", out));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(read_text(out / "series.csv") == read_text(whole / "series.csv"));
  for (std::int64_t k = 0; k < json_int(run_json(whole), "snapshots"); ++k) CHECK(same_snapshot(whole, out, k));
  CHECK(json_int(run_json(out), "snapshots") == json_int(run_json(whole), "snapshots"));
}

TEST_CASE("restart: a checkpoint of another deck or another format is refused, nothing written", "[restart]") {
  const fs::path dir = fresh_dir("restart_refused");
  const fs::path out = dir / "out";
  REQUIRE(tribosim(dir, cell_run("2e-6 s", "-o", out)).code == 0);
  const std::string before = read_text(out / "series.csv");

  std::vector<std::string> other = cell_run("4e-6 s", "--restart", out);
  other.insert(other.end(), {"--set", "laws.sample.mu=0.3"});
  const Result r = tribosim(dir, other);
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "tribosim: cannot restart: " + (out / "checkpoint.h5").string() +
                            " is the checkpoint of another deck (it has laws.sample.mu = 0, this deck laws.sample.mu = 0.3)"));
  CHECK(contains(r.err, "; nothing was run\n"));
  CHECK(read_text(out / "series.csv") == before);
  // A changed pressure is named, not only the walls' eta derived from it.
  std::vector<std::string> pressed = cell_run("4e-6 s", "--restart", out);
  pressed.insert(pressed.end(), {"--set", "walls.upper.y.pressure=5 MPa"});
  const Result p = tribosim(dir, pressed);
  CHECK(p.code == 2);
  CHECK(contains(p.err, "this deck "));
  CHECK(contains(p.err.substr(p.err.find("this deck ")), "walls.upper.y.pressure = "));

  // A checkpoint of another format version: refused with both versions named.
  for (const char* name : {"checkpoint.h5", "checkpoint.prev.h5"}) fs::remove(out / name);
  {
    h5::File f = h5::File::create(out / "checkpoint.h5");
    f.set_attr("format", std::string_view("tribosim checkpoint"));
    f.set_attr("format_version", std::int64_t{99});
    f.set_attr("version", std::string_view("9.9.9"));
    f.close();
  }
  const Result v = tribosim(dir, cell_run("4e-6 s", "--restart", out));
  CHECK(v.code == 2);
  CHECK(contains(v.err, "is a checkpoint of format version 99 (tribosim 9.9.9); this tribosim reads version " + std::to_string(tribo::io::checkpoint_format_version)));
  CHECK(read_text(out / "series.csv") == before);

  // No checkpoint at all: a restart to the completed run's end does nothing and says so; one that extends
  // it starts from the beginning, and says so.
  fs::remove(out / "checkpoint.h5");
  const Result done = tribosim(dir, cell_run("2e-6 s", "--restart", out));
  CHECK(done.code == 0);
  CHECK(contains(done.err, "tribosim: " + out.string() + " is a completed run (step 200, t = "));
  CHECK(contains(done.err, "nothing to do (extend it with --set time.duration=...)"));
  CHECK(read_text(out / "series.csv") == before);
  const Result fresh = tribosim(dir, cell_run("3e-6 s", "--restart", out));
  CHECK(fresh.code == 0);
  CHECK(contains(fresh.err, "warning: no checkpoint in " + out.string() +
                                ": the run starts from the beginning (its earlier run kept no checkpoint)"));
  CHECK(read_text(out / "series.csv").substr(0, before.size()) == before);
}

TEST_CASE("restart: a checkpoint continues only its own run: a later run retires it, another run's is refused",
          "[restart]") {
  const fs::path dir = fresh_dir("restart_identity");
  const fs::path out = dir / "out";
  auto plain_run = [&](const std::string& duration, const std::string& flag, const fs::path& o) {
    return std::vector<std::string>{"run", cell_small, flag, o.string(), "-q", "--set", "time.duration=" + duration};
  };
  // 1. A run with checkpoints, then a fresh run into the same folder without them: the fresh run retires the
  // earlier run's checkpoints, so a later --restart cannot cut its series back to the earlier run's.
  REQUIRE(tribosim(dir, cell_run("10 us", "-o", out)).code == 0);
  REQUIRE(fs::exists(out / "checkpoint.h5"));
  REQUIRE(tribosim(dir, plain_run("20 us", "-o", out)).code == 2);  // one run per folder
  REQUIRE(tribosim(dir, concat(plain_run("20 us", "-o", out), {"--overwrite"})).code == 0);
  CHECK_FALSE(fs::exists(out / "checkpoint.h5"));
  CHECK_FALSE(fs::exists(out / "checkpoint.prev.h5"));
  const std::string completed = read_text(out / "series.csv");
  REQUIRE(read_csv(out / "series.csv").rows.size() == 201);
  const Result again = tribosim(dir, plain_run("30 us", "--restart", out));
  INFO(again.err);
  REQUIRE(again.code == 0);
  CHECK(contains(again.err, "no checkpoint in " + out.string() + ": the run starts from the beginning"));
  const std::string longer = read_text(out / "series.csv");
  CHECK(read_csv(out / "series.csv").rows.size() == 301);
  CHECK(longer.substr(0, completed.size()) == completed);  // the completed run's rows, recomputed, the same

  // 2. Another run's checkpoint copied into a finished folder: refused by the run ids, nothing changed.
  const fs::path other = dir / "other";
  REQUIRE(tribosim(dir, cell_run("10 us", "-o", other)).code == 0);
  const fs::path mine = dir / "mine";
  REQUIRE(tribosim(dir, cell_run("20 us", "-o", mine)).code == 0);
  const std::string series = read_text(mine / "series.csv"), json = read_text(mine / "run.json");
  fs::copy_file(other / "checkpoint.h5", mine / "checkpoint.h5", fs::copy_options::overwrite_existing);
  fs::remove(mine / "checkpoint.prev.h5");
  const Result copied = tribosim(dir, cell_run("30 us", "--restart", mine));
  CHECK(copied.code == 2);
  CHECK(contains(copied.err, "tribosim: cannot restart: " + (mine / "checkpoint.h5").string() + " belongs to run "));
  CHECK(contains(copied.err, "/run.json is run "));
  CHECK(read_text(mine / "series.csv") == series);
  CHECK(read_text(mine / "run.json") == json);

  // 3. The series prefix a checkpoint covers is checked byte for byte: one digit changed in it is refused
  // (the checkpoint is the folder's own run's), nothing changed.
  const fs::path edited = dir / "edited";
  REQUIRE(tribosim(dir, cell_run("10 us", "-o", edited)).code == 0);
  std::string text = read_text(edited / "series.csv");
  const std::size_t row2 = text.find('\n', text.find('\n') + 1) + 1;  // the second data row
  text[row2] = text[row2] == '1' ? '2' : '1';
  std::ofstream(edited / "series.csv", std::ios::binary) << text;
  const Result bad = tribosim(dir, cell_run("20 us", "--restart", edited));
  CHECK(bad.code == 2);
  CHECK(contains(bad.err, "are not the rows the checkpoint covers (another run wrote them)"));
  CHECK(read_text(edited / "series.csv") == text);

  // 4. A checkpoint of a run without a series, in a folder whose series.csv another run wrote: refused.
  const fs::path noseries = dir / "noseries";
  std::string deck = read_text(cell_small);
  const std::size_t at = deck.find("  series:\n");
  REQUIRE(at != std::string::npos);
  deck.erase(at, deck.find("  snapshots:", at) - at);  // the same deck without its time series
  const fs::path deck_file = dir / "noseries.yaml";
  std::ofstream(deck_file) << deck;
  std::vector<std::string> quiet = cell_run("10 us", "-o", noseries);
  quiet[1] = deck_file.string();
  REQUIRE(tribosim(dir, quiet).code == 0);
  REQUIRE_FALSE(fs::exists(noseries / "series.csv"));
  fs::copy_file(edited / "series.csv", noseries / "series.csv");
  const Result cover = tribosim(dir, cell_run("20 us", "--restart", noseries));
  CHECK(cover.code == 2);
  CHECK(contains(cover.err, "covers no series (its run wrote none), but "));
  CHECK(read_text(noseries / "series.csv") == text);

  // 5. Without that file, the restart turns the series on from its next row: no row of a step it did not
  // solve (mu 0, no sweeps), the first at 10.1 us.
  fs::remove(noseries / "series.csv");
  const Result on = tribosim(dir, cell_run("11 us", "--restart", noseries));
  INFO(on.err);
  REQUIRE(on.code == 0);
  const Csv rows = read_csv(noseries / "series.csv");
  REQUIRE(rows.rows.size() == 10);
  CHECK(rows.rows[0][column(rows, "t")] == Approx(10.1e-6).epsilon(1e-9));
  CHECK(rows.rows[0][column(rows, "nlgs_sweeps")] >= 1);
  CHECK(rows.rows[0][column(rows, "mu")] != 0.0);
}

TEST_CASE("restart: run.json says running from the start: a killed rerun of a finished folder is not finished",
          "[restart]") {
  const fs::path dir = fresh_dir("restart_running");
  const fs::path out = dir / "out";
  const std::vector<std::string> first = {"run", cell_small, "-o", out.string(), "-q", "--set", "time.duration=2 us"};
  REQUIRE(tribosim(dir, first).code == 0);
  REQUIRE(json_raw(run_json(out), "status") == "\"completed\"");
  // A rerun without a checkpoint starts from t = 0; killed after some rows, its run.json must not say completed.
  const Spawned p = spawn_tribosim(dir, {"run", cell_small, "--restart", out.string(), "-q", "--set", "time.duration=1 ms"});
  // (the rerun removes the finished run's outputs first: the series is missing for a moment)
  REQUIRE(wait_until(p, [&] { return lines_of(read_text(out / "series.csv")).size() >= 41; }));
  kill(p.pid, SIGKILL);
  CHECK(exit_code(p) == -1);
  const std::string json = run_json(out);
  CHECK(json_raw(json, "status") == "\"running\"");
  CHECK(json_int(json, "pid") == p.pid);
  CHECK(json_raw(json, "run_id").size() == 18);  // 16 hex digits, quoted
  // The campaign scripts see a killed run, and campaign-point reruns it.
  const std::string status = "/usr/bin/python3 -c " +
                             quoted("import sys; sys.path.insert(0, sys.argv[1]); from tribosim import manage; "
                                    "print(manage.state(sys.argv[2]))") +
                             " " + quoted(source_dir + "/scripts") + " " + quoted(out.string());
  FILE* pipe = popen(status.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char line[64] = {};
  CHECK(std::fgets(line, sizeof line, pipe) != nullptr);
  pclose(pipe);
  CHECK(std::string(line) == "killed\n");
}

TEST_CASE("restart: a damaged checkpoint is found by its seal: the one before is used, else refused, never a "
          "different series", "[restart][faults]") {
  const fs::path dir = fresh_dir("restart_byteflip");
  // The reference: cell-small to 3 us in one go. The damaged runs: to 2 us with checkpoints at 1 and 2 us,
  // one byte of checkpoint.h5 flipped, continued to 3 us.
  const fs::path whole = dir / "whole", base = dir / "base";
  auto run = [&](const std::string& duration, const std::string& flag, const fs::path& out) {
    return std::vector<std::string>{"run", cell_small, flag, out.string(), "-q", "--set", "time.duration=" + duration,
                                    "--set", "output.checkpoint.interval=1 us", "--set", "output.snapshots.interval=1 us"};
  };
  REQUIRE(tribosim(dir, run("3 us", "-o", whole)).code == 0);
  REQUIRE(tribosim(dir, run("2 us", "-o", base)).code == 0);
  const std::string reference = read_text(whole / "series.csv");
  const std::uintmax_t size = fs::file_size(base / "checkpoint.h5");
  REQUIRE(size > 4096);
  // 40 offsets: the seal itself, HDF5's superblock, and a seeded spread over the rest of the file.
  std::vector<std::uintmax_t> offsets = {0, 10, 40, 47, 512, 520, 600};
  std::uint64_t seed = 12345;
  while (offsets.size() < 40) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    offsets.push_back(512 + (seed >> 20) % (size - 512));
  }
  int fell_back = 0;
  for (const std::uintmax_t at : offsets) {
    INFO("byte " << at << " of " << size);
    const fs::path out = dir / "flip";
    fs::remove_all(out);
    fs::copy(base, out, fs::copy_options::recursive);
    fs::remove(out / "tribosim.lock");
    {
      std::fstream f(out / "checkpoint.h5", std::ios::binary | std::ios::in | std::ios::out);
      f.seekg(static_cast<std::streamoff>(at));
      char c = 0;
      f.get(c);
      f.seekp(static_cast<std::streamoff>(at));
      f.put(static_cast<char>(c ^ 0x10));
    }
    const std::string series_before = read_text(out / "series.csv");
    const Result r = tribosim(dir, run("3 us", "--restart", out));
    INFO(r.err);
    if (r.code == 0) {
      CHECK(read_text(out / "series.csv") == reference);  // restored exactly, from it or from the one before
      fell_back += contains(r.err, "continuing from " + (out / "checkpoint.prev.h5").string()) ? 1 : 0;
    } else {
      CHECK(r.code == 2);
      CHECK(read_text(out / "series.csv") == series_before);
    }
  }
  CHECK(fell_back >= 30);  // nearly every flip is caught by the seal, and the checkpoint before it is used
}

TEST_CASE("restart: the packing file's disks are part of the deck: an edited file is another deck", "[restart]") {
  const fs::path dir = fresh_dir("restart_packing_file");
  const fs::path prep = dir / "prep", out = dir / "out";
  REQUIRE(tribosim(dir, {"prepare", cell_small, "-o", prep.string(), "-q"}).code == 0);
  const fs::path file = prep / "prepared.h5";
  auto run = [&](const std::string& duration, const std::string& flag) {
    return std::vector<std::string>{"run", cell_small, flag, out.string(), "-q", "--set", "time.duration=" + duration,
                                    "--set", "packing.kind=file", "--set", "packing.file=" + file.string(),
                                    "--set", "output.checkpoint.interval=1 us"};
  };
  REQUIRE(tribosim(dir, run("2 us", "-o")).code == 0);
  // The same file spelt another way (relative, from the working directory) is the same deck.
  std::vector<std::string> spelt_rel = run("2.5 us", "--restart");
  for (std::string& a : spelt_rel) {
    if (a == "packing.file=" + file.string()) a = "packing.file=prep/prepared.h5";
  }
  const Result same = tribosim(dir, spelt_rel, dir);
  INFO(same.err);
  CHECK(same.code == 0);
  CHECK(read_csv(out / "series.csv").rows.size() == 26);  // t = 0 to 2.5 us, a row every 0.1 us
  // Two radii moved by +-2e-8 m (their sum kept), the file rewritten under its name.
  tribo::io::PackingGeometry geometry;
  tribo::core::DiskSet disks = tribo::io::read_disk_file(file, &geometry);
  disks.r[3] += 2e-8;
  disks.r[4] -= 2e-8;
  tribo::io::write_disk_file(file, disks, &geometry);
  const std::string before = read_text(out / "series.csv");
  const Result r = tribosim(dir, run("3 us", "--restart"));
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "is the checkpoint of another deck (it has packing.file disks = "));
  CHECK(read_text(out / "series.csv") == before);

  // The same folder spelt two ways (-o out/ --restart out) is one folder (the restart then runs or, here,
  // is refused for the edited file, not for the spelling).
  std::vector<std::string> spelt = run("3 us", "--restart");
  spelt.insert(spelt.end(), {"-o", out.string() + "/"});
  const Result s = tribosim(dir, spelt);
  CHECK_FALSE(contains(s.err, "names another"));
  CHECK(contains(s.err, "is the checkpoint of another deck"));
  // A relative path in a --set is the working directory's (here dir: prep/prepared.h5), not the deck's folder's.
  const Result rel = tribosim(dir, {"check", cell_small, "--set", "packing.kind=file", "--set", "packing.file=prep/prepared.h5"},
                              dir);
  INFO(rel.err);
  CHECK(rel.code == 0);
  // `prepare` on a deck that starts from a prepared file says so.
  const Result p = tribosim(dir, {"prepare", cell_small, "-o", (dir / "again").string(), "-q", "--set",
                                  "packing.kind=file", "--set", "packing.file=" + file.string()});
  CHECK(p.code == 2);
  CHECK(contains(p.err, " starts from a prepared sample (its packing file): nothing to prepare; nothing was run"));
}

namespace {
// Rewrites one value of checkpoint `path`'s int32 dataset `name` and seals the file again as tribosim does
// (io/checkpoint.cpp: the FNV-1a of every byte after the 512-byte user block, behind the tag): a checkpoint
// whose seal holds but whose contents do not fit the scene.
template <class T>
void craft(const fs::path& path, const char* name, T value) {
  const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT32;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  REQUIRE(d >= 0);
  const hid_t space = H5Dget_space(d);
  std::vector<T> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  REQUIRE(!v.empty());
  REQUIRE(H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
  v[0] = value;
  REQUIRE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  const std::string bytes = read_text(path);
  char seal[64];
  std::snprintf(seal, sizeof seal, "tribosim checkpoint seal fnv1a64 %016llx\n",
                static_cast<unsigned long long>(tribo::io::fnv1a(tribo::io::fnv_offset, bytes.data() + 512, bytes.size() - 512)));
  std::fstream out(path, std::ios::binary | std::ios::in | std::ios::out);
  out.write(seal, static_cast<std::streamsize>(std::strlen(seal)));
}
}  // namespace

TEST_CASE("restart: a sealed checkpoint whose contents do not fit the scene is skipped for the one before",
          "[restart][faults]") {
  const fs::path dir = fresh_dir("restart_crafted");
  const fs::path whole = dir / "whole", out = dir / "out";
  auto run = [&](const std::string& duration, const std::string& flag, const fs::path& o) {
    return std::vector<std::string>{"run", cell_small, flag, o.string(), "-q", "--set", "time.duration=" + duration,
                                    "--set", "output.checkpoint.interval=1 us"};
  };
  REQUIRE(tribosim(dir, run("3 us", "-o", whole)).code == 0);
  REQUIRE(tribosim(dir, run("2 us", "-o", out)).code == 0);
  const fs::path backup = dir / "prev.h5";
  fs::copy_file(out / "checkpoint.prev.h5", backup);
  // A candidate pair naming a disk the scene does not have (a segfault before the range checks).
  craft<std::int32_t>(out / "checkpoint.h5", "contacts/cand_a", 1000000);
  const Result r = tribosim(dir, run("3 us", "--restart", out));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.err, "contacts/cand_a, cand_b[0] is not a pair of this scene's disks"));
  CHECK(contains(r.err, "continuing from " + (out / "checkpoint.prev.h5").string() + ", the checkpoint before it"));
  CHECK(read_text(out / "series.csv") == read_text(whole / "series.csv"));
  // Both crafted: refused, both reasons given, nothing changed.
  REQUIRE(tribosim(dir, concat(run("2 us", "-o", out), {"--overwrite"})).code == 0);
  craft<std::int32_t>(out / "checkpoint.h5", "contacts/cand_a", 1000000);
  craft<std::int32_t>(out / "checkpoint.prev.h5", "contacts/cand_b", -5);
  const std::string before = read_text(out / "series.csv");
  const Result both = tribosim(dir, run("3 us", "--restart", out));
  CHECK(both.code == 2);
  CHECK(contains(both.err, "cand_b[0] is not a pair of this scene's disks: not a checkpoint of this run; and "));
  CHECK(contains(both.err, "; nothing was run\n"));
  CHECK(read_text(out / "series.csv") == before);

  // A prepared sample with a NaN radius inside the newest checkpoint: a refused restore (not an output
  // failure), the one before used.
  REQUIRE(tribosim(dir, concat(run("2 us", "-o", out), {"--overwrite"})).code == 0);
  craft<double>(out / "checkpoint.h5", "prepared/r", std::nan(""));
  const Result nan = tribosim(dir, run("3 us", "--restart", out));
  INFO(nan.err);
  CHECK(nan.code == 0);
  CHECK(contains(nan.err, "its prepared sample is refused"));
  CHECK(read_text(out / "series.csv") == read_text(whole / "series.csv"));

  // A FIFO where checkpoint.h5 should be is not opened (it would block the restart): the one before is used.
  REQUIRE(tribosim(dir, concat(run("2 us", "-o", out), {"--overwrite"})).code == 0);
  fs::remove(out / "checkpoint.h5");
  REQUIRE(mkfifo((out / "checkpoint.h5").c_str(), 0600) == 0);
  const Spawned fifo = spawn_tribosim(dir, run("3 us", "--restart", out));
  CHECK(exit_code(fifo) == 0);
  CHECK(contains(fifo.err(), "checkpoint.h5 is not a regular file; continuing from "));
  CHECK(read_text(out / "series.csv") == read_text(whole / "series.csv"));
}
