// The shipped static thermal validation holds its claim: decks/validation/plate-square.yaml (6241 disks,
// bottom row held at 1000 K, adiabatic elsewhere, mechanics off) against the exact 1D slab solution
// (docs/model.md §6), within 1 K at 0.75 and 2.25 mm from the heated row at 0.05, 0.1, 0.2 and 0.5 s.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "io/h5.hpp"
#include "support/cli.hpp"

using namespace cli_test;
namespace fs = std::filesystem;
namespace h5 = tribo::io::h5;

namespace {

// Dirichlet T_s at y = 0, adiabatic at y = L, T_0 at t = 0 (the series converges fast for t > 0).
double slab(double y, double t, double L, double alpha, double T0, double Ts) {
  double sum = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const double l = (2 * n + 1) * std::numbers::pi / (2 * L);
    sum += 4.0 / ((2 * n + 1) * std::numbers::pi) * std::sin(l * y) * std::exp(-alpha * l * l * t);
  }
  return Ts + (T0 - Ts) * sum;
}

}  // namespace

TEST_CASE("plate: the square stack is within 1 K of the exact slab at 0.75 and 2.25 mm", "[thermal][plate]") {
  const fs::path dir = fresh_dir("plate_square");
  const fs::path out = dir / "out";
  const Result r = tribosim(dir, {"run", source_dir + "/decks/validation/plate-square.yaml", "-o", out.string(), "-q"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const double radius = 0.019e-3, y_ref = radius;  // the heated row's centre line (the Dirichlet line)
  const double L = 157 * radius;                   // to the adiabatic top, half a spacing above the top row
  const double alpha = 10.0 / (1750.0 * 1500.0);   // k / (rho c), Table 1
  // snapshots every 25 ms: indices 2, 4, 8, 20 are 0.05, 0.1, 0.2, 0.5 s
  for (const int index : {2, 4, 8, 20}) {
    char name[32];
    std::snprintf(name, sizeof name, "snap_%06d", index);
    const h5::File file = h5::File::open_read(out / (std::string(name) + ".h5"));
    const h5::Group g = file.open_group(name);
    const double t = g.attr_double("t");
    const std::vector<double> y = g.open_dataset("y").read_doubles();
    const std::vector<double> T = g.open_dataset("T").read_doubles();
    for (const double probe : {0.75e-3, 2.25e-3}) {
      // the row whose centre is within a radius of the probe height: one lattice row of 79 disks
      double sum = 0.0;
      int n = 0;
      for (std::size_t k = 0; k < T.size(); ++k) {
        if (std::abs(y[k] - y_ref - probe) <= radius) {
          sum += T[k];
          ++n;
        }
      }
      REQUIRE(n == 79);
      const double row_y = 2 * radius * std::round(probe / (2 * radius));  // that row's height above y_ref
      const double exact = slab(row_y, t, L, alpha, 300.0, 1000.0);
      INFO("t = " << t << " s, probe " << probe * 1e3 << " mm: network " << sum / n << " K, exact " << exact << " K");
      CHECK(std::abs(sum / n - exact) < 1.0);
    }
  }
}
