// The tribosim command line, end to end: each test runs the built executable (TRIBOSIM_EXE) with its
// output captured to files in a fresh directory of its own under TRIBO_BINARY_DIR/test_cli/, and checks
// exit codes, printed numbers and the files a run leaves behind.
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

#include "core/team.hpp"
#include "io/h5.hpp"
#include "tribo/version.hpp"


#include "support/cli.hpp"

using namespace cli_test;
namespace fs = std::filesystem;
namespace h5 = tribo::io::h5;

TEST_CASE("cli: --version prints the version and exits 0", "[cli]") {
  const fs::path dir = fresh_dir("version");
  const Result r = tribosim(dir, {"--version"});
  CHECK(r.code == 0);
  CHECK(r.out == std::string("tribosim ") + tribo::version + "\n");
  CHECK(std::string(tribo::version) == "0.1.0");
  CHECK(r.err.empty());
}

TEST_CASE("cli: check prints the resolved quickstart scene and writes nothing", "[cli]") {
  const fs::path dir = fresh_dir("check");
  const fs::path cwd = dir / "cwd";
  fs::create_directories(cwd);
  const auto decks_before = names_in(source_dir + "/decks");
  const Result r = tribosim(dir, {"check", quickstart}, cwd);
  INFO(r.out << r.err);
  CHECK(r.code == 0);
  CHECK(r.err.empty());
  CHECK(contains(r.out, "deck: " + quickstart + "\n"));
  CHECK(contains(r.out, "packing: random, area fraction 0.79"));
  CHECK(contains(r.out, "\nparticles: 232 (radius "));
  CHECK(contains(r.out, "\nwalls: 2\n"));
  CHECK(contains(r.out, "  lower: 16 disks of radius 1.9e-05 m"));
  CHECK(contains(r.out, "  upper: 16 disks of radius 1.9e-05 m"));
  CHECK(contains(r.out, "y: force -6 N"));  // 10 MPa * 0.6 mm * 1 mm, towards the sample
  CHECK(contains(r.out, "\ntime: h 1e-08 s, theta 0.5, 20000 steps, simulated time 0.0002 s\n"));
  CHECK(contains(r.out, "  series: every 1e-07 s, 2001 rows\n"));
  CHECK(contains(r.out, "  snapshots: every 2e-05 s, 11 snapshots\n"));
  CHECK(contains(r.out, "\nestimated memory: "));
  CHECK(contains(r.out, "\nestimated output size: "));
  // Nothing written: not in the working directory (no results/), not next to the deck.
  CHECK(names_in(cwd).empty());
  CHECK(names_in(source_dir + "/decks") == decks_before);
}

TEST_CASE("cli: check describes a random packing as placed, not relaxed, unless --relax or --probe", "[cli]") {
  const fs::path dir = fresh_dir("check_relax");
  const Result placed = tribosim(dir, {"check", quickstart});
  const Result relaxed = tribosim(dir, {"check", quickstart, "--relax"});
  INFO(placed.out << placed.err << relaxed.out << relaxed.err);
  REQUIRE(placed.code == 0);
  REQUIRE(relaxed.code == 0);
  CHECK(contains(placed.out, "packing: random, area fraction 0.7963; placed, not relaxed (check --relax relaxes it as a "
                             "run does)\n"));
  CHECK(contains(relaxed.out, "packing: random, area fraction 0.7963\n"));
  // the rest of the description does not depend on where the centres are: the same text but that line
  const auto without_packing_line = [](std::string text) {
    const std::size_t at = text.find("packing: ");
    return text.erase(at, text.find('\n', at) - at);
  };
  CHECK(without_packing_line(placed.out) == without_packing_line(relaxed.out));
}

TEST_CASE("cli: --set overrides show in check", "[cli]") {
  const fs::path dir = fresh_dir("check_set");
  SECTION("a longer time step halves the number of steps") {
    const Result r = tribosim(dir, {"check", quickstart, "--set", "time.h=2e-8 s"});
    INFO(r.out << r.err);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "\ntime: h 2e-08 s, theta 0.5, 10000 steps, simulated time 0.0002 s\n"));
  }
  SECTION("several overrides, each in its unit") {
    const Result r = tribosim(dir, {"check", quickstart, "--set", "time.duration=2e-6 s", "--set",
                                    "output.series.interval=20 ns", "--set", "solver.max_sweeps=50"});
    INFO(r.out << r.err);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "\ntime: h 1e-08 s, theta 0.5, 200 steps, simulated time 2e-06 s\n"));
    CHECK(contains(r.out, "  series: every 2e-08 s, 101 rows\n"));
    CHECK(contains(r.out, "\nsolver: tol 0.0001666, max_sweeps 50, check_every 10,"));
  }
  SECTION("an override without its unit is located in the --set text") {
    const Result r = tribosim(dir, {"check", quickstart, "--set", "solver.tol=1e-5", "--set", "time.h=2e-8"});
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK(contains(r.err, "--set:2:8: time.h: needs a unit, e.g. '2e-8 s'\n"));
    CHECK(contains(r.err, "tribosim: 1 error in " + quickstart + "; nothing was run\n"));
  }
}

TEST_CASE("cli: run writes series.csv, run.h5, snapshots, snapshots.xdmf and run.json", "[cli]") {
  // 200 steps of 10 ns; a series row every 2 steps (101 rows), a snapshot every 100 steps (3 snapshots).
  const fs::path dir = fresh_dir("run");
  const fs::path out = dir / "out";
  const Result r = tribosim(dir, {"run", quickstart, "-o", out.string(), "-q", "--set", "time.duration=2e-6 s",
                                  "--set", "output.series.interval=2e-8 s", "--set", "output.snapshots.interval=1 us"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.err, "tribosim: 200 steps in "));
  CHECK(names_in(out) == std::vector<std::string>{"run.h5", "run.json", "series.csv", "snap_000000.h5",
                                                  "snap_000001.h5", "snap_000002.h5", "snapshots.xdmf"});
  check_no_temporaries(out);

  // series.csv: units in the header, one row every 2 steps from t = 0 to t = 2e-6 s.
  const Csv csv = read_csv(out / "series.csv");
  CHECK(csv.header.rfind("t[s],", 0) == 0);
  CHECK(csv.header == series_header);
  REQUIRE(csv.rows.size() == 101);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    INFO("row " << k);
    CHECK(csv.rows[k][0] == Approx(static_cast<double>(k) * 2 * h).margin(1e-20));
  }
  CHECK(csv.rows.back()[0] == Approx(2e-6).epsilon(1e-12));
  const std::size_t contacts = column(csv, "contacts"), F_n = column(csv, "F_n");
  CHECK(csv.rows[0][contacts] == 0);    // no contacts detected before the first step
  CHECK(csv.rows[1][contacts] > 232);   // a dense packing: more contacts than particles after it
  CHECK(csv.rows.back()[F_n] > 0);      // the sample pushes the upper wall up (F_n > 0)
  // The energy budget: the walls work on the sample, which stores some in its bonds and dissipates some.
  CHECK(csv.rows.back()[column(csv, "W_walls")] > 0);
  CHECK(csv.rows.back()[column(csv, "D_contact")] > 0);
  CHECK(csv.rows.back()[column(csv, "E_stored")] > 0);  // bonds loaded by the pressure
  CHECK(csv.rows[0][column(csv, "energy_residual")] == 0);  // nothing happened yet

  // run.h5: the same columns under /series.
  const auto t = run_h5_series(out, "t");
  REQUIRE(t.size() == 101);
  CHECK(t.back() == csv.rows.back()[0]);
  CHECK(run_h5_series(out, "F_n").back() == csv.rows.back()[F_n]);
  {
    const h5::File file = h5::File::open_read(out / "run.h5");
    CHECK(file.attr_string("version") == tribo::version);
    CHECK(file.open_group("series").open_dataset("t").attr_string("unit") == "s");
    CHECK(file.open_group("deck").attr_string("time.h") == "1e-08 s");
  }

  // Snapshots at t = 0, 1 us, 2 us: the deck's 232 particles and 2 x 16 row disks, the particles within
  // cut_depth of a row glued into its wall (rough walls, docs/model.md §2), as many as run.json says.
  const std::string prep_json = run_json(out);
  const auto glued = json_int(prep_json, "glued_into_lower_wall") + json_int(prep_json, "glued_into_upper_wall");
  CHECK(json_int(prep_json, "glued_into_lower_wall") > 10);  // about 28 into each wall
  CHECK(json_int(prep_json, "glued_into_upper_wall") > 10);
  for (std::int64_t k = 0; k < 3; ++k) {
    const Snapshot s = read_snapshot(out, k);
    CHECK(s.t == Approx(static_cast<double>(k) * 1e-6).margin(1e-20));
    CHECK(s.x.size() == 264);
    CHECK(std::count(s.kind.begin(), s.kind.end(), 2) == 32 + glued);
    CHECK(std::count(s.kind.begin(), s.kind.end(), 0) == 232 - glued);
  }
  const std::string xdmf = read_text(out / "snapshots.xdmf");
  CHECK(contains(xdmf, "CollectionType=\"Temporal\""));
  CHECK(contains(xdmf, "snap_000000.h5:/snap_000000/"));
  CHECK(contains(xdmf, "snap_000002.h5:/snap_000002/"));
  CHECK_FALSE(contains(xdmf, "snap_000003"));

  // run.json: valid JSON with the status, version, steps and NLGS statistics.
  const std::string json = run_json(out);
  CHECK(json_raw(json, "status") == "\"completed\"");
  CHECK(json_raw(json, "message") == "\"\"");
  CHECK(json_raw(json, "version") == std::string("\"").append(tribo::version).append("\""));
  CHECK(json_raw(json, "deck") == std::string("\"").append(quickstart).append("\""));
  CHECK(json_int(json, "steps_done") == 200);
  CHECK(json_int(json, "steps_planned") == 200);
  CHECK(json_number(json, "simulated_time_s") == Approx(2e-6).epsilon(1e-12));
  CHECK(json_int(json, "series_rows") == 101);
  CHECK(json_int(json, "snapshots") == 3);
  CHECK(json_number(json, "wall_time_s") > 0);
  const double mean = json_number(json, "mean_sweeps");
  const auto max = json_int(json, "max_sweeps");
  CHECK(mean >= 1);
  CHECK(static_cast<double>(max) >= mean);
  CHECK(max <= 1000);  // solver.max_sweeps of the deck
  CHECK(json_int(json, "capped_steps") == 0);
  // performance: this run's speed from the step's phase timers; its sweeps are the same count as nlgs's.
  CHECK(json_int(json, "threads") == tribo::core::Team::hardware_threads());  // --threads' default
  CHECK(json_number(json, "sweeps_per_step") == mean);
  const double ms_per_step = json_number(json, "ms_per_step");
  CHECK(ms_per_step > 0.0);
  CHECK(200 * ms_per_step * 1e-3 <= json_number(json, "wall_time_s"));  // the steps are part of the run
  const double ns = json_number(json, "ns_per_contact_sweep");
  CHECK(ns > 0.1);   // a contact update is at least a few dozen flops
  CHECK(ns < 1e4);   // and not microseconds, even under the sanitizers
  CHECK(contains(json, "\"phase_s\": {\"predict\": "));
  CHECK(contains(json, "\"packing.count\": {\"value\": 232, \"unit\": \"\"}"));
  CHECK(contains(json, "\"time.duration\": {\"value\": 2e-06, \"unit\": \"s\"}"));
}

TEST_CASE("cli: the progress line shows the physics: mu, beta, broken bonds, dT_max", "[cli]") {
  const fs::path dir = fresh_dir("progress");
  // In a log file (not a terminal) a line every --progress-interval seconds, each ended by a newline.
  const std::string cell_small = source_dir + "/decks/paper/cell-small.yaml";
  const Result r = tribosim(dir, {"run", cell_small, "-o", "out", "--progress-interval", "0.05", "--set",
                                  "time.duration=60 us"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::string line;
  for (const std::string& l : lines_of(r.err))
    if (l.rfind("step ", 0) == 0) line = l;  // the last progress line of the shear
  REQUIRE_FALSE(line.empty());
  CHECK(contains(r.err, "preparing: step "));  // the preparation's own lines
  // "step K/6000 (P%) t = ... s  mu 0.xxx  beta 0.xxx  broken N  dT_max X K  R steps/s  sweeps S  ETA ..."
  CHECK(contains(line, "/6000 ("));
  for (const char* part : {"  mu ", "  beta ", "  broken ", "  dT_max ", " K  ", " steps/s  sweeps ", "  ETA "}) {
    INFO(part);
    CHECK(contains(line, part));
  }
  const double beta = std::stod(line.substr(line.find("  beta ") + 7));
  CHECK(beta > 0.5);  // cell-small at 60 us: most bonds intact
  CHECK(beta <= 1.0);
  const Result bad = tribosim(dir, {"run", cell_small, "-o", "bad", "--progress-interval", "0"});
  CHECK(bad.code == 2);
}

TEST_CASE("cli: run without -o writes into results/<deck name>, named by its overrides", "[cli]") {
  const fs::path dir = fresh_dir("run_default_dir");
  const fs::path cwd = dir / "cwd";
  fs::create_directories(cwd);
  const Result r = tribosim(dir, {"run", quickstart, "-q", "--set", "time.duration=1e-7 s"}, cwd);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.rfind("tribosim: results in results/quickstart_duration=1e-7s\n", 0) == 0);
  CHECK(names_in(cwd) == std::vector<std::string>{"results"});
  CHECK(names_in(cwd / "results") == std::vector<std::string>{"quickstart_duration=1e-7s"});
  const std::string json = run_json(cwd / "results" / "quickstart_duration=1e-7s");
  CHECK(json_int(json, "steps_done") == 10);
  CHECK(json_int(json, "series_rows") == 2);  // t = 0 and 1e-7 s
  // a loop over P with --set: one folder each (a key's whole path when two overrides share its last name)
  for (const char* P : {"5 MPa", "10 MPa"}) {
    REQUIRE(tribosim(dir, {"run", quickstart, "-q", "--set", "time.duration=1e-7 s", "--set",
                           std::string("walls.upper.y.pressure=") + P}, cwd).code == 0);
  }
  REQUIRE(tribosim(dir, {"run", quickstart, "-q", "--set", "time.duration=1e-8 s", "--set", "walls.upper.law.mu=0.1", "--set",
                         "laws.sample.mu=0.2"}, cwd).code == 0);
  CHECK(names_in(cwd / "results") == std::vector<std::string>{"quickstart_duration=1e-7s",
                                                              "quickstart_duration=1e-7s_pressure=10MPa",
                                                              "quickstart_duration=1e-7s_pressure=5MPa",
                                                              "quickstart_duration=1e-8s_walls.upper.law.mu=0.1_laws.sample.mu=0.2"});
}

TEST_CASE("cli: a bad deck exits 2, reports file:line:col, and writes nothing", "[cli]") {
  const fs::path dir = fresh_dir("bad_deck");
  const std::string bad = source_dir + "/tests/io/bad_decks/";
  SECTION("an unknown key, output directory absent") {
    const fs::path out = dir / "out";
    const Result r = tribosim(dir, {"run", bad + "unknown_key.yaml", "-o", out.string()});
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK(r.err == bad + "unknown_key.yaml:6:1: tiem: unknown key 'tiem'; did you mean 'time'?\n"
                         "tribosim: 1 error in " + bad + "unknown_key.yaml; nothing was run\n");
    CHECK_FALSE(fs::exists(out));
  }
  SECTION("three errors at once, output directory existing and empty") {
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const Result r = tribosim(dir, {"run", bad + "three_errors.yaml", "-o", out.string()});
    CHECK(r.code == 2);
    const std::string file = bad + "three_errors.yaml:";
    CHECK(lines_of(r.err) == std::vector<std::string>{
                                 file + "3:7: packing.nx: must be >= 1, got 0",
                                 file + "6:1: materail: unknown key 'materail'; did you mean 'material'?",
                                 file + "9:6: time.h: needs a unit, e.g. '1e-4 s'",
                                 "tribosim: 3 errors in " + bad + "three_errors.yaml; nothing was run"});
    CHECK(names_in(out).empty());
  }
  SECTION("a deck that does not exist") {
    const Result r = tribosim(dir, {"check", bad + "no_such_deck.yaml"});
    CHECK(r.code == 2);
    CHECK(contains(r.err, bad + "no_such_deck.yaml: cannot open the deck: No such file or directory\n"));
  }
}

TEST_CASE("cli: usage errors exit 2, --help exits 0", "[cli]") {
  const fs::path dir = fresh_dir("usage");
  SECTION("unknown option") {
    const fs::path out = dir / "out";
    const Result r = tribosim(dir, {"run", quickstart, "-o", out.string(), "--bogus"});
    CHECK(r.code == 2);
    CHECK(contains(r.err, "--bogus"));
    CHECK_FALSE(fs::exists(out));
  }
  SECTION("no subcommand") {
    const Result r = tribosim(dir, {});
    CHECK(r.code == 2);
    CHECK(contains(r.err, "A subcommand is required"));
  }
  SECTION("unknown subcommand") { CHECK(tribosim(dir, {"simulate", quickstart}).code == 2); }
  SECTION("run without a deck") {
    const Result r = tribosim(dir, {"run"});
    CHECK(r.code == 2);
    CHECK(contains(r.err, "deck is required"));
  }
  SECTION("--help") {
    const Result r = tribosim(dir, {"--help"});
    CHECK(r.code == 0);
    CHECK(contains(r.out, "run"));
    CHECK(contains(r.out, "check"));
    CHECK(contains(r.out, "schema"));
  }
}

TEST_CASE("cli: schema lists the keys with units, and --markdown prints docs/deck.md", "[cli]") {
  const fs::path dir = fresh_dir("schema");
  const Result text = tribosim(dir, {"schema"});
  CHECK(text.code == 0);
  CHECK(contains(text.out, "\ntime.h "));
  CHECK(contains(text.out, "real (time (s)), in s; required; > 0\n"));
  CHECK(contains(text.out, "\nmaterial.E "));
  CHECK(contains(text.out, "in MPa; default 3000 MPa; > 0\n"));
  CHECK(contains(text.out, "\ntime.theta "));
  CHECK(contains(text.out, "[0.5, 1]"));
  const Result md = tribosim(dir, {"schema", "--markdown"});
  CHECK(md.code == 0);
  CHECK(md.out == read_text(source_dir + "/docs/deck.md"));
  CHECK(contains(md.out, "| `time.h` | real (time (s)) | s | required | `> 0` |"));
}

TEST_CASE("cli: the solver cap as an error exits 3 and keeps the initial state", "[cli]") {
  // One NLGS sweep cannot solve the first step of a dense packing (the quickstart's own, not prepared:
  // the preparation would stop on its first step).
  const fs::path dir = fresh_dir("fail_cap");
  const fs::path out = dir / "out";
  const Result r = tribosim(dir, {"run", quickstart, "-o", out.string(), "-q", "--set", "time.duration=2e-6 s",
                                  "--set", "solver.on_cap=error", "--set", "solver.max_sweeps=1", "--set",
                                  "preparation.enabled=false"});
  INFO(r.err);
  CHECK(r.code == 3);
  CHECK(contains(r.err, "tribosim: numerical failure: step 1 (t = "));
  CHECK(contains(r.err, "the NLGS solver reached its sweep cap (solver.on_cap = error); the last good state ("));
  CHECK(contains(r.err, " is saved\n"));
  const std::string json = run_json(out);
  CHECK(json_raw(json, "status") == "\"numerical_failure\"");
  CHECK(contains(json_raw(json, "message"), "sweep cap"));
  CHECK(json_int(json, "steps_done") == 0);
  CHECK(json_int(json, "steps_planned") == 200);
  CHECK(json_int(json, "snapshots") == 1);
  CHECK(read_snapshot(out, 0).t == 0);
  CHECK(run_h5_series(out, "t") == std::vector<double>{0.0});
}

TEST_CASE("cli: a runaway exits 3 and keeps the last good state", "[cli]") {
  // Gravity of 1e9 m/s^2 along the period drags the frictionless sample past the walls' friction: its
  // speed grows by 10 m/s per step until a particle moves more than half its radius in one step
  // (0.5 r / h ~ 950 m/s, so near step 95) -- well before the 200 planned steps.
  const fs::path dir = fresh_dir("fail_runaway");
  const fs::path out = dir / "out";
  // (Not prepared: the gravity would drag the preparation away first.)
  const std::vector<std::string> deck = {"--set", "gravity.x=1e9 m/s^2", "--set", "output.snapshots.interval=1 us",
                                         "--set", "preparation.enabled=false"};
  std::vector<std::string> args = {"run", quickstart, "-o", out.string(), "-q", "--set", "time.duration=2e-6 s"};
  args.insert(args.end(), deck.begin(), deck.end());
  const Result r = tribosim(dir, args);
  INFO(r.err);
  CHECK(r.code == 3);
  CHECK(contains(r.err, "tribosim: numerical failure: step "));
  CHECK(contains(r.err, "a particle moved more than half its radius in one step (unstable); the last good state"));

  const std::string json = run_json(out);
  CHECK(json_raw(json, "status") == "\"numerical_failure\"");
  CHECK(contains(json_raw(json, "message"), "more than half its radius"));
  const std::int64_t done = json_int(json, "steps_done");
  CHECK(done > 20);
  CHECK(done < 200);
  const double t_end = static_cast<double>(done) * h;
  CHECK(json_number(json, "simulated_time_s") == Approx(t_end).epsilon(1e-12));
  check_no_temporaries(out);

  // The time series ends on the last good step, in series.csv and in run.h5.
  const Csv csv = read_csv(out / "series.csv");
  REQUIRE(static_cast<std::int64_t>(csv.rows.size()) == json_int(json, "series_rows"));
  CHECK(csv.rows.back()[0] == Approx(t_end).epsilon(1e-12));
  const auto t = run_h5_series(out, "t");
  REQUIRE(t.size() == csv.rows.size());
  CHECK(t.back() == csv.rows.back()[0]);

  // The last snapshot is the last good state: the same as a run that stops there.
  const std::int64_t n_snaps = json_int(json, "snapshots");
  REQUIRE(n_snaps >= 1);
  const Snapshot last = read_snapshot(out, n_snaps - 1);
  CHECK(last.t == Approx(t_end).epsilon(1e-12));
  for (const double v : last.vx) REQUIRE(std::isfinite(v));

  const fs::path ref = dir / "ref";
  char duration[64];
  std::snprintf(duration, sizeof duration, "time.duration=%.17g s", t_end);
  args = {"run", quickstart, "-o", ref.string(), "-q", "--set", duration};
  args.insert(args.end(), deck.begin(), deck.end());
  const Result rr = tribosim(dir, args);
  INFO(rr.err);
  REQUIRE(rr.code == 0);
  const std::string ref_json = run_json(ref);
  REQUIRE(json_int(ref_json, "steps_done") == done);
  const Snapshot expected = read_snapshot(ref, json_int(ref_json, "snapshots") - 1);
  CHECK(expected.t == last.t);
  CHECK(expected.x == last.x);
  CHECK(expected.y == last.y);
  CHECK(expected.vx == last.vx);
  CHECK(expected.vy == last.vy);
  CHECK(expected.omega == last.omega);

  // The time series too, up to the last good step. Of the row written at the failure, the state's columns
  // (time, energy budget, upper wall's height) are the reference's; its contact and solver columns would
  // come from the failed attempt at the next step, so they are NaN (not measured).
  const Csv ref_csv = read_csv(ref / "series.csv");
  REQUIRE(ref_csv.rows.size() == csv.rows.size());
  REQUIRE(ref_csv.header == csv.header);
  for (std::size_t k = 0; k + 1 < csv.rows.size(); ++k) {
    INFO("row " << k);
    CHECK(same_row(csv.rows[k], ref_csv.rows[k]));
  }
  for (const char* name : {"t", "W_walls", "W_gravity", "E_kin", "E_stored", "D_damage", "D_contact",
                           "energy_residual", "upper_wall_y"}) {
    INFO("column " << name);
    CHECK(csv.rows.back()[column(csv, name)] == ref_csv.rows.back()[column(csv, name)]);
  }
  for (const char* name : {"mu", "nlgs_sweeps", "nlgs_residual", "contacts", "active_contacts", "F_t", "F_n"}) {
    INFO("column " << name);
    CHECK(std::isnan(csv.rows.back()[column(csv, name)]));
  }
  CHECK(csv.rows.back()[column(csv, "W_gravity")] > 0);  // gravity along the period did work
}

TEST_CASE("cli: SIGINT stops a run with exit 75, keeps its outputs and writes a checkpoint", "[cli]") {
  // A run of 200000 steps, far longer than the test: interrupted once it has written a few series rows.
  const fs::path dir = fresh_dir("sigint");
  const fs::path out = dir / "out";
  const Spawned p = spawn_tribosim(dir, {"run", quickstart, "-o", out.string(), "-q", "--set", "time.duration=2e-3 s"});
  // Wait for the header and 3 rows (t = 0, 1e-7, 2e-7 s): the run loop, with its handler, is running.
  REQUIRE(wait_until(p, [&] { return lines_of(read_text(out / "series.csv")).size() >= 4; }));
  kill(p.pid, SIGINT);
  const int code = exit_code(p);
  const std::string err = p.err();
  INFO(err);
  CHECK(code == 75);
  CHECK(contains(err, "tribosim: interrupted by signal 2 at step "));
  CHECK(contains(err, "; checkpoint written: continue with tribosim run " + quickstart + " --restart " + out.string() + "\n"));
  CHECK(fs::exists(out / "checkpoint.h5"));

  const std::string json = run_json(out);
  CHECK(json_raw(json, "status") == "\"interrupted\"");
  CHECK(contains(json_raw(json, "message"), "interrupted by signal 2"));
  const std::int64_t done = json_int(json, "steps_done");
  CHECK(done >= 20);
  CHECK(done < 200000);
  check_no_temporaries(out);

  // Every 10-step row so far, plus the state where it stopped.
  const Csv csv = read_csv(out / "series.csv");
  const std::int64_t expected_rows = done / 10 + 1 + (done % 10 != 0 ? 1 : 0);
  CHECK(static_cast<std::int64_t>(csv.rows.size()) == expected_rows);
  CHECK(json_int(json, "series_rows") == expected_rows);
  CHECK(csv.rows.back()[0] == Approx(static_cast<double>(done) * h).epsilon(1e-12));
  CHECK(run_h5_series(out, "t").size() == csv.rows.size());
  const std::int64_t n_snaps = json_int(json, "snapshots");
  REQUIRE(n_snaps >= 2);  // t = 0 and where it stopped
  CHECK(read_snapshot(out, n_snaps - 1).t == Approx(static_cast<double>(done) * h).epsilon(1e-12));
}

TEST_CASE("cli: decks/paper/cell-small.yaml runs to the end with the damage measures, beta_i, kinds and the "
          "contact network", "[cli][cell]") {
  const fs::path dir = fresh_dir("cell_small");
  const fs::path out = dir / "out";
  const std::string deck = source_dir + "/decks/paper/cell-small.yaml";
  const Result r = tribosim(dir, {"run", deck, "-o", out.string(), "-q"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string json = run_json(out);
  CHECK(json_raw(json, "status") == "\"completed\"");
  CHECK(json_int(json, "steps_done") == 5000);

  // `check`'s estimate of the output size is within 25 % of what the run wrote.
  {
    const Result c = tribosim(dir, {"check", deck});
    REQUIRE(c.code == 0);
    const std::string key = "estimated output size: ";
    const std::size_t at = c.out.find(key);
    REQUIRE(at != std::string::npos);
    std::istringstream in(c.out.substr(at + key.size()));
    double value = 0;
    std::string unit;
    in >> value >> unit;
    const double scale = unit == "kB" ? 1e3 : unit == "MB" ? 1e6 : unit == "B" ? 1.0 : 1e9;
    double written = 0;
    for (const auto& f : fs::directory_iterator(out)) written += static_cast<double>(fs::file_size(f.path()));
    INFO("estimated " << value << " " << unit << ", written " << written << " B");
    CHECK(value * scale == Approx(written).epsilon(0.25));
  }
  // The sweep cap: with the sliding wall's friction a step of the wearing cell may reach it (1 of the 5000
  // seen, at 30 tol); more than 0.1 % of the steps would be a solver regression.
  CHECK(json_int(json, "capped_steps") <= 5);

  // The names scripts rely on (issue 3 item 8), in this order.
  const Csv csv = read_csv(out / "series.csv");
  CHECK(csv.header ==
        "t[s],mu[-],beta[-],broken_bonds[-],third_body_particles[-],H_3c[m],H_3c_d[-],H_3c_over_h[-],I[-],slip_lw[-],"
        "nlgs_sweeps[-],nlgs_residual[-],W_walls[J],W_gravity[J],E_kin[J],E_stored[J],D_damage[J],D_contact[J],"
        "E_coh[J],E_regap[J],energy_residual[-],energy_error[-],contacts[-],active_contacts[-],F_t[N],F_n[N],upper_wall_y[m],"
        "lower_wall_x[m],dT_max[K],T_uw_minus_T_lw[K],Q_gen[J],D_deferred[J],D_unrepaid[J],Q_out[J],E_internal[J],"
        "heat_residual[-]");
  REQUIRE(csv.rows.size() == 501);
  // Heat: the budget closes to 1 % (measured: 3e-13); the heat generated is the energy the mechanics
  // dissipated (psi = 1) plus the deficits still carried and those left unrepaid, to round-off; it never falls.
  {
    const std::size_t q_gen = column(csv, "Q_gen"), residual = column(csv, "heat_residual"),
                      d_damage = column(csv, "D_damage"), d_contact = column(csv, "D_contact"),
                      deferred = column(csv, "D_deferred"), unrepaid = column(csv, "D_unrepaid");
    const std::size_t energy = column(csv, "energy_residual");
    double last = 0.0;
    for (const auto& row : csv.rows) {
      CHECK(std::abs(row[residual]) < 0.01);
      CHECK(std::abs(row[energy]) <= 1e-12);  // (measured: 4e-15)
      CHECK(row[q_gen] ==
            Approx(row[d_damage] + row[d_contact] - row[deferred] - row[unrepaid]).epsilon(1e-9).margin(1e-18));
      CHECK(row[deferred] <= 0.0);
      CHECK(row[unrepaid] <= 0.0);
      CHECK(row[q_gen] >= last);
      last = row[q_gen];
    }
    // The heat deposited ahead of its dissipation, carried or left unrepaid, is a small part of the heat
    // (measured on the reference build: 0.36 % at 50 us, 1.3 % at 10 us: most of it handed back in the first
    // microseconds, when the wall starts at V on a sample at rest, and not yet repaid by frictionless contacts).
    const auto& end = csv.rows.back();
    INFO("deferred " << end[deferred] << " J, unrepaid " << end[unrepaid] << " J, Q_gen " << end[q_gen] << " J");
    CHECK(-(end[deferred] + end[unrepaid]) < 1e-2 * end[q_gen]);
  }

  // Regression against the stored reference (scripts/update-reference makes it with the test build): bit
  // for bit when this build is the reference's. Another build's rounding (FMA, vectorization) makes another
  // sample: the preparation is 7000 steps of granular flow, which amplifies round-off to 0.5 um in the
  // compacted height (native against sanitized), and the wearing shear then follows another trajectory. So
  // against another build only the sample-to-sample figures are compared, with margins of a few times the
  // spread seen between builds (in brackets).
  {
    const fs::path ref_dir = fs::path(source_dir) / "decks/paper/reference/cell-small";
    std::string ref_build = read_text(ref_dir / "build.txt");
    while (!ref_build.empty() && (ref_build.back() == '\n' || ref_build.back() == ' ')) ref_build.pop_back();
    const Csv ref = read_csv(ref_dir / "series.csv");
    REQUIRE(ref.header == csv.header);
    REQUIRE(ref.rows.size() == csv.rows.size());
    INFO("reference build '" << ref_build << "', this build '" << tribo::build << "'");
    if (ref_build == tribo::build) {
      for (std::size_t k = 0; k < csv.rows.size(); ++k) {
        INFO("row " << k);
        CHECK(same_row(csv.rows[k], ref.rows[k]));
      }
    } else {
      const std::size_t mu_c = column(csv, "mu"), beta_c = column(csv, "beta"), y_c = column(csv, "upper_wall_y");
      double mu_a = 0, mu_b = 0;
      for (std::size_t k = 0; k < csv.rows.size(); ++k) {
        mu_a += csv.rows[k][mu_c];
        mu_b += ref.rows[k][mu_c];
      }
      const double n = static_cast<double>(csv.rows.size());
      // (the spread in brackets: the native build, whose packed solve runs 8 lanes of AVX-512 where the
      // portable test build runs 2, against the reference: its preparation settles 1 % lower, in 4002 steps,
      // and the shear's first 50 us damage another way)
      CHECK(csv.rows[0][y_c] == Approx(ref.rows[0][y_c]).epsilon(2.5e-2));           // compacted height [9.7e-3]
      CHECK(mu_a / n == Approx(mu_b / n).margin(0.3));                                 // mean mu [0.13]
      CHECK(csv.rows.back()[beta_c] == Approx(ref.rows.back()[beta_c]).margin(0.2));   // final beta [0.09]
    }
  }

  const std::size_t beta = column(csv, "beta"), broken = column(csv, "broken_bonds"),
                    third = column(csv, "third_body_particles"), H = column(csv, "H_3c"),
                    H_h = column(csv, "H_3c_over_h"), I = column(csv, "I"), y = column(csv, "upper_wall_y"),
                    residual = column(csv, "energy_residual"), D_damage = column(csv, "D_damage");
  CHECK(csv.rows[0][beta] == 1.0);
  CHECK(csv.rows[0][broken] == 0.0);
  CHECK(csv.rows.back()[beta] < 1.0);  // the first body damages under the load
  for (std::size_t k = 1; k < csv.rows.size(); ++k) {
    INFO("row " << k);
    const auto& row = csv.rows[k];
    const auto& prev = csv.rows[k - 1];
    CHECK(row[beta] <= prev[beta]);      // damage never heals
    CHECK(row[broken] >= prev[broken]);  // a broken bond never re-forms
    CHECK(row[broken] == std::floor(row[broken]));
    CHECK(row[third] >= 0.0);
    CHECK(row[D_damage] >= prev[D_damage]);
    CHECK(row[H] >= 0.0);
    CHECK(row[H_h] == Approx(row[H] / row[y]).margin(1e-12));  // h = upper wall y - lower wall y (= 0)
    CHECK(std::isnan(row[I]) == (row[H] == 0.0));
    CHECK(std::isfinite(row[residual]));
    // The mechanical energy budget closes within 1 % of the walls' work over the whole run (issue 3).
    CHECK(std::abs(row[residual]) < 0.01);
  }

  // Snapshots: beta_i per disk (NaN on wall disks), kind 0/1/2, the contact network with its law codes.
  std::int64_t bonds_total = -1;
  for (std::int64_t k = 0; k < 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "snap_%06lld", static_cast<long long>(k));
    INFO(name);
    const h5::File file = h5::File::open_read(out / (std::string(name) + ".h5"));
    const h5::Group g = file.open_group(name);
    const std::vector<double> beta_i = g.open_dataset("beta_i").read_doubles();
    const std::vector<std::int32_t> kind = g.open_dataset("kind").read_int32();
    // No disk below T0 (300 K): the heat source is never negative and the deck has no sink.
    const std::vector<double> T = g.open_dataset("T").read_doubles();
    CHECK(*std::min_element(T.begin(), T.end()) >= 300.0);
    // The deck's 294 particles and 2 x 17 row disks; the particles within cut_depth of a row are wall disks.
    REQUIRE(beta_i.size() == 294 + 34);
    REQUIRE(kind.size() == beta_i.size());
    const auto n_wall = static_cast<std::size_t>(std::count(kind.begin(), kind.end(), 2));
    CHECK(n_wall > 34 + 40);  // about 30 glued into each wall
    const std::size_t np = kind.size() - n_wall;
    for (std::size_t d = 0; d < kind.size(); ++d) {
      INFO("disk " << d);
      if (d >= np) {
        CHECK(kind[d] == 2);
        CHECK(std::isnan(beta_i[d]));
      } else {
        CHECK((kind[d] == 0 || kind[d] == 1));
        CHECK((beta_i[d] >= 0.0 && beta_i[d] <= 1.0));
        if (kind[d] == 1) CHECK(beta_i[d] == 0.0);
      }
    }
    const h5::Group net = g.open_group("contacts");
    const std::vector<std::int32_t> i = net.open_dataset("i").read_int32(), j = net.open_dataset("j").read_int32();
    const std::vector<std::int32_t> law = net.open_dataset("law").read_int32();
    const std::vector<double> R_n = net.open_dataset("R_n").read_doubles(), c_beta = net.open_dataset("beta").read_doubles();
    CHECK(net.open_dataset("R_n").attr_string("unit") == "N");
    CHECK(contains(net.open_dataset("law").attr_string("codes"), "2 intact czm bond"));
    REQUIRE(law.size() == i.size());
    std::int64_t intact = 0;
    for (std::size_t c = 0; c < law.size(); ++c) {
      CHECK((i[c] >= 0 && i[c] < 328 && j[c] >= 0 && j[c] < 328));
      CHECK((law[c] == 1 || law[c] == 2));  // czm and cohesive laws only in this deck
      if (law[c] == 2) {
        ++intact;
        CHECK((c_beta[c] > 0.0 && c_beta[c] <= 1.0));
      } else {
        CHECK(c_beta[c] == 0.0);
      }
    }
    if (k == 0) {
      CHECK(std::count(law.begin(), law.end(), 1) == 0);  // before the first step: bonds only
      // The prepared sample holds the upper wall across the period: its bonds to the wall's disks (those
      // above mid-height) are more than the row's 17 disks, and reach every eighth of the period.
      const std::vector<double> x = g.open_dataset("x").read_doubles(), y = g.open_dataset("y").read_doubles();
      const double mid = 0.5 * 0.66e-3;
      std::vector<int> column(8, 0);
      int upper_bonds = 0;
      for (std::size_t c = 0; c < law.size(); ++c) {
        for (const std::int32_t d : {i[c], j[c]}) {
          const auto dd = static_cast<std::size_t>(d);
          if (law[c] != 2 || kind[dd] != 2 || y[dd] < mid) continue;
          ++upper_bonds;
          ++column[static_cast<std::size_t>(std::clamp(x[dd] / 0.66e-3 * 8.0, 0.0, 7.0))];
        }
      }
      CHECK(upper_bonds > 17);
      CHECK(std::count(column.begin(), column.end(), 0) == 0);
    }
    // Intact bonds + broken bonds (the series row at this snapshot's time) is the same at every snapshot.
    const std::int64_t broken_now = static_cast<std::int64_t>(csv.rows[static_cast<std::size_t>(k) * 100][broken]);
    if (bonds_total < 0) bonds_total = intact + broken_now;
    CHECK(intact + broken_now == bonds_total);
  }
  CHECK(bonds_total > 294);  // a bonded first body: more bonds than particles

  // The XDMF index matches the datasets (ParaView's reader crashes otherwise).
  CHECK(std::system(("/usr/bin/python3 " + source_dir + "/scripts/check_xdmf.py " + out.string() + " > /dev/null")
                        .c_str()) == 0);
}

namespace {

// A small cell that prepares its sample (docs/model.md §6): 52 disks of the paper's size between rows of 8
// wall disks, bonded after a frictionless compaction under 10 MPa (the upper wall bonded within 0.5 r_mean),
// sheared with heat for 2 us.
const char* prepared_cell = R"(title: a prepared cell
packing: {kind: random, count: 52, r_mean: 0.019 mm, width: 0.3 mm, height: 0.3 mm, seed: 3}
walls:
  lower:
    x: {velocity: 1 m/s}
    law: {kind: cohesive, gamma: 0.038 N, mu: 0.3}
  upper:
    y: {pressure: 10 MPa}
    law: {kind: czm, C_n: 1e5 MPa/mm, C_t: 1e5 MPa/mm, w: 0.1 mJ/mm^2, gamma: 0.038 N, mu: 0.3, bond_distance: 9.5 um}
laws:
  sample: {kind: czm, C_n: 1e5 MPa/mm, C_t: 1e5 MPa/mm, w: 0.1 mJ/mm^2, gamma: 0.038 N, mu: 0.3}
preparation: {h: 1e-7 s, max_time: 2 ms}
time: {h: 1e-8 s, duration: 2 us}
solver: {acceleration: anderson, depth: 3}
thermal: {T0: 300 K, every: 20}
output:
  series: {interval: 1e-7 s}
  snapshots: {interval: 1e-6 s}
  contacts: true
)";

}  // namespace

TEST_CASE("cli: a prepared run starts from its compacted, bonded sample, the same as from its prepared file",
          "[cli][prepare]") {
  const fs::path dir = fresh_dir("prepared");
  {
    std::ofstream(dir / "cell.yaml") << prepared_cell;
  }
  // check describes the stage.
  const Result c = tribosim(dir, {"check", "cell.yaml"});
  REQUIRE(c.code == 0);
  CHECK(contains(c.out, "preparation: compaction with bonds off, at rest when E_kin < 1e-10 E_ref"));
  CHECK(contains(c.out, "upper: x and rotation held; y: force -3 N"));
  CHECK(contains(c.out, "; then bonds for the pairs within bond_distance, then the shear\n"));
  // A friction-only deck's preparation makes no bonds, and check does not say it does.
  const Result f = tribosim(dir, {"check", "cell.yaml", "--set", "laws.sample.kind=coulomb", "--set",
                                  "walls.upper.law.kind=coulomb", "--set", "walls.lower.law.kind=coulomb"});
  REQUIRE(f.code == 0);
  CHECK(contains(f.out, "preparation: compaction, at rest when E_kin < 1e-10 E_ref"));
  CHECK(contains(f.out, "); then the shear\n"));
  CHECK_FALSE(contains(f.out.substr(0, f.out.find("warnings:")), "bond"));  // (the warnings name ignored bond keys)

  // tribosim prepare: prepared.h5 and run.json only.
  const Result p = tribosim(dir, {"prepare", "cell.yaml", "-o", "prep", "-q"});
  INFO(p.err);
  REQUIRE(p.code == 0);
  CHECK(names_in(dir / "prep") == std::vector<std::string>{"prepared.h5", "run.json"});
  const std::string pj = run_json(dir / "prep");
  CHECK(json_raw(pj, "at_rest") == "true");
  CHECK(json_number(pj, "E_kin_J") < 1e-10 * json_number(pj, "E_ref_J"));
  const double height = json_number(pj, "height_after_m");
  CHECK(height < json_number(pj, "height_before_m"));
  {
    const h5::File f = h5::File::open_read(dir / "prep" / "prepared.h5");
    CHECK(f.attr_double("height") == height);
    CHECK(f.attr_double("width") == 0.3e-3);
    CHECK(f.open_dataset("x").read_doubles().size() == 52);
  }

  // A run that prepares, and a run from the prepared file (its preparation skipped): bit-identical.
  const Result a = tribosim(dir, {"run", "cell.yaml", "-o", "a", "-q", "--set", "output.prepared=true"});
  INFO(a.err);
  REQUIRE(a.code == 0);
  const Result b = tribosim(dir, {"run", "cell.yaml", "-o", "b", "-q", "--set", "packing.kind=file", "--set",
                                  "packing.file=prep/prepared.h5"});
  INFO(b.err);
  REQUIRE(b.code == 0);
  CHECK(contains(b.err, "preparation: skipped: the packing file is a prepared sample"));
  CHECK(read_text(dir / "a" / "series.csv") == read_text(dir / "b" / "series.csv"));
  CHECK(read_text(dir / "a" / "prepared.h5").size() > 0);
  for (const char* snap : {"snap_000000.h5", "snap_000002.h5"}) {
    const h5::File fa = h5::File::open_read(dir / "a" / snap), fb = h5::File::open_read(dir / "b" / snap);
    const std::string g = std::string(snap).substr(0, 11);
    for (const char* set : {"x", "y", "vx", "T", "beta_i"}) {
      INFO(snap << " " << set);
      CHECK(same_row(fa.open_group(g).open_dataset(set).read_doubles(), fb.open_group(g).open_dataset(set).read_doubles()));
    }
  }
  const std::string aj = run_json(dir / "a");
  CHECK(json_raw(aj, "status") == "\"completed\"");
  CHECK(json_raw(aj, "at_rest") == "true");
  CHECK(json_number(aj, "height_after_m") == height);

  // snap_000000 is the prepared, bonded state: at rest, the upper row at the prepared height, every
  // upper-wall disk bonded to the sample.
  const Snapshot s0 = read_snapshot(dir / "a", 0);
  CHECK(s0.t == 0.0);
  for (std::size_t d = 0; d < 52; ++d) CHECK(s0.vx[d] == 0.0);
  CHECK(s0.y[52 + 8] == Approx(height).margin(1e-15));
  const h5::File f0 = h5::File::open_read(dir / "a" / "snap_000000.h5");
  const h5::Group net = f0.open_group("snap_000000").open_group("contacts");
  const std::vector<std::int32_t> i = net.open_dataset("i").read_int32(), j = net.open_dataset("j").read_int32(),
                                  law = net.open_dataset("law").read_int32();
  std::vector<int> upper_bonds(8, 0);
  for (std::size_t k = 0; k < law.size(); ++k) {
    if (law[k] != 2) continue;
    for (const std::int32_t d : {i[k], j[k]}) {
      if (d >= 60) ++upper_bonds[static_cast<std::size_t>(d - 60)];
    }
  }
  // Every upper-wall disk within the bond distance (9.5 um) of a sample disk is bonded to it, and the row rests
  // on the sample: most of its disks are bonded (which ones depends on the compacted packing).
  const std::vector<double> r0 = f0.open_group("snap_000000").open_dataset("r").read_doubles();
  int bonded = 0;
  for (std::size_t k = 0; k < 8; ++k) {
    const std::size_t d = 60 + k;
    double gap = 1e300;
    for (std::size_t p = 0; p < 52; ++p) {
      const double L = 0.3e-3;
      const double dx = s0.x[p] - s0.x[d] - L * std::round((s0.x[p] - s0.x[d]) / L);
      gap = std::min(gap, std::hypot(dx, s0.y[p] - s0.y[d]) - r0[p] - r0[d]);
    }
    INFO("upper-wall disk " << k << ": nearest gap " << gap << " m");
    if (gap < 9.5e-6) CHECK(upper_bonds[k] >= 1);
    bonded += upper_bonds[k] >= 1 ? 1 : 0;
  }
  CHECK(bonded >= 6);

  // preparation.enabled=false: the shear starts from the packing as generated (no "preparation" in run.json).
  const Result raw = tribosim(dir, {"run", "cell.yaml", "-o", "raw", "-q", "--set", "preparation.enabled=false"});
  REQUIRE(raw.code == 0);
  CHECK_FALSE(contains(run_json(dir / "raw"), "\"preparation\""));
  CHECK(read_snapshot(dir / "raw", 0).y[52 + 8] == Approx(0.3e-3).margin(1e-15));

  // A preparation that cannot come to rest in time stops with exit 3 and says so in run.json.
  const Result late = tribosim(dir, {"run", "cell.yaml", "-o", "late", "-q", "--set", "preparation.max_time=5 us"});
  CHECK(late.code == 3);
  CHECK(contains(late.err, "the preparation did not come to rest within preparation.max_time"));
  CHECK(json_raw(run_json(dir / "late"), "status") == "\"preparation_failed\"");
  CHECK(names_in(dir / "late") == std::vector<std::string>{"run.json"});
  // prepare on a deck without a preparation section is a usage error that writes nothing.
  const Result none = tribosim(dir, {"prepare", source_dir + "/tests/io/lattice_good.yaml", "-o", "none"});
  CHECK(none.code == 2);
  CHECK_FALSE(fs::exists(dir / "none"));
}
