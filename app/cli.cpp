// The tribosim command line (CLI11): run, prepare, check, sweep, schema, --version.
#include "app/cli.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "core/stop.hpp"
#include "io/columns.hpp"
#include "io/deck.hpp"
#include "io/describe.hpp"
#include "io/run.hpp"
#include "io/schema.hpp"
#include "io/sweep.hpp"
#include "tribo/version.hpp"

namespace tribo::app {
namespace {

using io::exit_bad_input;
using io::exit_interrupted;
using io::exit_ok;
using io::RunOptions;

extern "C" void on_stop_signal(int sig) { core::stop_request.store(sig); }

// SIGINT, SIGTERM, SIGHUP and SIGUSR1 raise core::stop_request for the whole process (installed by main before the deck is
// read): the packing generator, the preparation and the run loop stop cleanly at their next check.
void install_stop_signals() {
  core::stop_request.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGUSR1}) sigaction(sig, &sa, nullptr);
  // A file-size limit (ulimit -f) makes write(2) fail with EFBIG, reported like a full disk, instead of
  // killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  // A closed stderr (`| head`, a dead `tee`) makes a message's write fail with EPIPE instead of killing the
  // run at its next progress line: the run goes on and ends as it would (its files are the record).
  std::signal(SIGPIPE, SIG_IGN);
}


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

// Prints the warnings and errors of `e` (at most max_printed_errors of each, then how many more) and a last
// line: how many errors in `what`, and `consequence`.
void print_errors(const io::DeckErrors& e, const std::string& what, const char* consequence) {
  for (std::size_t k = 0; k < e.warnings.size() && k < max_printed_errors; ++k)
    std::fprintf(stderr, "%s (warning)\n", e.warnings[k].str().c_str());
  for (std::size_t k = 0; k < e.errors.size() && k < max_printed_errors; ++k)
    std::fprintf(stderr, "%s\n", e.errors[k].str().c_str());
  if (e.errors.size() > max_printed_errors)
    std::fprintf(stderr, "tribosim: ... and %zu more errors\n", e.errors.size() - max_printed_errors);
  std::fprintf(stderr, "tribosim: %zu error%s in %s; %s\n", e.errors.size(), e.errors.size() == 1 ? "" : "s",
               what.c_str(), consequence);
}

// Loads a deck, printing every warning; on errors prints them all and returns false.
// The --set overrides with every relative path of a path key (packing.file, walls.*.file) made absolute
// from the working directory: a path typed on the command line means the file where it was typed (the
// deck's own paths stay relative to the deck's folder). Quoted as a YAML single-quoted scalar.
std::vector<std::string> absolute_paths(const std::vector<std::string>& sets) {
  std::vector<std::string> out;
  for (const std::string& s : sets) {
    const std::size_t eq = s.find('=');
    const io::KeySpec* spec = eq == std::string::npos ? nullptr : io::find_key(s.substr(0, eq));
    const std::string v = eq == std::string::npos ? std::string() : s.substr(eq + 1);
    if (spec == nullptr || spec->type != io::Type::path || v.empty() || v.front() == '\'' || v.front() == '"' ||
        std::filesystem::path(v).is_absolute()) {
      out.push_back(s);
      continue;
    }
    std::string quoted = "'";
    for (const char c : std::filesystem::absolute(v).lexically_normal().string()) {
      quoted += c;
      if (c == '\'') quoted += c;
    }
    quoted += '\'';
    out.push_back(s.substr(0, eq + 1) + quoted);
  }
  return out;
}

bool load(const std::string& deck, const std::vector<std::string>& sets, io::RunConfig& config,
          const io::LoadOptions& options = {}) {
  try {
    config = io::load_deck(deck, absolute_paths(sets), options);
  } catch (const io::DeckErrors& e) {
    print_errors(e, deck, "nothing was run");
    return false;
  }
  for (const auto& w : config.warnings) std::fprintf(stderr, "%s (warning)\n", w.str().c_str());
  return true;
}

// The default output folder's suffix for --set overrides, so that runs of one deck with different
// overrides do not overwrite each other: "_<key>=<value>" each, the key's last name (its whole path when
// two overrides share it), the value as in a sweep's folder names (io::name_part).
std::string override_suffix(const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, std::string>> kv;
  for (const std::string& s : sets) {
    const std::size_t eq = s.find('=');
    if (eq == std::string::npos) continue;
    kv.emplace_back(s.substr(0, eq), s.substr(eq + 1));
  }
  const auto leaf = [](const std::string& key) { return key.substr(key.rfind('.') + 1); };
  std::string out;
  for (const auto& [key, value] : kv) {
    const bool shared = std::count_if(kv.begin(), kv.end(), [&](const auto& o) { return leaf(o.first) == leaf(key); }) > 1;
    out += "_" + (shared ? key : leaf(key)) + "=" + io::name_part(value);
  }
  return out;
}

// tribosim sweep: expands a sweep file into its run folders and says what each point is.
int expand(const std::string& file, const std::string& out_dir) {
  try {
    io::Sweep sweep = io::read_sweep(file);
    if (!out_dir.empty()) sweep.output = out_dir;
    // (the count, before the work: each point's deck is validated in full before anything is written)
    std::fprintf(stderr, "tribosim: %zu points (limits.points %zu); validating every point's deck\n",
                 sweep.points.size(), sweep.max_points);
    const io::ExpandResult r = io::expand_sweep(sweep);
    int created = 0, finished = 0;
    for (std::size_t i = 0; i < sweep.points.size(); ++i) {
      const io::PointState s = r.state[i];
      created += s == io::PointState::created;
      finished += s == io::PointState::finished;
      std::printf("%-10s %s\n", s == io::PointState::created ? "new" : s == io::PointState::finished ? "finished" : "kept",
                  (sweep.output / sweep.points[i].name).c_str());
    }
    for (const std::string& name : r.stale)
      std::fprintf(stderr, "tribosim: %s is not a point of this sweep (left as it is)\n", (sweep.output / name).c_str());
    std::printf("%zu points in %s: %d new, %d finished, %zu to run (points.list; scripts/campaign run %s)\n",
                sweep.points.size(), sweep.output.c_str(), created, finished, sweep.points.size() - static_cast<std::size_t>(finished),
                sweep.output.c_str());
    return exit_ok;
  } catch (const io::DeckErrors& e) {
    print_errors(e, "the sweep " + file, "nothing was written");
    return exit_bad_input;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "tribosim: %s; the sweep %s was not fully written\n", e.what(), file.c_str());
    return exit_bad_input;
  } catch (const core::Interrupted& e) {
    // (a stop while a point's random packing is generated, or between two points' validations: before
    // anything is written)
    std::fprintf(stderr, "tribosim: %s; nothing was written\n", e.what());
    return exit_interrupted;
  }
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
  double progress_interval = 0.0;
  const char* progress_help = "Seconds between progress lines (default: 1 on a terminal, 60 in a log file)";
  run->add_option("--progress-interval", progress_interval, progress_help)->check(CLI::Range(0.01, 1e6));
  bool overwrite = false;
  run->add_flag("--overwrite", overwrite,
                "Replace the outputs of another run in the output directory (removed first; without it such a "
                "directory is refused)");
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
  prepare->add_option("--progress-interval", progress_interval, progress_help)->check(CLI::Range(0.01, 1e6));
  prepare->add_flag("--overwrite", overwrite, "Replace the outputs of an earlier run in the output directory");
  prepare->add_option("--threads", threads, threads_help)->check(CLI::Range(1, 256));

  CLI::App* check = app.add_subcommand("check", "Validate a deck and print the resolved scene without running");
  check->add_option("deck", deck, "The YAML deck")->required();
  check->add_option("--set", sets, "Override a deck key: --set key.path=value (repeatable)");
  std::int64_t probe_steps = 0;
  check->add_option("--probe", probe_steps,
                    "Also time the preparation and the first STEPS steps in memory (writing nothing) and print "
                    "the projected wall time of the whole run")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{100000000}));
  check->add_option("--threads", threads, threads_help)->check(CLI::Range(1, 256));
  bool relax_packing = false;
  check->add_flag("--relax", relax_packing,
                  "Also relax a random packing as a run does (seconds on the paper's cell), which proves its area "
                  "fraction reachable; without it the packing is described as placed (--probe relaxes it too)");

  std::string sweep_file;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Expand a sweep file (a base deck and its axes) into one run folder per point, each with its deck");
  sweep->add_option("sweep", sweep_file, "The sweep file (YAML: base, axes, set, output)")->required();
  sweep->add_option("-o,--output", out_dir, "The campaign folder (default: the sweep's output, else results/<sweep name>)");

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
  if (sweep->parsed()) return expand(sweep_file, out_dir);
  io::RunConfig config;
  try {
    // (check relaxes a random packing only when asked, or to probe the run)
    io::LoadOptions options;
    options.relax_packing = !check->parsed() || relax_packing || probe_steps > 0;
    if (!load(deck, sets, config, options)) return exit_bad_input;
  } catch (const core::Interrupted& e) {
    std::fprintf(stderr, "tribosim: %s; nothing was written\n", e.what());
    return exit_interrupted;
  }
  if (const int sig = core::stop_request.load(); sig != 0) {
    std::fprintf(stderr, "tribosim: interrupted by signal %d while reading the deck; nothing was written\n", sig);
    return exit_interrupted;
  }
  if (check->parsed()) {
    std::cout << io::describe_scene(config) << std::flush;
    if (probe_steps == 0) return exit_ok;
    RunOptions options;
    options.progress = false;
    core::Team team(threads > 0 ? threads : core::Team::hardware_threads());
    options.team = &team;
    return io::probe_deck(config, probe_steps, options);
  }
  RunOptions options;
  options.prepare_only = prepare->parsed();
  if (options.prepare_only && !config.preparation) {
    // (a deck whose packing is a prepared sample has its preparation skipped: say that, not "no section")
    const bool prepared_file = std::any_of(config.warnings.begin(), config.warnings.end(), [](const io::DeckError& w) {
      return w.key == "preparation" && w.message.find("prepared sample") != std::string::npos;
    });
    std::fprintf(stderr, "tribosim: %s %s: nothing to prepare; nothing was run\n", deck.c_str(),
                 prepared_file ? "starts from a prepared sample (its packing file)" : "has no preparation section");
    return exit_bad_input;
  }
  const std::string stem = std::filesystem::path(deck).stem().string() + (options.prepare_only ? "-prepared" : "") +
                           override_suffix(sets);
  options.out_dir = out_dir.empty() ? std::filesystem::path("results") / stem : std::filesystem::path(out_dir);
  if (out_dir.empty() && restart_dir.empty() && !sets.empty()) {
    std::fprintf(stderr, "tribosim: results in %s\n", options.out_dir.c_str());
  }
  if (!restart_dir.empty()) {
    // (the same folder however spelt: out1, out1/, ./out1)
    const auto same_folder = [](const std::string& a, const std::string& b) {
      std::error_code ec;
      const auto norm = [&](const std::string& p) {
        std::filesystem::path q = std::filesystem::weakly_canonical(std::filesystem::absolute(p), ec);
        return (ec ? std::filesystem::absolute(p) : q).lexically_normal().string();
      };
      std::string x = norm(a), y = norm(b);
      while (x.size() > 1 && x.back() == '/') x.pop_back();
      while (y.size() > 1 && y.back() == '/') y.pop_back();
      return x == y;
    };
    if (overwrite) {
      std::fprintf(stderr, "tribosim: --restart continues the run in %s, --overwrite would remove it: give one of "
                           "them; nothing was run\n", restart_dir.c_str());
      return exit_bad_input;
    }
    if (!out_dir.empty() && !same_folder(out_dir, restart_dir)) {
      std::fprintf(stderr, "tribosim: --restart %s continues that directory; -o %s names another; nothing was run\n",
                   restart_dir.c_str(), out_dir.c_str());
      return exit_bad_input;
    }
    options.out_dir = restart_dir;
    options.restart = true;
  }
  options.command_line = joined_command_line(argc, argv);
  options.progress = !quiet;
  options.progress_interval = progress_interval;
  options.overwrite = overwrite;
  core::Team team(threads > 0 ? threads : core::Team::hardware_threads());
  options.team = &team;
  return io::run_deck(config, options);
}

}  // namespace tribo::app
