// The tribosim command line (CLI11): run, check, schema, --version.
#include "app/cli.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app/run.hpp"
#include "io/deck.hpp"
#include "io/describe.hpp"
#include "tribo/version.hpp"

namespace tribo::app {
namespace {

std::string joined_command_line(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) {
    if (k > 0) s += ' ';
    s += argv[k];
  }
  return s;
}

// Loads a deck, printing every warning; on errors prints them all and returns false.
bool load(const std::string& deck, const std::vector<std::string>& sets, io::RunConfig& config) {
  try {
    config = io::load_deck(deck, sets);
  } catch (const io::DeckErrors& e) {
    for (const auto& w : e.warnings) std::fprintf(stderr, "%s (warning)\n", w.str().c_str());
    for (const auto& err : e.errors) std::fprintf(stderr, "%s\n", err.str().c_str());
    std::fprintf(stderr, "tribosim: %zu error%s in %s; nothing was run\n", e.errors.size(),
                 e.errors.size() == 1 ? "" : "s", deck.c_str());
    return false;
  }
  for (const auto& w : config.warnings) std::fprintf(stderr, "%s (warning)\n", w.str().c_str());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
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

  CLI::App* prepare = app.add_subcommand(
      "prepare", "Run only the deck's preparation and write the prepared sample to OUTDIR/prepared.h5");
  prepare->add_option("deck", deck, "The YAML deck (with a preparation section)")->required();
  prepare->add_option("-o,--output", out_dir, "Output directory (default: results/<deck name>-prepared)");
  prepare->add_option("--set", sets, "Override a deck key: --set key.path=value (repeatable)");
  prepare->add_flag("-q,--quiet", quiet, "No progress line");

  CLI::App* check = app.add_subcommand("check", "Validate a deck and print the resolved scene without running");
  check->add_option("deck", deck, "The YAML deck")->required();
  check->add_option("--set", sets, "Override a deck key: --set key.path=value (repeatable)");

  bool markdown = false;
  CLI::App* schema = app.add_subcommand("schema", "Print every deck key with unit, default, range and doc");
  schema->add_flag("--markdown", markdown, "As markdown (the text of docs/deck.md)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? exit_ok : exit_bad_input;
  }

  if (schema->parsed()) {
    std::cout << (markdown ? io::schema_markdown() : io::schema_text());
    return exit_ok;
  }
  io::RunConfig config;
  if (!load(deck, sets, config)) return exit_bad_input;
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
  options.command_line = joined_command_line(argc, argv);
  options.progress = !quiet;
  try {
    return run_deck(config, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tribosim: error: %s\n", e.what());
    return exit_bad_input;
  }
}

}  // namespace tribo::app
