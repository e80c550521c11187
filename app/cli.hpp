// The tribosim command line: `run`, `check`, `schema`, `--version` (CLI11).
#pragma once

namespace tribo::app {

int main(int argc, char** argv);

}  // namespace tribo::app
