// The tribosim command line (CLI11).
#include "app/cli.hpp"

#include <CLI/CLI.hpp>

#include "tribo/version.hpp"

namespace tribo::app {

int main(int argc, char** argv) {
  CLI::App app{"tribosim: NSCD thermo-mechanical DEM of dry sliding contacts"};
  app.set_version_flag("--version", std::string("tribosim ") + tribo::version);
  app.require_subcommand(0, 1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? exit_ok : exit_bad_input;
  }
  return exit_ok;
}

}  // namespace tribo::app
