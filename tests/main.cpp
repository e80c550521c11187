// Test runner: Catch2's main with floating-point traps on (invalid, divide-by-zero, overflow).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "fp_traps.hpp"

int main(int argc, char* argv[]) {
  tribo::test::enable_fp_traps();
  return Catch::Session().run(argc, argv);
}
