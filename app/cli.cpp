// The tribosim command line (CLI11): run, check, schema, --version.
#include "app/cli.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app/run.hpp"
#include "core/stop.hpp"
#include "io/columns.hpp"
#include "io/deck.hpp"
#include "io/describe.hpp"
#include "tribo/version.hpp"

namespace tribo::app {
namespace {

// The command line as a shell would read it back: each argument quoted when it needs to be, so that
// run.json's command can be pasted ("--set" "time.duration=2 ms" keeps its space).
std::string joined_command_line(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) {
    const std::string_view a = argv[k];
    if (k > 0) s += ' ';
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                         "0123456789_-+=.,/:@%^") == std::string_view::npos;
    if (plain) {
      s += a;
      continue;
    }
    s += '\'';
    for (const char c : a) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
    s += '\'';
  }
  return s;
}

// At most this many errors are printed; the rest are counted.
constexpr std::size_t max_printed_errors = 50;

// Loads a deck, printing every warning; on errors prints them all and returns false.
bool load(const std::string& deck, const std::vector<std::string>& sets, io::RunConfig& config) {
  try {
    config = io::load_deck(deck, sets);
  } catch (const io::DeckErrors& e) {
    for (std::size_t k = 0; k < e.warnings.size() && k < max_printed_errors; ++k)
      std::fprintf(stderr, "%s (warning)\n", e.warnings[k].str().c_str());
    for (std::size_t k = 0; k < e.errors.size() && k < max_printed_errors; ++k)
      std::fprintf(stderr, "%s\n", e.errors[k].str().c_str());
    if (e.errors.size() > max_printed_errors)
      std::fprintf(stderr, "tribosim: ... and %zu more errors\n", e.errors.size() - max_printed_errors);
    std::fprintf(stderr, "tribosim: %zu error%s in %s; nothing was run\n", e.errors.size(),
                 e.errors.size() == 1 ? "" : "s", deck.c_str());
    return false;
  }
  for (const auto& w : config.warnings) std::fprintf(stderr, "%s (warning)\n", w.str().c_str());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  install_stop_signals();
  CLI::App app{"tribosim: NSCD thermo-mechanical DEM of dry sliding contacts"};
  app.set_version_flag("--version", std::string("tribosim ") + tribo::version);
  app.require_subcommand(1);

  std::string deck, out_dir;
  std::vector<std::string> sets;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "Run a deck");
  run->add_option("deck", deck, "The YAML deck")->required();
  run->add_option("-o,--output", out_dir, "Output directory (default: results/<deck name>)");
  run->add_option("--set", sets, "Override a deck key: --set key.path=value (repeatable)");
  run->add_flag("-q,--quiet", quiet, "No progress line");
  int threads = 0;
  const std::string threads_help = "Threads the NLGS solver splits over (default: the machine's " +
                                   std::to_string(core::Team::hardware_threads()) +
                                   "); the results are the same for any number";
  run->add_option("--threads", threads, threads_help)->check(CLI::Range(1, 256));
  std::string restart_dir;
  run->add_option("--restart", restart_dir,
                  "Continue the run in this output directory from its newest checkpoint (checkpoint.h5); "
                  "--set time.duration=... extends a completed run");

  CLI::App* prepare = app.add_subcommand(
      "prepare", "Run only the deck's preparation and write the prepared sample to OUTDIR/prepared.h5");
  prepare->add_option("deck", deck, "The YAML deck (with a preparation section)")->required();
  prepare->add_option("-o,--output", out_dir, "Output directory (default: results/<deck name>-prepared)");
  prepare->add_option("--set", sets, "Override a deck key: --set key.path=value (repeatable)");
  prepare->add_flag("-q,--quiet", quiet, "No progress line");
  prepare->add_option("--threads", threads, threads_help)->check(CLI::Range(1, 256));

  CLI::App* check = app.add_subcommand("check", "Validate a deck and print the resolved scene without running");
  check->add_option("deck", deck, "The YAML deck")->required();
  check->add_option("--set", sets, "Override a deck key: --set key.path=value (repeatable)");

  bool markdown = false;
  CLI::App* schema = app.add_subcommand("schema", "Print every deck key with unit, default, range and doc");
  schema->add_flag("--markdown", markdown, "As markdown (the text of docs/deck.md)");
  bool series_columns = false;
  schema->add_flag("--series", series_columns, "The time-series columns instead, as markdown (docs/series.md)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? exit_ok : exit_bad_input;
  }

  if (schema->parsed()) {
    std::cout << (series_columns ? io::columns_markdown() : markdown ? io::schema_markdown() : io::schema_text());
    return exit_ok;
  }
  io::RunConfig config;
  try {
    if (!load(deck, sets, config)) return exit_bad_input;
  } catch (const core::Interrupted& e) {
    std::fprintf(stderr, "tribosim: %s; nothing was written\n", e.what());
    return exit_interrupted;
  }
  if (const int sig = core::stop_request.load(); sig != 0) {
    std::fprintf(stderr, "tribosim: interrupted by signal %d while reading the deck; nothing was written\n", sig);
    return exit_interrupted;
  }
  if (check->parsed()) {
    std::cout << io::describe_scene(config);
    return exit_ok;
  }
  RunOptions options;
  options.prepare_only = prepare->parsed();
  if (options.prepare_only && !config.preparation) {
    std::fprintf(stderr, "tribosim: %s has no preparation section: nothing to prepare; nothing was run\n", deck.c_str());
    return exit_bad_input;
  }
  const std::string stem = std::filesystem::path(deck).stem().string() + (options.prepare_only ? "-prepared" : "");
  options.out_dir = out_dir.empty() ? std::filesystem::path("results") / stem : std::filesystem::path(out_dir);
  if (!restart_dir.empty()) {
    if (!out_dir.empty() && std::filesystem::path(out_dir) != std::filesystem::path(restart_dir)) {
      std::fprintf(stderr, "tribosim: --restart %s continues that directory; -o %s names another; nothing was run\n",
                   restart_dir.c_str(), out_dir.c_str());
      return exit_bad_input;
    }
    options.out_dir = restart_dir;
    options.restart = true;
  }
  options.command_line = joined_command_line(argc, argv);
  options.progress = !quiet;
  core::Team team(threads > 0 ? threads : core::Team::hardware_threads());
  options.team = &team;
  return run_deck(config, options);
}

}  // namespace tribo::app
