// The stress decks (decks/stress/*.yaml: cell-small with one parameter pushed far) hold their claims,
// shortened: they run without NaN, their energy balance closes to round-off with E_regap in it
// (docs/model.md §8), and the numerical share of the balance, energy_error, stays below the deck's own
// checks.energy_error and above what the deck's stiffness or step makes it (so the term is really there).
// And checks.on_energy_error = stop stops a run at the row that crosses, with exit 3, keeping the state of
// the row before.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "support/cli.hpp"

using namespace cli_test;
namespace fs = std::filesystem;

namespace {

struct StressCase {
  const char* deck;
  const char* duration;  // shortened
  double error_min;      // energy_error at its worst: at least this (the step's numerical energy is seen) ...
  double error_max;      // ... and at most this (below the deck's checks.energy_error)
};

// The worst energy_error measured on these shortened runs (native build, 2026-12-18): fast 0.24 %,
// high-pressure 0.06 %, large-step 9.0 %, low-pressure 0.69 %, stiff-czm 11.4 %, strong-cohesion 0.24 %.
const StressCase cases[] = {
    {"fast", "10 us", 5e-4, 0.01},
    {"high-pressure", "3 us", 1e-4, 0.01},
    {"large-step", "10 us", 0.03, 0.12},
    {"low-pressure", "10 us", 1e-3, 0.03},
    {"stiff-czm", "10 us", 0.05, 0.15},
    {"strong-cohesion", "10 us", 5e-4, 0.01},
};

double max_abs(const Csv& csv, const std::string& name) {
  const std::size_t c = column(csv, name);
  double m = 0.0;
  for (const auto& row : csv.rows) m = std::max(m, std::abs(row[c]));
  return m;
}

}  // namespace

TEST_CASE("stress decks: shortened, they run, their energy balance closes and its numerical share is in bounds",
          "[stress][energy]") {
  for (const StressCase& s : cases) {
    SECTION(s.deck) {
      const fs::path dir = fresh_dir(std::string("stress_") + s.deck);
      const fs::path out = dir / "out";
      const Result r = tribosim(dir, {"run", source_dir + "/decks/stress/" + s.deck + ".yaml", "-o", out.string(), "-q",
                                      "--set", std::string("time.duration=") + s.duration});
      INFO(s.deck << ": " << r.err);
      REQUIRE(r.code == 0);
      CHECK_FALSE(contains(r.err, "energy_error"));  // the deck's own checks.energy_error was not crossed
      const Csv csv = read_csv(out / "series.csv");
      REQUIRE(csv.rows.size() > 10);
      for (const auto& row : csv.rows) {
        for (double x : row) REQUIRE_FALSE(std::isinf(x));
      }
      const double residual = max_abs(csv, "energy_residual"), error = max_abs(csv, "energy_error");
      INFO("worst energy_residual " << residual << ", worst energy_error " << error);
      CHECK(residual < 1e-12);
      CHECK(error > s.error_min);
      CHECK(error < s.error_max);
    }
  }
}

TEST_CASE("checks: on_energy_error = stop ends the run at the row above the bound, exit 3, the row before's state saved",
          "[stress][energy][cli]") {
  const fs::path dir = fresh_dir("energy_stop");
  const fs::path out = dir / "out";
  // stiff-czm's energy_error passes 5 % in its first microseconds (measured: at 1.3 us, a row every 0.1 us).
  const Result r = tribosim(dir, {"run", source_dir + "/decks/stress/stiff-czm.yaml", "-o", out.string(), "-q",
                                  "--set", "checks.energy_error=0.05", "--set", "checks.on_energy_error=stop"});
  INFO(r.err);
  REQUIRE(r.code == 3);
  CHECK(contains(r.err, "is above checks.energy_error 0.05; the last good state (step "));
  const std::string json = run_json(out);
  CHECK(contains(json, "\"status\": \"numerical_failure\""));
  check_no_temporaries(out);
  // The series ends with the row that crossed; the rows before are below the bound.
  const Csv csv = read_csv(out / "series.csv");
  const std::size_t e = column(csv, "energy_error"), t = column(csv, "t");
  REQUIRE(csv.rows.size() >= 3);
  CHECK(csv.rows.back()[e] > 0.05);
  for (std::size_t k = 0; k + 1 < csv.rows.size(); ++k) CHECK(csv.rows[k][e] <= 0.05);
  // The last snapshot is the state of the row before (a snapshot every 1000 steps, so the stop's is the second).
  const Snapshot last = read_snapshot(out, 1);
  CHECK(last.t == Approx(csv.rows[csv.rows.size() - 2][t]).epsilon(1e-12));
  CHECK(last.t < csv.rows.back()[t]);

  // warn (the default) warns once and runs to the end.
  const fs::path out_w = dir / "warn";
  const Result w = tribosim(dir, {"run", source_dir + "/decks/stress/stiff-czm.yaml", "-o", out_w.string(), "-q",
                                  "--set", "checks.energy_error=0.05", "--set", "time.duration=5 us"});
  INFO(w.err);
  REQUIRE(w.code == 0);
  CHECK(contains(w.err, "warning: step "));
  CHECK(contains(run_json(out_w), "is above checks.energy_error 0.05"));
}

TEST_CASE("checks: energy_error needs a time series", "[energy][deck]") {
  const fs::path dir = fresh_dir("energy_needs_series");
  const fs::path deck = dir / "deck.yaml";
  std::string text = read_text(source_dir + "/decks/stress/stiff-czm.yaml");
  const std::size_t at = text.find("output:");
  REQUIRE(at != std::string::npos);
  text = text.substr(0, at) + "checks:\n  energy_error: 0.1\n";
  {
    std::ofstream f(deck);
    f << text;
  }
  const Result r = tribosim(dir, {"check", deck.string()});
  CHECK(r.code == 2);
  CHECK(contains(r.err, "checks.energy_error"));
  CHECK(contains(r.err, "needs output.series"));
}
