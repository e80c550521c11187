// Tests of the packings: square lattice, wall rows, and dense random packings (overlaps, band, determinism).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <stdexcept>

#include "core/packing.hpp"

namespace {

using tribo::core::DiskSet;
using tribo::core::PackingReport;
using tribo::core::RandomPackingParams;

constexpr double mm = 1.0e-3;  // m

// FNV-1a over the bits of x, y, r: a fingerprint of a packing.
std::uint64_t hash_disks(const DiskSet& d) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (const double v : {d.x[i], d.y[i], d.r[i]}) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
  }
  return h;
}

// Both wall rows of a cell of the given width and height: disks of radius r_w on y = 0 and y = height.
DiskSet two_walls(int count, double r_w, double width, double height) {
  DiskSet w = tribo::core::wall_row(count, r_w, width, 0.0);
  const DiskSet top = tribo::core::wall_row(count, r_w, width, height);
  w.x.insert(w.x.end(), top.x.begin(), top.x.end());
  w.y.insert(w.y.end(), top.y.begin(), top.y.end());
  w.r.insert(w.r.end(), top.r.begin(), top.r.end());
  return w;
}

// Largest overlap / smaller radius of disk-disk pairs (and disk-obstacle pairs), brute force, minimum
// image in x when a period is given (0: none).
double brute_max_overlap(const DiskSet& d, const DiskSet& obstacles, double period) {
  auto image = [period](double dx) {
    if (period <= 0.0) return dx;
    if (dx > 0.5 * period) return dx - period;
    if (dx < -0.5 * period) return dx + period;
    return dx;
  };
  double worst = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (std::size_t j = i + 1; j < d.size(); ++j) {
      const double dist = std::hypot(image(d.x[j] - d.x[i]), d.y[j] - d.y[i]);
      worst = std::max(worst, (d.r[i] + d.r[j] - dist) / std::min(d.r[i], d.r[j]));
    }
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      const double dist = std::hypot(image(obstacles.x[k] - d.x[i]), obstacles.y[k] - d.y[i]);
      worst = std::max(worst, (d.r[i] + obstacles.r[k] - dist) / std::min(d.r[i], obstacles.r[k]));
    }
  }
  return worst;
}

// The small cell of the tests: 300 disks, 0.6 mm wide, radii of the paper's law, rough walls of 16 disks.
// Its height is chosen for the paper cell's density (about 0.82; 300 disks in 0.6 mm x 0.6 mm would
// need an area fraction above 1).
constexpr double small_width = 0.6 * mm;    // m
constexpr double small_height = 0.74 * mm;  // m
constexpr double r_wall = 0.019 * mm;       // m

RandomPackingParams small_params(std::uint64_t seed) {
  RandomPackingParams p;
  p.count = 300;
  p.r_mean = 0.019 * mm;
  p.r_spread = 0.2;
  p.width = small_width;
  p.y_min = r_wall;
  p.y_max = small_height - r_wall;
  p.periodic_x = true;
  p.seed = seed;
  return p;
}

}  // namespace

TEST_CASE("square_lattice: count, pitch and touching neighbours", "[packing]") {
  const int nx = 13, ny = 7;
  const double r = 0.019 * mm, x0 = 0.3 * mm, y0 = 0.1 * mm;  // m
  const DiskSet d = tribo::core::square_lattice(nx, ny, r, x0, y0);
  REQUIRE(d.size() == static_cast<std::size_t>(nx * ny));
  REQUIRE(d.x.size() == d.size());
  REQUIRE(d.y.size() == d.size());

  // "Relative" means relative to the largest coordinate: the centres themselves are rounded to it.
  const double scale = std::max(x0 + 2.0 * r * (nx - 1), y0 + 2.0 * r * (ny - 1));  // m
  const double tol = 1.0e-15 * scale;                                               // m
  CHECK(d.x[0] == x0);
  CHECK(d.y[0] == y0);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const auto k = static_cast<std::size_t>(j * nx + i);
      CHECK(d.r[k] == r);
      if (i > 0) CHECK(std::abs(d.x[k] - d.x[k - 1] - 2.0 * r) <= tol);
      if (j > 0) CHECK(std::abs(d.y[k] - d.y[k - static_cast<std::size_t>(nx)] - 2.0 * r) <= tol);
    }
  }

  // Smallest gap over all pairs, brute force: exactly 0 up to round-off.
  double min_gap = 1.0;  // m
  for (std::size_t a = 0; a < d.size(); ++a) {
    for (std::size_t b = a + 1; b < d.size(); ++b) {
      min_gap = std::min(min_gap, std::hypot(d.x[b] - d.x[a], d.y[b] - d.y[a]) - d.r[a] - d.r[b]);
    }
  }
  CHECK(std::abs(min_gap) <= tol);
  CHECK_THROWS_AS(tribo::core::square_lattice(2, 2, 0.0, 0.0, 0.0), std::invalid_argument);
}

TEST_CASE("wall_row: spacing and periodic closure", "[packing]") {
  const int count = 79;
  const double r = 0.019 * mm, length = 3.0 * mm, y0 = 3.0 * mm;  // m
  const DiskSet w = tribo::core::wall_row(count, r, length, y0);
  REQUIRE(w.size() == static_cast<std::size_t>(count));
  const double spacing = length / count;  // m
  const double tol = 1.0e-15 * length;    // m
  CHECK(std::abs(w.x[0] - 0.5 * spacing) <= tol);
  for (std::size_t k = 0; k < w.size(); ++k) {
    CHECK(w.y[k] == y0);
    CHECK(w.r[k] == r);
    CHECK(w.x[k] >= 0.0);
    CHECK(w.x[k] < length);
    if (k > 0) CHECK(std::abs(w.x[k] - w.x[k - 1] - spacing) <= tol);
  }
  // Across the period the last disk is followed by the first at the same spacing.
  CHECK(std::abs(w.x[0] + length - w.x[w.size() - 1] - spacing) <= tol);
  CHECK_THROWS_AS(tribo::core::wall_row(0, r, length, y0), std::invalid_argument);
}

TEST_CASE("dense_random_packing: no overlap, inside the band, area fraction", "[packing]") {
  const RandomPackingParams p = small_params(7);
  const DiskSet walls = two_walls(16, r_wall, small_width, small_height);
  PackingReport report;
  const DiskSet d = tribo::core::dense_random_packing(p, walls, &report);
  REQUIRE(d.size() == 300);
  REQUIRE(d.x.size() == 300);
  REQUIRE(d.y.size() == 300);

  // Radii follow the law, centres lie in the period and in the band, exactly.
  double area = 0.0;  // m^2
  for (std::size_t i = 0; i < d.size(); ++i) {
    CHECK(d.r[i] >= p.r_mean * (1.0 - p.r_spread));
    CHECK(d.r[i] <= p.r_mean * (1.0 + p.r_spread));
    CHECK(d.x[i] >= 0.0);
    CHECK(d.x[i] < p.width);
    CHECK(d.y[i] >= p.y_min + d.r[i]);
    CHECK(d.y[i] <= p.y_max - d.r[i]);
    area += std::numbers::pi * d.r[i] * d.r[i];
  }

  // Overlaps, all pairs and the walls' disks, minimum image: at most max_overlap, as reported.
  const double worst = brute_max_overlap(d, walls, p.width);
  CHECK(worst <= p.max_overlap);
  CHECK(report.max_overlap <= p.max_overlap);
  CHECK(report.max_overlap == Approx(worst).epsilon(1.0e-9));
  CHECK(report.iterations > 0);

  // Area fraction = sum(pi r^2) / (width (y_max - y_min)), dense like the paper's cell.
  const double fraction = area / (p.width * (p.y_max - p.y_min));
  CHECK(report.area_fraction == Approx(fraction).epsilon(1.0e-12));
  CHECK(report.area_fraction > 0.80);

  // Output order: rows of one mean diameter from y_min, each by increasing x.
  for (std::size_t k = 1; k < d.size(); ++k) {
    const double row_a = std::floor((d.y[k - 1] - p.y_min) / (2.0 * p.r_mean));
    const double row_b = std::floor((d.y[k] - p.y_min) / (2.0 * p.r_mean));
    CHECK((row_a < row_b || (row_a == row_b && d.x[k - 1] < d.x[k])));
  }
}

TEST_CASE("dense_random_packing: deterministic for a seed", "[packing]") {
  const DiskSet walls = two_walls(16, r_wall, small_width, small_height);
  const DiskSet a = tribo::core::dense_random_packing(small_params(11), walls);
  const DiskSet b = tribo::core::dense_random_packing(small_params(11), walls);
  const DiskSet c = tribo::core::dense_random_packing(small_params(12), walls);
  REQUIRE(a.size() == b.size());
  CHECK(std::memcmp(a.x.data(), b.x.data(), a.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(a.y.data(), b.y.data(), a.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(a.r.data(), b.r.data(), a.size() * sizeof(double)) == 0);
  CHECK(hash_disks(a) == hash_disks(b));
  CHECK(hash_disks(a) != hash_disks(c));
  CHECK(a.r != c.r);
  CHECK(a.x != c.x);
}

TEST_CASE("dense_random_packing: same bits in every build", "[packing]") {
  // The fingerprint of seed 11 was recorded from a Release (-O3) build; a Debug build with sanitizers
  // must give the same bits (no library distributions, fixed summation order, no contraction into FMA).
  const DiskSet walls = two_walls(16, r_wall, small_width, small_height);
  const DiskSet a = tribo::core::dense_random_packing(small_params(11), walls);
  CHECK(hash_disks(a) == 0x24e28b7caf0ce749ull);
}

TEST_CASE("dense_random_packing: not periodic, side walls at x = 0 and x = width", "[packing]") {
  RandomPackingParams p = small_params(3);
  p.periodic_x = false;
  p.count = 280;
  PackingReport report;
  const DiskSet d = tribo::core::dense_random_packing(p, DiskSet{}, &report);
  REQUIRE(d.size() == 280);
  for (std::size_t i = 0; i < d.size(); ++i) {
    CHECK(d.x[i] >= d.r[i]);
    CHECK(d.x[i] <= p.width - d.r[i]);
    CHECK(d.y[i] >= p.y_min + d.r[i]);
    CHECK(d.y[i] <= p.y_max - d.r[i]);
  }
  CHECK(brute_max_overlap(d, DiskSet{}, 0.0) <= p.max_overlap);
  CHECK(report.area_fraction > 0.75);
}

TEST_CASE("dense_random_packing: nesting into the hollows of the wall rows", "[packing]") {
  // The wall rows are the only limit: centres between the lines, disks against the wall disks.
  RandomPackingParams p = small_params(5);
  p.nest_in_obstacles = true;
  const DiskSet walls = two_walls(16, r_wall, small_width, small_height);
  PackingReport report;
  const DiskSet d = tribo::core::dense_random_packing(p, walls, &report);
  REQUIRE(d.size() == 300);
  int nested = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    CHECK(d.y[i] >= p.y_min);
    CHECK(d.y[i] <= p.y_max);
    if (d.y[i] < p.y_min + d.r[i] || d.y[i] > p.y_max - d.r[i]) ++nested;
  }
  CHECK(nested > 5);
  CHECK(brute_max_overlap(d, walls, p.width) <= p.max_overlap);
  CHECK(report.max_overlap <= p.max_overlap);
}

TEST_CASE("dense_random_packing: too high a fraction throws", "[packing]") {
  // Same 300 disks in a band giving an area fraction of about 0.9: above random jamming (about 0.84).
  RandomPackingParams p = small_params(7);
  const double area = 300 * std::numbers::pi * p.r_mean * p.r_mean * (1.0 + p.r_spread * p.r_spread / 3.0);
  p.y_max = p.y_min + area / (0.9 * p.width);
  const DiskSet walls = two_walls(16, r_wall, small_width, p.y_max + r_wall);
  bool thrown = false;
  try {
    tribo::core::dense_random_packing(p, walls);
  } catch (const std::runtime_error& e) {
    thrown = true;
    CHECK_THAT(e.what(), Catch::Contains("too high") && Catch::Contains("jammed"));
  }
  CHECK(thrown);

  // An iteration cap too small to relax says so.
  RandomPackingParams capped = small_params(7);
  capped.max_iterations = 20;
  capped.attempts = 1;
  CHECK_THROWS_WITH(tribo::core::dense_random_packing(capped, DiskSet{}), Catch::Contains("max_iterations"));

  // Above the hexagonal maximum it throws before relaxing.
  p.y_max = p.y_min + area / (0.95 * p.width);
  CHECK_THROWS_WITH(tribo::core::dense_random_packing(p, DiskSet{}), Catch::Contains("hexagonal"));
}

TEST_CASE("dense_random_packing: inconsistent parameters are refused", "[packing]") {
  const DiskSet none;
  RandomPackingParams p = small_params(1);
  p.r_spread = 1.0;
  CHECK_THROWS_AS(tribo::core::dense_random_packing(p, none), std::invalid_argument);
  p = small_params(1);
  p.count = 0;
  CHECK_THROWS_AS(tribo::core::dense_random_packing(p, none), std::invalid_argument);
  p = small_params(1);
  p.y_max = p.y_min + p.r_mean;
  CHECK_THROWS_AS(tribo::core::dense_random_packing(p, none), std::invalid_argument);
  p = small_params(1);
  p.count = 2;
  p.width = 0.05 * mm;  // narrower than twice the neighbour cut-off
  CHECK_THROWS_AS(tribo::core::dense_random_packing(p, none), std::invalid_argument);
}
