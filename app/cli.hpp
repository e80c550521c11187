// The tribosim command line: `run`, `check`, `schema`, `--version` (CLI11).
#pragma once

namespace tribo::app {

// Exit codes (documented in README.md).
inline constexpr int exit_ok = 0;
inline constexpr int exit_bad_input = 2;       // bad deck or usage
inline constexpr int exit_numerical = 3;       // numerical failure: NaN, runaway, solver cap as error
inline constexpr int exit_restart = 75;        // EX_TEMPFAIL: stopped on request (a signal), checkpoint written: restart me
inline constexpr int exit_output = 74;         // EX_IOERR: an output could not be written (full disk, directory gone)
inline constexpr int exit_interrupted = 130;   // a signal before the run started (deck, packing): nothing written

int main(int argc, char** argv);

}  // namespace tribo::app
