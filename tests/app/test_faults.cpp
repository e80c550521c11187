// Faults and hostile input, end to end (the issue on hostile input): each test reproduces one way a user,
// a file system or a signal can hurt a run, and checks that nothing crashes, nothing half-done is left, and
// one clear message says what happened (exit 2 for bad input, 74 for an output that cannot be written,
// 130 for a signal before the run starts, 75 for a signal during it, 3 for a numerical failure).
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/file.h>

#include <cstdio>
#include <map>

#include "support/cli.hpp"

using namespace cli_test;
namespace fs = std::filesystem;

namespace {

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// A deck error printed by tribosim: "file:line:col: ..." (located) followed by the count line.
bool located(const std::string& err, const std::string& file) {
  for (const auto& line : lines_of(err)) {
    if (line.rfind(file + ":", 0) == 0 && line.size() > file.size() + 1 && std::isdigit(line[file.size() + 1])) {
      return true;
    }
  }
  return false;
}

// The quickstart deck with its preparation off, a short run, no snapshots: a fast run for the output faults.
const std::vector<std::string> short_run = {"-q", "--set", "preparation.enabled=false", "--set", "time.duration=2e-5 s"};

}  // namespace

TEST_CASE("faults: what cannot be a deck is refused at once, located, exit 2", "[faults]") {
  const fs::path dir = fresh_dir("faults_not_a_deck");
  // 10^5 nested flow maps; a map "billion laughs" of 873 bytes (9 levels of 9 aliases: 387 million nodes
  // once expanded); a NUL byte; invalid UTF-8 in the title; a deck of 5 MB.
  std::string deep = "a: ";
  for (int k = 0; k < 100000; ++k) deep += "{a: ";
  deep += "1";
  for (int k = 0; k < 100000; ++k) deep += "}";
  write_text(dir / "deep.yaml", deep + "\n");
  std::string laughs = "title: x\nlaws:\n  sample: &a0 {kind: coulomb}\n";
  for (int k = 1; k <= 9; ++k) {
    laughs += "  l" + std::to_string(k) + ": &a" + std::to_string(k) + " {";
    for (int j = 0; j < 9; ++j) laughs += (j > 0 ? ", k" : "k") + std::to_string(j) + ": *a" + std::to_string(k - 1);
    laughs += "}\n";
  }
  CHECK(laughs.size() == 873);
  write_text(dir / "laughs.yaml", laughs);
  write_text(dir / "nul.yaml", std::string("title: a\0b\n", 11));
  write_text(dir / "utf8.yaml", "title: caf\xc3\xa9 \xff\n");
  write_text(dir / "huge.yaml", "title: " + std::string(5u << 20, 'x') + "\n");
  REQUIRE(mkfifo((dir / "fifo.yaml").c_str(), 0644) == 0);
  fs::create_directories(dir / "adir.yaml");

  struct Case {
    std::string deck, message;
    bool is_located;
  };
  const std::vector<Case> cases = {
      {"deep.yaml", "deep.yaml:1:", true},
      {"deep.yaml", "nesting deeper than 32 levels", true},
      {"laughs.yaml", "more than 200000 YAML nodes (aliases expanded): too large for a deck", true},
      {"nul.yaml", "nul.yaml:1:9: a NUL byte: the deck must be a YAML text file", true},
      {"utf8.yaml", "utf8.yaml:1:14: not valid UTF-8 (a YAML deck is UTF-8 text)", true},
      {"huge.yaml", "huge.yaml: the deck is 5242888 bytes, more than a deck can be (4194304 bytes)", false},
      {"fifo.yaml", "fifo.yaml: is not a regular file (a FIFO, socket or device): not a deck", false},
      {"adir.yaml", "adir.yaml: is a directory, not a deck file", false},
      {"/dev/zero", "/dev/zero: is not a regular file", false},
      {"/dev/urandom", "/dev/urandom: is not a regular file", false},
  };
  for (const Case& c : cases) {
    INFO(c.deck);
    // (refused before any work: no walk of the expanded aliases, no read of /dev/zero; how fast is the
    // benchmarks' business, not a test's: a loaded CI machine is slow)
    const Result r = tribosim(dir, {"check", c.deck});
    INFO(r.err);
    CHECK(r.code == 2);
    CHECK(contains(r.err, c.message));
    CHECK(contains(r.err, "; nothing was run\n"));
    if (c.is_located) CHECK(located(r.err, c.deck));
  }
  // The same for run: nothing written.
  const Result r = tribosim(dir, {"run", "laughs.yaml", "-o", "out"});
  CHECK(r.code == 2);
  CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("faults: a deck of 160,000 unknown keys is refused, 50 errors printed", "[faults]") {
  // (it took 120 s with a quadratic duplicate-key search, 3 s since; the time is not asserted: a loaded CI
  // machine is slow, and speed belongs to benchmarks)
  const fs::path dir = fresh_dir("faults_keys");
  std::string deck = "time: {h: 1e-8 s, steps: 1}\npacking: {kind: lattice, nx: 2, ny: 2, radius: 1 mm}\n";
  for (int k = 0; k < 160000; ++k) {
    deck += 'k';
    deck += std::to_string(k);
    deck += ": 1\n";
  }
  write_text(dir / "keys.yaml", deck);
  const Result r = tribosim(dir, {"check", "keys.yaml"});
  CHECK(r.code == 2);
  CHECK(contains(r.err, "keys.yaml:3:1: k0: unknown key 'k0'"));
  CHECK(contains(r.err, "tribosim: ... and 159950 more errors\n"));
  CHECK(lines_of(r.err).size() == 52);
}

TEST_CASE("faults: sizes are bounded before anything is allocated, with the estimate in the message", "[faults]") {
  const fs::path dir = fresh_dir("faults_sizes");
  const std::string lattice = source_dir + "/tests/io/lattice_good.yaml";
  const Result big = tribosim(dir, {"check", lattice, "--set", "packing.nx=20000", "--set", "packing.ny=20000"});
  INFO(big.err);
  CHECK(big.code == 2);
  CHECK(contains(big.err, "--set:1:12: packing.nx: the scene would have 400000000 disks and need about "));
  CHECK(contains(big.err, "GiB, more than limits.memory = "));
  CHECK(contains(big.err, "(half of this machine's memory)"));

  const Result random = tribosim(dir, {"check", quickstart, "--set", "packing.count=30000000", "--set",
                                       "packing.width=1 m", "--set", "packing.height=1 m"});
  CHECK(random.code == 2);
  CHECK(contains(random.err, "packing.count: the scene would have 30052632 disks"));

  // The limit is a deck key; check prints the estimate it is held against.
  const Result small = tribosim(dir, {"check", quickstart, "--set", "limits.memory=0.001"});
  CHECK(small.code == 2);
  CHECK(contains(small.err, "more than limits.memory = 0.001 GiB; make the scene smaller or raise limits.memory"));
  const Result ok = tribosim(dir, {"check", quickstart});
  CHECK(ok.code == 0);
  CHECK(contains(ok.out, "estimated memory: "));
  CHECK(contains(ok.out, "limits.memory"));
}

TEST_CASE("faults: values that would overflow or underflow the model are refused, naming the key", "[faults]") {
  const fs::path dir = fresh_dir("faults_values");
  const std::string lattice = source_dir + "/tests/io/lattice_good.yaml";
  struct Case {
    std::string deck, set, message;
  };
  const std::vector<Case> cases = {
      {lattice, "packing.radius=1e300 m", "packing.radius: '1e300 m' is 1e+300 m: outside what tribosim computes with"},
      {quickstart, "thermal.T0=1e308 K", "thermal.T0: '1e308 K' is 1e+308 K: outside what tribosim computes with"},
      {quickstart, "thermal.T0=-300 K", "thermal.T0: T0 must be in (0, 100000 K], got -300 K"},
      {lattice, "time.h=1e-320 s", "time.h: '1e-320 s' is "},
      {lattice, "material.rho=1e-320 kg/m^3", "material.rho: '1e-320 kg/m^3' is"},
      {lattice, "depth=1e-320 m", "depth: '1e-320 m' is"},
  };
  for (const Case& c : cases) {
    INFO(c.set);
    const Result r = tribosim(dir, {"check", c.deck, "--set", c.set});
    INFO(r.err);
    CHECK(r.code == 2);
    CHECK(contains(r.err, "--set:1:"));
    CHECK(contains(r.err, c.message));
  }
  // A tiny time step with time.steps: check and run count the same outputs (an interval of 1e43 steps
  // does not overflow): the first and the last row.
  const Result check = tribosim(dir, {"check", lattice, "--set", "time.h=1e-50 s"});
  CHECK(check.code == 0);
  CHECK(contains(check.out, "series: every 0.001 s, 2 rows"));
  const Result run = tribosim(dir, {"run", lattice, "-o", "tiny_h", "-q", "--set", "time.h=1e-50 s"});
  CHECK(run.code == 0);
  CHECK(read_csv(dir / "tiny_h" / "series.csv").rows.size() == 2);
}

TEST_CASE("faults: packing files with impossible disks are refused, naming the disk", "[faults]") {
  const fs::path dir = fresh_dir("faults_packing_file");
  const std::string deck = R"(packing: {kind: file, file: disks.csv, width: 0.3 mm, height: 0.3 mm}
walls:
  lower: {x: {velocity: 1 m/s}}
  upper: {y: {pressure: 1 MPa}}
time: {h: 1e-8 s, steps: 10}
)";
  write_text(dir / "deck.yaml", deck);
  struct Case {
    std::string rows, message;
  };
  const std::vector<Case> cases = {
      {"0.10,0.10,0.02\n0.10,0.10,0.02\n", "disk 0 and disk 1 coincide"},
      {"0.10,0.10,0.02\n0.12,0.10,0.02\n", "disk 0 and disk 1 overlap by 100 % of the smaller radius"},
      {"0.10,0.10,0.02\n0.35,0.10,0.02\n", "disk 1 at (0.00035 m, 0.0001 m) is outside the cell"},
      {"0.10,0.10,0.02\n0.15,0.15,0.20\n", "disk 1 (r = 0.0002 m) is larger than the cell"},
      {"0.10,0.10,0.02\n0.20,0.10,1e-320\n", "'1e-320' is too small to compute with"},
  };
  for (const Case& c : cases) {
    INFO(c.rows);
    write_text(dir / "disks.csv", "x[mm],y[mm],r[mm]\n" + c.rows);
    for (const bool run : {false, true}) {
      const Result r = tribosim(dir, run ? std::vector<std::string>{"run", "deck.yaml", "-o", "out"}
                                         : std::vector<std::string>{"check", "deck.yaml"});
      INFO(r.err);
      CHECK(r.code == 2);
      CHECK(contains(r.err, "deck.yaml:1:"));
      CHECK(contains(r.err, "packing.file: "));
      CHECK(contains(r.err, c.message));
      CHECK_FALSE(fs::exists(dir / "out"));
    }
  }
  // A periodic width below two detection cells: refused by check and run alike, with or without CZM.
  write_text(dir / "disks.csv", "x[mm],y[mm],r[mm]\n0.02,0.05,0.02\n");
  for (const std::string law : {"coulomb", "czm"}) {
    const std::vector<std::string> sets = {"--set", "packing.width=0.1 mm", "--set", "laws.sample.kind=" + law,
                                           "--set", "laws.sample.C_n=1e5 MPa/mm", "--set", "laws.sample.C_t=1e5 MPa/mm",
                                           "--set", "laws.sample.w=0.1 mJ/mm^2"};
    for (const bool run : {false, true}) {
      const Result r = tribosim(dir, concat(run ? std::vector<std::string>{"run", "deck.yaml", "-o", "out"}
                                                : std::vector<std::string>{"check", "deck.yaml"},
                                            sets));
      INFO(r.err);
      CHECK(r.code == 2);
      CHECK(contains(r.err, "packing.width: the periodic width 0.0001 m is less than twice the detection cell"));
      CHECK_FALSE(fs::exists(dir / "out"));
    }
  }
}

TEST_CASE("faults: an output directory removed during a run stops it (exit 74), never recreated", "[faults]") {
  const fs::path dir = fresh_dir("faults_removed");
  const fs::path out = dir / "out";
  const Spawned p = spawn_tribosim(dir, {"run", quickstart, "-o", out.string(), "-q", "--set", "preparation.enabled=false",
                                         "--set", "time.duration=5e-3 s"});
  REQUIRE(wait_until(p, [&] { return lines_of(read_text(out / "series.csv")).size() >= 4; }));
  fs::remove_all(out);
  const int code = exit_code(p);
  INFO(p.err());
  CHECK(code == 74);
  CHECK(contains(p.err(), "tribosim: output failure: output directory " + out.string() +
                              " was removed or replaced during the run; the run stopped at step "));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("faults: a closed stderr (| head) does not kill the run: it ends whole, run.json, lock released",
          "[faults]") {
  // `head -c 1` reads a byte of the first line ("results in ...", printed at the start) and exits: every later
  // message goes to a pipe nobody reads (by default that is SIGPIPE, killing the run at its next message).
  const fs::path dir = fresh_dir("faults_sigpipe");
  const std::string command = "cd " + quoted(dir.string()) + " && " + quoted(exe) + " run " + quoted(quickstart) +
                              " -q --set preparation.enabled=false --set 'time.duration=20 us' 2>&1 >/dev/null"
                              " | head -c 1 >/dev/null; exit ${PIPESTATUS[0]}";
  const int status = std::system(("bash -c " + quoted(command)).c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  const std::vector<std::string> runs = names_in(dir / "results");
  REQUIRE(runs.size() == 1);
  const fs::path out = dir / "results" / runs[0];
  CHECK(json_raw(run_json(out), "status") == "\"completed\"");
  CHECK(read_csv(out / "series.csv").rows.size() == 201);  // t = 0 to 20 us, a row every 0.1 us
  CHECK_FALSE(fs::exists(out / "tribosim.lock"));
}

TEST_CASE("faults: an output directory belongs to one run, and a killed run does not block the next", "[faults]") {
  const fs::path dir = fresh_dir("faults_lock");
  const fs::path out = dir / "out";
  const Spawned first = spawn_tribosim(dir, {"run", quickstart, "-o", out.string(), "-q", "--set",
                                             "preparation.enabled=false", "--set", "time.duration=5e-3 s"});
  REQUIRE(wait_until(first, [&] { return lines_of(read_text(out / "series.csv")).size() >= 2; }));
  const fs::path second_dir = dir / "second";
  fs::create_directories(second_dir);
  const Result second = tribosim(second_dir, concat({"run", quickstart, "-o", out.string()}, short_run));
  INFO(second.err);
  CHECK(second.code == 2);
  CHECK(contains(second.err, "tribosim: output directory " + out.string() + " is in use by another run (" +
                                 (out / "tribosim.lock").string() + ": pid " + std::to_string(first.pid) + " on "));
  CHECK(contains(second.err, "; wait for it to end or choose another -o; nothing was run\n"));
  // The first run's files are its own: every row of its series comes from one run (t increasing).
  const std::size_t rows_before = read_csv(out / "series.csv").rows.size();
  kill(first.pid, SIGKILL);  // a crash: the lock file stays, its lock goes with the process
  CHECK(exit_code(first) == -1);
  CHECK(fs::exists(out / "tribosim.lock"));
  const Csv csv = read_csv(out / "series.csv");
  CHECK(csv.rows.size() >= rows_before);
  for (std::size_t k = 1; k < csv.rows.size(); ++k) CHECK(csv.rows[k][0] > csv.rows[k - 1][0]);
  // (the killed run's outputs are another run's: --overwrite replaces them)
  const Result next = tribosim(second_dir, concat({"run", quickstart, "-o", out.string(), "--overwrite"}, short_run));
  INFO(next.err);
  CHECK(next.code == 0);
  CHECK_FALSE(fs::exists(out / "tribosim.lock"));  // removed by the run that ends
}

TEST_CASE("faults: one run per folder: another run's outputs are refused unless --overwrite, which removes them all",
          "[faults]") {
  const fs::path dir = fresh_dir("faults_one_run");
  const fs::path out = dir / "out";
  const std::vector<std::string> snapshots = {"--set", "output.snapshots.interval=5e-6 s"};
  REQUIRE(tribosim(dir, concat(concat({"run", quickstart, "-o", out.string()}, short_run), snapshots)).code == 0);
  REQUIRE(fs::exists(out / "snap_000004.h5"));  // t = 0, 5, 10, 15, 20 us
  write_text(out / "notes.txt", "mine\n");
  const std::string series = read_text(out / "series.csv"), json = read_text(out / "run.json");
  // A second run (a shorter one, with fewer snapshots) into the folder: refused, nothing changed.
  std::vector<std::string> shorter = concat(concat({"run", quickstart, "-o", out.string()}, short_run), snapshots);
  shorter.insert(shorter.end(), {"--set", "time.duration=1e-5 s"});
  const Result refused = tribosim(dir, shorter);
  CHECK(refused.code == 2);
  CHECK(contains(refused.err, "tribosim: " + out.string() + " holds another run's outputs (9 files: run.h5, run.json, "
                                  "series.csv, snap_000000.h5, ...; run.json: completed, run "));
  CHECK(contains(refused.err, "--overwrite removes them first, --restart " + out.string() +
                                  " continues that run; nothing was run\n"));
  CHECK(read_text(out / "series.csv") == series);
  CHECK(read_text(out / "run.json") == json);
  // With --overwrite: the earlier run's files go (its later snapshots too), the user's own stay.
  const Result replaced = tribosim(dir, concat(shorter, {"--overwrite"}));
  INFO(replaced.err);
  REQUIRE(replaced.code == 0);
  CHECK(fs::exists(out / "snap_000002.h5"));
  CHECK_FALSE(fs::exists(out / "snap_000003.h5"));
  CHECK_FALSE(fs::exists(out / "snap_000004.h5"));
  CHECK(read_text(out / "snapshots.xdmf").find("snap_000003") == std::string::npos);
  CHECK(read_text(out / "notes.txt") == "mine\n");
  CHECK(read_csv(out / "series.csv").rows.size() == 101);  // t = 0 to 10 us, a row every 0.1 us
  // --overwrite and --restart contradict each other.
  const Result both = tribosim(dir, concat({"run", quickstart, "--restart", out.string(), "--overwrite"}, short_run));
  CHECK(both.code == 2);
  CHECK(contains(both.err, "--overwrite would remove it: give one of them; nothing was run"));
  // A file the deck reads is not removed by --overwrite: the prepared sample of a prepare into the folder.
  const std::string cell_small = source_dir + "/decks/paper/cell-small.yaml";
  const fs::path prep = dir / "prep";
  REQUIRE(tribosim(dir, {"prepare", cell_small, "-o", prep.string(), "-q"}).code == 0);
  REQUIRE(fs::exists(prep / "prepared.h5"));
  const Result input = tribosim(dir, {"run", cell_small, "-o", prep.string(), "--overwrite", "-q", "--set",
                                      "packing.kind=file", "--set", "packing.file=" + (prep / "prepared.h5").string(),
                                      "--set", "time.duration=1 us"});
  CHECK(input.code == 2);
  CHECK(contains(input.err, "prepared.h5 is an input of this deck and an output of the run in " + prep.string()));
  CHECK(fs::exists(prep / "prepared.h5"));
}

TEST_CASE("faults: links in the output directory are replaced, never written through", "[faults]") {
  const fs::path dir = fresh_dir("faults_links");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  write_text(dir / "precious.txt", "precious\n");
  for (const char* name : {"series.csv", "run.json", "run.h5", "snap_000000.h5", "run.h5.tmp"}) {
    fs::create_symlink(dir / "precious.txt", out / name);
  }
  // Files at the outputs' names are another run's: refused, then removed (the links, not what they point
  // at) by --overwrite.
  const Result refused = tribosim(dir, concat({"run", quickstart, "-o", out.string()}, short_run));
  CHECK(refused.code == 2);
  CHECK(read_text(dir / "precious.txt") == "precious\n");
  const Result r = tribosim(dir, concat({"run", quickstart, "-o", out.string(), "--overwrite"}, short_run));
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(read_text(dir / "precious.txt") == "precious\n");
  for (const char* name : {"series.csv", "run.json", "run.h5", "snap_000000.h5"}) {
    INFO(name);
    CHECK_FALSE(fs::is_symlink(out / name));
    CHECK(fs::is_regular_file(out / name));
  }
  CHECK_FALSE(fs::exists(out / "run.h5.tmp"));
  // A dangling -o link is named as such.
  fs::create_symlink(dir / "nowhere", dir / "dangling");
  const Result d = tribosim(dir, concat({"run", quickstart, "-o", (dir / "dangling").string()}, short_run));
  CHECK(d.code == 2);
  CHECK(contains(d.err, "output directory " + (dir / "dangling").string() + " is a symbolic link to " +
                            (dir / "nowhere").string() + ", which does not exist; nothing was run\n"));
}

TEST_CASE("faults: a full disk stops the run (exit 74) with whole files and run.json saying why", "[faults]") {
  // A file-size limit (ulimit -f, in KiB) makes writes fail as on a full disk, at a size chosen here:
  // run.h5 (~70 KB) fits, series.csv fails in its 101st kB, mid-row.
  const fs::path dir = fresh_dir("faults_full");
  const std::vector<std::string> args = {"run", quickstart, "-o", "out", "-q", "--set", "preparation.enabled=false",
                                         "--set", "time.duration=2e-3 s", "--set", "output.snapshots.interval=1 s"};
  const Result r = tribosim(dir, args, {}, "ulimit -f 100; ");  // bash: KiB
  INFO(r.err);
  CHECK(r.code == 74);  // not 139: no crash in HDF5's exit handler after its failed close
  CHECK(contains(r.err, "tribosim: output failure: cannot write out/series.csv: File too large; the run stopped at step "));
  const std::string csv = read_text(dir / "out" / "series.csv");
  CHECK(csv.size() <= 100u * 1024u);
  REQUIRE_FALSE(csv.empty());
  CHECK(csv.back() == '\n');  // whole rows only
  const Csv rows = read_csv(dir / "out" / "series.csv");
  const std::string json = run_json(dir / "out");
  CHECK(json_raw(json, "status") == "\"output_failure\"");
  CHECK(contains(json_raw(json, "message"), "cannot write out/series.csv: File too large"));
  CHECK(json_int(json, "series_rows") == static_cast<std::int64_t>(rows.rows.size()));
  // The snapshot and run.h5 written before the failure are whole and readable.
  CHECK(read_snapshot(dir / "out", 0).t == 0.0);
  CHECK(run_h5_series(dir / "out", "t").size() >= 1);
  check_no_temporaries(dir / "out");

  // Failing on the first run.h5: the error, no crash, nothing half-written.
  const Result first = tribosim(dir, {"run", quickstart, "-o", "out2", "-q", "--set", "preparation.enabled=false",
                                       "--set", "time.duration=2e-4 s"},
                                 {}, "ulimit -f 40; ");
  INFO(first.err);
  CHECK(first.code == 74);
  CHECK(contains(first.err, "run.h5.tmp"));
  CHECK_FALSE(fs::exists(dir / "out2" / "run.h5"));
  check_no_temporaries(dir / "out2");
}

TEST_CASE("faults: an explicit thermal step past its bound keeps the step's solved mechanics", "[faults]") {
  const fs::path dir = fresh_dir("faults_thermal");
  const Result r = tribosim(dir, {"run", source_dir + "/decks/paper/cell-small.yaml", "-o", "out", "-q", "--set",
                                  "preparation.enabled=false", "--set", "time.duration=2e-6 s", "--set",
                                  "material.c=1e-50 J/(kg K)", "--set", "thermal.integrator=explicit"});
  INFO(r.err);
  CHECK(r.code == 3);
  CHECK(contains(r.err, "numerical failure: step 100 (t = 1e-06 s): an explicit thermal step would need more than "
                        "thermal.max_substeps"));
  CHECK(contains(r.err, "the state after its mechanics, temperatures not conducted over its thermal step, is saved"));
  const Csv csv = read_csv(dir / "out" / "series.csv");
  const std::vector<double>& last = csv.rows.back();
  CHECK(last[0] == Approx(1e-6).epsilon(1e-12));
  CHECK(std::isfinite(last[column(csv, "mu")]));
  CHECK(last[column(csv, "nlgs_sweeps")] >= 1);
  CHECK(std::isfinite(last[column(csv, "nlgs_residual")]));
}

TEST_CASE("faults: SIGTERM while the packing is generated (exit 130), SIGHUP while running (exit 75, a checkpoint)",
          "[faults]") {
  const fs::path dir = fresh_dir("faults_signals");
  // 150,000 disks: the generation takes tens of seconds.
  const Spawned gen = spawn_tribosim(dir, {"run", quickstart, "-o", (dir / "gen").string(), "-q", "--set",
                                           "packing.count=150000", "--set", "packing.width=15 mm", "--set",
                                           "packing.height=15 mm"});
  std::this_thread::sleep_for(std::chrono::seconds(2));
  kill(gen.pid, SIGTERM);
  CHECK(exit_code(gen, 600) == 130);  // (a hang guard, generous: a loaded machine generates slowly)
  CHECK(contains(gen.err(), "tribosim: interrupted by signal 15 while generating the random packing; nothing was written\n"));
  CHECK_FALSE(fs::exists(dir / "gen"));

  const fs::path out = dir / "hup";
  const Spawned run = spawn_tribosim(dir, {"run", quickstart, "-o", out.string(), "-q", "--set",
                                           "preparation.enabled=false", "--set", "time.duration=5e-3 s"});
  REQUIRE(wait_until(run, [&] { return lines_of(read_text(out / "series.csv")).size() >= 4; }));
  kill(run.pid, SIGHUP);
  CHECK(exit_code(run) == 75);
  CHECK(contains(run.err(), "tribosim: interrupted by signal 1 at step "));
  CHECK(fs::exists(out / "checkpoint.h5"));
  const std::string json = run_json(out);
  CHECK(json_raw(json, "status") == "\"interrupted\"");
}

TEST_CASE("faults: run.json is JSON whatever the bytes, and its command line pastes back", "[faults]") {
  const fs::path dir = fresh_dir("faults_json");
  const fs::path out = dir / "out\xff";  // not UTF-8
  const Result r = tribosim(dir, concat({"run", quickstart, "-o", out.string()}, short_run));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string json = run_json(out);
  CHECK(JsonChecker(json).valid());
  CHECK(contains(json, "out\\ufffd"));
  // The command line is quoted where the shell needs it: 'time.duration=2e-4 s' keeps its space.
  CHECK(contains(json_raw(json, "command_line"), "--set 'time.duration=2e-5 s'"));
}

TEST_CASE("faults: the series is streamed, not kept: memory does not grow with the rows", "[faults]") {
  // A row every step of a 12-disk lattice: 20,000 against 200,000 rows of 12 columns (17 MB more values,
  // which the landed build kept in memory). The peak resident size of the longer run is within 4 MB of the
  // shorter's (measured with build/native: 18.4, 18.7 and 19.6 MB for 10^4, 10^5 and 10^6 rows).
  const fs::path dir = fresh_dir("faults_stream");
  const std::string lattice = source_dir + "/tests/io/lattice_good.yaml";
  auto run = [&](const std::string& steps) {
    const Result r = tribosim(dir, {"run", lattice, "-o", "out" + steps, "-q", "--set", "time.steps=" + steps,
                                    "--set", "output.series.interval=1e-4 s", "--set", "gravity.y=0 m/s^2"});
    REQUIRE(r.code == 0);
    rusage usage{};
    getrusage(RUSAGE_CHILDREN, &usage);
    return static_cast<double>(usage.ru_maxrss) * 1024.0;  // bytes, the largest child so far
  };
  const double short_peak = run("20000");
  const double long_peak = run("200000");
  INFO("peaks " << short_peak << " and " << long_peak << " bytes");
  CHECK(long_peak - short_peak < 4e6);
  // run.h5's series, built from series.csv in blocks, holds every row.
  CHECK(run_h5_series(dir / "out200000", "t").size() == 200001);
  CHECK(read_csv(dir / "out200000" / "series.csv").rows.size() == 200001);
}

TEST_CASE("faults: every shipped deck passes check, every shipped sweep expands", "[faults]") {
  const fs::path dir = fresh_dir("faults_shipped");
  std::vector<fs::path> decks, sweeps;
  for (const auto& e : fs::recursive_directory_iterator(source_dir + "/decks")) {
    if (e.path().extension() != ".yaml") continue;
    (e.path().parent_path().filename() == "sweeps" ? sweeps : decks).push_back(e.path());
  }
  std::sort(decks.begin(), decks.end());
  CHECK(decks.size() >= 11);
  for (const auto& deck : decks) {
    INFO(deck.string());
    const Result r = tribosim(dir, {"check", deck.string()});
    INFO(r.err);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "estimated memory: "));
  }
  // a sweep file (decks/sweeps/) is validated by expanding it: every point's deck is checked in full
  CHECK(sweeps.size() >= 2);
  for (const auto& sweep : sweeps) {
    INFO(sweep.string());
    const Result r = tribosim(dir, {"sweep", sweep.string(), "-o", (dir / sweep.stem()).string()});
    INFO(r.err);
    CHECK(r.code == 0);
    // (each shipped sweep's size, so that an axis lost or added by a change of the expansion shows)
    static const std::map<std::string, int> points{{"paper", 24},         {"paper-short", 24},   {"paper-ensemble", 4},
                                                   {"stiffness", 12},     {"accel-ensemble", 10}, {"rough-ensemble", 5},
                                                   {"rough-variants", 5}, {"cell-couples", 4},    {"damage-scheme", 15}};
    const auto it = points.find(sweep.stem().string());
    REQUIRE(it != points.end());  // a new sweep file: give its size here
    CHECK(contains(r.out, std::to_string(it->second) + " points in "));
  }
}
