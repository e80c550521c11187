// Sweeps and campaigns: `tribosim sweep` expands a sweep file into run folders whose decks are the base deck
// with the point's overrides (the same scene as base + --set), errors are located in the sweep file, a
// re-expansion keeps what exists, and scripts/campaign runs the points through GNU parallel, redoing only
// what is not finished, and collects them into campaign.csv.
#include <catch2/catch.hpp>

#include <sys/file.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <thread>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/deck.hpp"
#include "io/sweep.hpp"
#include "support/cli.hpp"

using namespace cli_test;
namespace fs = std::filesystem;

namespace {

fs::path write_sweep(const fs::path& dir, const std::string& text, const std::string& name = "sweep.yaml") {
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// A sweep of cell-small: (P, V) zipped, crossed with gamma; short enough to run in the suite.
std::string small_sweep(const std::string& duration = "0.01 ms") {
  return "base: " + source_dir + "/decks/paper/cell-small.yaml\n" +
         "set: {time.duration: " + duration + "}\n"
         "axes:\n"
         "  - P: {key: walls.upper.y.pressure, values: [5 MPa, 10 MPa]}\n"
         "    V: {key: walls.lower.x.velocity, values: [2 m/s, 1 m/s]}\n"
         "  - gamma: {key: cohesion.gamma, values: [0 N, 3.8e-2 N]}\n";
}

std::vector<std::string> sweep_errors(const fs::path& file) {
  std::vector<std::string> out;
  try {
    const tribo::io::Sweep s = tribo::io::read_sweep(file.string());
    tribo::io::expand_sweep(s);
  } catch (const tribo::io::DeckErrors& e) {
    for (const auto& x : e.errors) out.push_back(x.str());
  }
  return out;
}

int shell(const std::string& command) {
  const int status = std::system(("bash -c " + quoted(command)).c_str());
  return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("sweep: points are the product of the axes, zipped within one, named by their values", "[sweep]") {
  const fs::path dir = fresh_dir("sweep_points");
  const tribo::io::Sweep s = tribo::io::read_sweep(write_sweep(dir, small_sweep()).string());
  REQUIRE(s.points.size() == 4);
  CHECK(s.points[0].name == "P=5MPa_V=2m-s_gamma=0N");
  CHECK(s.points[1].name == "P=5MPa_V=2m-s_gamma=3.8e-2N");
  CHECK(s.points[2].name == "P=10MPa_V=1m-s_gamma=0N");
  CHECK(s.points[3].name == "P=10MPa_V=1m-s_gamma=3.8e-2N");
  CHECK(s.points[3].overrides == std::vector<std::string>{"time.duration=0.01 ms", "walls.upper.y.pressure=10 MPa",
                                                          "walls.lower.x.velocity=1 m/s", "cohesion.gamma=3.8e-2 N"});
  CHECK(s.output == fs::path("results") / "sweep");
  CHECK(tribo::io::name_part("0.1 mJ/mm^2") == "0.1mJ-mm-2");
}

TEST_CASE("sweep: a point's deck is the base deck with its overrides, and reads back to the same scene", "[sweep]") {
  const fs::path dir = fresh_dir("sweep_decks");
  tribo::io::Sweep s = tribo::io::read_sweep(write_sweep(dir, small_sweep()).string());
  s.output = dir / "campaign";
  const tribo::io::ExpandResult r = tribo::io::expand_sweep(s);
  REQUIRE(r.state.size() == 4);
  for (const auto st : r.state) CHECK(st == tribo::io::PointState::created);
  // (relative to the campaign folder: the campaign works from any working directory)
  CHECK(read_text(dir / "campaign/points.list") ==
        "P=5MPa_V=2m-s_gamma=0N\nP=5MPa_V=2m-s_gamma=3.8e-2N\nP=10MPa_V=1m-s_gamma=0N\nP=10MPa_V=1m-s_gamma=3.8e-2N\n");
  CHECK(lines_of(read_text(dir / "campaign/points.csv"))[2] == "P=5MPa_V=2m-s_gamma=3.8e-2N,\"5 MPa\",\"2 m/s\",\"3.8e-2 N\"");
  const fs::path point = dir / "campaign/P=5MPa_V=2m-s_gamma=3.8e-2N";
  const tribo::io::RunConfig written = tribo::io::load_deck((point / "deck.yaml").string(), {});
  const tribo::io::RunConfig direct = tribo::io::load_deck(source_dir + "/decks/paper/cell-small.yaml", s.points[1].overrides);
  CHECK(written.scene.n_steps == 1000);
  CHECK(written.scene.laws.size() == direct.scene.laws.size());
  for (std::size_t l = 0; l < written.scene.laws.size(); ++l) CHECK(written.scene.laws[l].gamma == direct.scene.laws[l].gamma);
  CHECK(written.scene.laws[0].gamma == 0.038);
  CHECK(written.scene.walls[1].dof[1].value == direct.scene.walls[1].dof[1].value);
  CHECK(written.scene.walls[0].dof[0].value == 2.0);
  CHECK(written.state.x == direct.state.x);  // same packing, same preparation input
  // Re-expanding keeps every point as it is; a point whose folder holds another deck is refused.
  std::ofstream(point / "run.json") << "{\"status\": \"completed\"}\n";
  const tribo::io::ExpandResult again = tribo::io::expand_sweep(s);
  CHECK(again.state[0] == tribo::io::PointState::unchanged);
  CHECK(again.state[1] == tribo::io::PointState::finished);
  std::ofstream(dir / "campaign/P=10MPa_V=1m-s_gamma=0N/deck.yaml", std::ios::app) << "# edited\n";
  try {
    tribo::io::expand_sweep(s);
    FAIL("an edited point's deck was overwritten");
  } catch (const tribo::io::DeckErrors& e) {
    REQUIRE(e.errors.size() == 1);
    CHECK(contains(e.errors[0].str(), "point P=10MPa_V=1m-s_gamma=0N: "));
    CHECK(contains(e.errors[0].str(), "holds another deck"));
  }
}

TEST_CASE("sweep: errors name the sweep file, line and column, and the point", "[sweep]") {
  const fs::path dir = fresh_dir("sweep_errors");
  // an unknown deck key in `set`, a value of the wrong dimension on an axis, a zip of unequal lengths
  const std::string text = "base: " + source_dir + "/decks/paper/cell-small.yaml\n" +
                           "set: {time.durtion: 1 ms}\n"
                           "axes:\n"
                           "  - V: {key: walls.lower.x.velocity, values: [1 m/s, 2 MPa]}\n";
  const fs::path file = write_sweep(dir, text);
  const auto errors = sweep_errors(file);
  REQUIRE(errors.size() == 2);  // the error of `set` once, not once a point
  CHECK(contains(errors[0], file.string() + ":2:21: time.durtion: unknown key 'durtion'; did you mean 'duration'?"));
  CHECK(contains(errors.back(), file.string() + ":4:54: walls.lower.x.velocity: point V=2MPa: expected a velocity (m/s), got a pressure (Pa)"));
  const fs::path zip_file = write_sweep(dir, "base: x.yaml\naxes:\n  - a: {key: time.h, values: [1 s, 2 s]}\n"
                                             "    b: {key: time.theta, values: [0.5]}\n", "zip.yaml");
  CHECK(sweep_errors(zip_file) == std::vector<std::string>{zip_file.string() +
                                        ":4:34: axes[0].b.values: 1 values; the other parameters of this axis "
                                        "(zipped) have 2"});
  // and the command line says so, exits 2, and writes nothing
  const Result r = tribosim(dir, {"sweep", file.string(), "-o", (dir / "out").string()});
  CHECK(r.code == 2);
  CHECK(contains(r.err, "nothing was written"));
  CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("sweep: values are one line each, the point count is checked and bounded, points.csv is CSV",
          "[sweep]") {
  const fs::path dir = fresh_dir("sweep_hostile");
  const std::string base = "base: " + source_dir + "/decks/paper/cell-small.yaml\n";
  // A value with a newline would write a line of its own into every point's deck (gravity here): refused,
  // as a flow scalar and as a block scalar.
  const fs::path newline = write_sweep(dir, base + "set: {title: \"a\\ngravity: {y: -1e9 m/s^2}\\n#\"}\n"
                                                   "axes:\n  - gamma: {key: cohesion.gamma, values: [0 N]}\n", "newline.yaml");
  const auto e1 = sweep_errors(newline);
  REQUIRE(e1.size() == 1);
  CHECK(contains(e1[0], newline.string() + ":2:14: set.title: holds a control character"));
  const fs::path block = write_sweep(dir, base + "set:\n  title: |\n    two\n    lines\n"
                                                 "axes:\n  - gamma: {key: cohesion.gamma, values: [0 N]}\n", "block.yaml");
  const auto e2 = sweep_errors(block);
  REQUIRE(e2.size() == 1);
  CHECK(contains(e2[0], "set.title: holds a control character"));
  // 8 axes of 300 values are more than 2^64 points; 4 of 1000 are 1e12: both refused at once, in numbers.
  auto axes = [&](int n_axes, int n_values) {
    std::string text = base + "axes:\n";
    for (int a = 0; a < n_axes; ++a) {
      text += "  - p";
      text += std::to_string(a);
      text += ": {key: k";
      text += std::to_string(a);
      text += ", values: [";
      for (int v = 0; v < n_values; ++v) {
        if (v > 0) text += ',';
        text += std::to_string(v);
      }
      text += "]}\n";
    }
    return text;
  };
  const auto e3 = sweep_errors(write_sweep(dir, axes(8, 300), "overflow.yaml"));
  REQUIRE(e3.size() == 1);
  CHECK(contains(e3[0], "axes: 300 x 300 x 300 x 300 x 300 x 300 x 300 x 300 values make more than 2^64 points, "
                        "more than limits.points (10000)"));
  const auto e4 = sweep_errors(write_sweep(dir, axes(4, 1000), "huge.yaml"));
  REQUIRE(e4.size() == 1);
  CHECK(contains(e4[0], "1000 x 1000 x 1000 x 1000 values make 1000000000000 points, more than limits.points (10000)"));
  // The bound is the sweep's to raise or lower.
  const auto e5 = sweep_errors(write_sweep(dir, small_sweep() + "limits: {points: 3}\n", "three.yaml"));
  REQUIRE(e5.size() == 1);
  CHECK(contains(e5[0], "2 x 2 values make 4 points, more than limits.points (3)"));
  CHECK(sweep_errors(write_sweep(dir, small_sweep() + "limits: {points: 4}\n", "four.yaml")).empty());
  // A value with a quote is one CSV field (its quote doubled).
  const fs::path quote = write_sweep(dir, base + "set: {time.duration: 1 us}\n"
                                               "axes:\n  - t: {key: title, values: ['say \"hi\"', plain]}\n", "quote.yaml");
  const Result r = tribosim(dir, {"sweep", quote.string(), "-o", (dir / "q").string()});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(lines_of(read_text(dir / "q/points.csv"))[1] == "t=say-hi-,\"say \"\"hi\"\"\"");
}

TEST_CASE("sweep: points that share the packing keys share its generation, bit for bit", "[sweep]") {
  // A fresh generation and a reused one are the same disks.
  const std::string cell_small = source_dir + "/decks/paper/cell-small.yaml";
  const tribo::io::RunConfig a = tribo::io::load_deck(cell_small, {});
  tribo::io::load_deck(quickstart, {});  // another packing: the next load of cell-small generates it again
  const std::int64_t before_fresh = tribo::io::random_packings_generated();
  const tribo::io::RunConfig b = tribo::io::load_deck(cell_small, {});
  CHECK(tribo::io::random_packings_generated() == before_fresh + 1);
  const tribo::io::RunConfig c = tribo::io::load_deck(cell_small, {"walls.lower.x.velocity=2 m/s"});
  CHECK(tribo::io::random_packings_generated() == before_fresh + 1);  // reused
  CHECK(a.state.x == b.state.x);
  CHECK(b.state.x == c.state.x);
  CHECK(b.state.y == c.state.y);
  // 300 points that differ in the sliding velocity: validated in full, one packing generated.
  const fs::path dir = fresh_dir("sweep_shared_packing");
  std::string values;
  for (int k = 0; k < 300; ++k) values += (k ? ", " : "") + std::to_string(100 + k) + " cm/s";
  const fs::path file = write_sweep(dir, "base: " + cell_small + "\naxes:\n  - V: {key: walls.lower.x.velocity, values: [" +
                                             values + "]}\n");
  tribo::io::Sweep sweep = tribo::io::read_sweep(file.string());
  sweep.output = dir / "c";
  const std::int64_t before = tribo::io::random_packings_generated();
  const tribo::io::ExpandResult r = tribo::io::expand_sweep(sweep);
  CHECK(r.state.size() == 300);
  CHECK(tribo::io::random_packings_generated() - before <= 1);
  CHECK(lines_of(read_text(dir / "c/points.list")).size() == 300);
}

TEST_CASE("sweep: SIGINT while a point's packing is generated ends it cleanly (exit 130), nothing written",
          "[sweep][faults]") {
  const fs::path dir = fresh_dir("sweep_sigint");
  // 150,000 disks: the first point's validation generates them for tens of seconds.
  const fs::path file = write_sweep(dir, "base: " + quickstart + "\nset: {packing.count: 150000, packing.width: 15 mm, "
                                         "packing.height: 15 mm}\naxes:\n  - d: {key: time.duration, values: [1 us, 2 us]}\n");
  const Spawned p = spawn_tribosim(dir, {"sweep", file.string(), "-o", (dir / "c").string()});
  std::this_thread::sleep_for(std::chrono::seconds(2));
  kill(p.pid, SIGINT);
  CHECK(exit_code(p, 600) == 130);
  CHECK(contains(p.err(), "tribosim: interrupted by signal 2 while generating the random packing; nothing was written\n"));
  CHECK_FALSE(fs::exists(dir / "c"));
}

TEST_CASE("campaign: GNU parallel runs every point, a rerun redoes only the unfinished, collect gathers them",
          "[sweep][campaign]") {
  const fs::path dir = fresh_dir("campaign_parallel");
  const fs::path out = dir / "campaign";
  const Result r = tribosim(dir, {"sweep", write_sweep(dir, small_sweep()).string(), "-o", out.string()});
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, "4 points in " + out.string() + ": 4 new, 0 finished, 4 to run"));
  CHECK(contains(r.err, "tribosim: 4 points (limits.points 10000); validating every point's deck\n"));
  const std::string env = "TRIBOSIM=" + quoted(exe) + " ";
  const std::string campaign = quoted(source_dir + "/scripts/campaign");
  const std::string log = " > " + quoted((dir / "campaign.txt").string()) + " 2>&1";
  REQUIRE(shell(env + campaign + " run " + quoted(out.string()) + log) == 0);
  const std::string printed = read_text(dir / "campaign.txt");
  for (const char* p : {"P=5MPa_V=2m-s_gamma=0N", "P=5MPa_V=2m-s_gamma=3.8e-2N", "P=10MPa_V=1m-s_gamma=0N",
                        "P=10MPa_V=1m-s_gamma=3.8e-2N"}) {
    INFO(p);
    // each point's end as it comes, tagged with the point by GNU parallel
    CHECK(contains(printed, std::string(p) + "\tcampaign-point: completed at t = 1e-05 s, exit 0, "));
    CHECK(contains(read_text(out / p / "run.json"), "\"status\": \"completed\""));
    CHECK(read_csv(out / p / "series.csv").rows.size() == 101);  // t = 0, 0.1 us, ... 10 us (cell-small: a row every 0.1 us)
  }
  // one point lost its results: the rerun runs it alone (the others are finished and say so)
  const fs::path lost = out / "P=10MPa_V=1m-s_gamma=0N";
  fs::remove(lost / "run.json");
  const std::string series_before = read_text(out / "P=5MPa_V=2m-s_gamma=0N" / "series.csv");
  REQUIRE(shell(env + campaign + " run " + quoted(out.string()) + log) == 0);
  CHECK(contains(read_text(lost / "run.json"), "\"status\": \"completed\""));
  // two attempts, each a start line and the summary, the second with "no checkpoint: the run starts from the
  // beginning" between (a first start, into a folder with only its deck, has nothing to warn of)
  CHECK(lines_of(read_text(lost / "tribosim.log")).size() == 5);
  CHECK(contains(read_text(lost / "tribosim.log"), "warning: no checkpoint in "));
  CHECK(lines_of(read_text(out / "P=5MPa_V=2m-s_gamma=0N" / "tribosim.log")).size() == 2);
  CHECK_FALSE(contains(read_text(out / "P=5MPa_V=2m-s_gamma=0N" / "tribosim.log"), "warning"));
  CHECK(read_text(out / "P=5MPa_V=2m-s_gamma=0N" / "series.csv") == series_before);
  // campaign.csv: one row a point, with its parameters, eta and the paper's figures
  REQUIRE(shell(env + campaign + " collect " + quoted(out.string()) + log) == 0);
  const auto rows = lines_of(read_text(out / "campaign.csv"));
  REQUIRE(rows.size() == 5);
  CHECK(contains(rows[0], "point,P,V,gamma,P_MPa,V_m_s,gamma_N,eta,packing_seed,t_end_ms,mu_mean,mu_std,mu_forces,mu_window_ms,"
                  "mu_mean_2ms,beta_2ms,beta_final,H3c_h_2ms,H3c_h_end,I_mean,I_mean_2ms,slip_lw_mean,rides,"
                  "dT_max_final_K,T_uw_minus_T_lw_final_K,wall_time_s,status"));
  CHECK(contains(rows[2], "P=5MPa_V=2m-s_gamma=3.8e-2N,5 MPa,2 m/s,3.8e-2 N,5,2,0.038,"));
  // eta = gamma / (P d_mean L_z) = 0.038 / (5e6 * 3.8e-5 * 1e-3) = 0.2, d_mean the packing's (within 0.2 % of 2 r_mean)
  const std::string eta = rows[2].substr(rows[2].find(",0.038,") + 7);
  CHECK(std::stod(eta) == Approx(0.2).epsilon(0.002));
  CHECK(contains(rows[2], ",0.005-0.01,"));  // a run shorter than 4 ms: its second half
  CHECK(contains(rows[4], ",finished"));
  // wall_time_s is the point's whole cost: its preparation and its shear (run.json gives them apart)
  const auto fields = [](const std::string& line) {
    std::vector<std::string> f;
    std::istringstream in(line);
    for (std::string x; std::getline(in, x, ',');) f.push_back(x);
    return f;
  };
  const std::vector<std::string> header = fields(rows[0]), second = fields(rows[2]);
  const auto wall = std::find(header.begin(), header.end(), "wall_time_s");
  REQUIRE(wall != header.end());
  const std::string json = read_text(out / "P=5MPa_V=2m-s_gamma=3.8e-2N" / "run.json");
  const double prep = json_number(json.substr(json.find("\"preparation\": {")), "wall_time_s");
  const double shear = json_number(json, "wall_time_s");
  CHECK(prep > 0.0);
  CHECK(std::stod(second[static_cast<std::size_t>(wall - header.begin())]) == Approx(prep + shear).epsilon(1e-5));  // (written to 6 digits)
}

TEST_CASE("campaign: values and folder names are arguments, never shell text, and one campaign run at a time",
          "[sweep][campaign]") {
  // A campaign folder whose name holds a space and shell text, expanded and run from another folder.
  const fs::path dir = fresh_dir("campaign_hostile");
  const fs::path out = dir / "camp a$(touch HERE)";
  const fs::path elsewhere = dir / "elsewhere";
  fs::create_directories(elsewhere);
  const Result r = tribosim(dir, {"sweep", write_sweep(dir, small_sweep("2 us")).string(), "-o", out.string()});
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  const std::string env = "cd " + quoted(elsewhere.string()) + " && TRIBOSIM=" + quoted(exe) + " ";
  const std::string campaign = quoted(source_dir + "/scripts/campaign");
  const std::string log_file = (dir / "campaign.txt").string();
  const std::string log = " > " + quoted(log_file) + " 2>&1";
  auto no_shell_ran = [&] {
    for (const fs::path& p : {dir / "HERE", out / "HERE", elsewhere / "HERE", fs::current_path() / "HERE"}) {
      INFO(p);
      CHECK_FALSE(fs::exists(p));
    }
  };
  // A value with shell text is refused by tribosim at every point, as a value, and runs nothing.
  CHECK(shell(env + campaign + " run " + quoted(out.string()) + " --set 'time.duration=3us$(touch HERE)'" + log) != 0);
  no_shell_ran();
  CHECK(contains(read_text(out / "P=5MPa_V=2m-s_gamma=0N" / "tribosim.log"), "time.duration"));
  // The README's form: a value with a space is one argument; the points run to 4 us (41 rows, one every 0.1 us).
  REQUIRE(shell(env + campaign + " run " + quoted(out.string()) + " --set 'time.duration=4 us'" + log) == 0);
  for (const char* p : {"P=5MPa_V=2m-s_gamma=0N", "P=10MPa_V=1m-s_gamma=3.8e-2N"}) {
    INFO(p << "\n" << read_text(log_file));
    CHECK(contains(read_text(out / p / "run.json"), "\"status\": \"completed\""));
    CHECK(read_csv(out / p / "series.csv").rows.size() == 41);
  }
  // status, from another folder, sees them finished
  REQUIRE(shell(env + campaign + " status " + quoted(out.string()) + log) == 0);
  CHECK(contains(read_text(log_file), "campaign: 4 finished"));
  // A control character in a value is refused before anything runs.
  CHECK(shell(env + campaign + " run " + quoted(out.string()) + " --set $'title=a\\nb'" + log) != 0);
  CHECK(contains(read_text(log_file), "holds a control character; refused"));
  // The Slurm job script names no path of the campaign and quotes the values: run as a task would be (in
  // the folder, task 1; no Slurm needed for that), it extends point 1 to 5 us and runs no shell text.
  REQUIRE(shell(env + campaign + " slurm " + quoted(out.string()) +
                " --time 00:10:00 --no-submit --set 'time.duration=5 us'" + log) == 0);
  const std::string script = read_text(out / "slurm.sbatch");
  CHECK_FALSE(contains(script, out.string()));
  CHECK(contains(script, " 'time.duration=5 us' &"));
  CHECK(contains(read_text(log_file), "sbatch --chdir="));
  REQUIRE(shell("cd " + quoted(out.string()) + " && SLURM_ARRAY_TASK_ID=1 SLURM_CPUS_PER_TASK=1 TRIBOSIM=" +
                quoted(exe) + " bash slurm.sbatch" + log) == 0);
  CHECK(read_csv(out / "P=5MPa_V=2m-s_gamma=0N" / "series.csv").rows.size() == 51);
  CHECK(read_csv(out / "P=5MPa_V=2m-s_gamma=3.8e-2N" / "series.csv").rows.size() == 41);
  no_shell_ran();
  // While one campaign run holds the folder, a second stops at once and says so.
  const int fd = open((out / "campaign.lock").c_str(), O_RDWR | O_CREAT, 0644);
  REQUIRE(fd >= 0);
  REQUIRE(flock(fd, LOCK_EX | LOCK_NB) == 0);
  CHECK(shell(env + campaign + " run " + quoted(out.string()) + log) != 0);
  CHECK(contains(read_text(log_file), "another campaign run works on this folder"));
  close(fd);
  REQUIRE(shell(env + campaign + " run " + quoted(out.string()) + log) == 0);
  // The campaign folder is self-contained: moved, it is still finished, and collects, from another folder.
  const fs::path moved = dir / "moved campaign";
  fs::rename(out, moved);
  REQUIRE(shell(env + campaign + " status " + quoted(moved.string()) + log) == 0);
  CHECK(contains(read_text(log_file), "campaign: 4 finished"));
  REQUIRE(shell(env + campaign + " collect " + quoted(moved.string()) + log) == 0);
  const auto rows = lines_of(read_text(moved / "campaign.csv"));
  REQUIRE(rows.size() == 5);
  for (std::size_t k = 1; k < rows.size(); ++k) CHECK(contains(rows[k], ",finished"));
  REQUIRE(shell(env + campaign + " run " + quoted(moved.string()) + log) == 0);  // nothing left to run
  CHECK(read_csv(moved / "P=5MPa_V=2m-s_gamma=0N" / "series.csv").rows.size() == 51);
}

TEST_CASE("cli: check --probe times the first steps, projects the whole run and writes nothing", "[cli][sweep]") {
  const fs::path dir = fresh_dir("check_probe");
  const fs::path cwd = dir / "cwd";
  fs::create_directories(cwd);
  const Result r = tribosim(dir, {"check", quickstart, "--probe", "200", "--threads", "1"}, cwd);
  INFO(r.out << r.err);
  CHECK(r.code == 0);
  CHECK(contains(r.out, "\nprobe: 200 steps in "));
  CHECK(contains(r.out, " on 1 thread: "));
  // the projection is the probe's cost per step times the deck's 20,000 steps
  const std::size_t at = r.out.find(" s on 1 thread: ");
  REQUIRE(at != std::string::npos);
  const double probe_s = std::stod(r.out.substr(r.out.rfind(" in ", at) + 4));
  CHECK(probe_s > 0.0);
  CHECK(contains(r.out, "\nprojected wall time: "));
  CHECK(contains(r.out, " for 20000 steps and the preparation\n"));  // the quickstart has one
  CHECK(names_in(cwd).empty());
}

TEST_CASE("convergence: plan, campaign run and report, with the floor, each rung against its finest",
          "[sweep][campaign][convergence]") {
  // cell-small for 2 us: two base members (the sliding velocity moved by 1e-6), a finer time step, and a
  // thermal step 10 times coarser. The heat model is one-way coupled, so the thermal rung's mechanics are
  // the unperturbed member's to the last digit: its mu, beta and H_3c/h differ from the finest by exactly 0.
  const fs::path dir = fresh_dir("convergence");
  const fs::path out = dir / "study";
  const std::string env = "TRIBOSIM=" + quoted(exe) + " ";
  const std::string log = " >> " + quoted((dir / "log.txt").string()) + " 2>&1";
  const std::string plan = quoted(source_dir + "/scripts/convergence.py") + " plan " +
                           quoted(source_dir + "/decks/paper/cell-small.yaml") + " -o " + quoted(out.string()) +
                           " --duration '2 us' --members 2 --ladder 'time.h=5e-9 s,*1e-8 s'" +
                           " --ladder 'thermal.every=*100,1000'";
  const int planned = shell(env + plan + log);
  INFO(read_text(dir / "log.txt"));
  REQUIRE(planned == 0);
  CHECK(lines_of(read_text(out / "runs/points.list")).size() == 4);
  const int ran = shell(env + quoted(source_dir + "/scripts/campaign") + " run " + quoted((out / "runs").string()) +
                        " --jobs 2 --threads 1" + log);
  const int reported = shell(env + quoted(source_dir + "/scripts/convergence.py") + " report " + quoted(out.string()) + log);
  INFO(read_text(dir / "log.txt"));
  REQUIRE(ran == 0);
  REQUIRE(reported == 0);
  const std::string md = read_text(out / "convergence.md");
  INFO(md);
  CHECK(contains(md, "| **floor** (spread) | "));
  CHECK(contains(md, "| `time.h` = 5e-9 s (finest) | "));
  // at 2 us the trajectories have not parted yet (the floor is ~1e-7 in mu), so the step's error shows above it
  const std::size_t deck_row = md.find("| `time.h` = 1e-8 s (deck) | ");
  REQUIRE(deck_row != std::string::npos);
  CHECK(contains(md.substr(deck_row, md.find('\n', deck_row) - deck_row), "**!**"));
  CHECK(contains(md, "| `thermal.every` = 1000 | 0 ok | 0 ok | 0 ok | "));
  CHECK(fs::file_size(out / "convergence.png") > 10000);
  CHECK(fs::file_size(out / "convergence_history.png") > 10000);
}
