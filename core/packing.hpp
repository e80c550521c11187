// Disk packings: square lattices and dense random polydisperse packings between rough walls (docs/model.md §6).
#pragma once

#include <cstdint>
#include <vector>

namespace tribo::core {

// A set of disks: centres and radii, m.
struct DiskSet {
  std::vector<double> x, y, r;  // m
  std::size_t size() const { return r.size(); }
  bool operator==(const DiskSet&) const = default;
};

// nx x ny disks of radius r touching on a square grid of pitch 2r; the lower-left disk's centre at (x0, y0).
DiskSet square_lattice(int nx, int ny, double r, double x0, double y0);

// A straight rough wall: `count` disks of radius r, centres on y = y0, at x = (k + 1/2) * length / count.
// With a period `length` in x the row closes on itself.
DiskSet wall_row(int count, double r, double length, double y0);

// A generated rough wall row (docs/model.md §2): `count` disks at x = (k + 1/2) length / count, radii
// r (1 + r_spread u_k) and centres at y0 + y_spread v_k, u_k and v_k uniform in [-1, 1] from the seed
// (the package's own PRNG: the same row on every machine). Both spreads 0: exactly wall_row.
struct WallRowParams {
  int count = 0;
  double r = 0.0;          // m, mean radius
  double length = 0.0;     // m, the period (or span) the row covers
  double y0 = 0.0;         // m, the row's centre line
  double r_spread = 0.0;   // -, in [0, 1)
  double y_spread = 0.0;   // m, >= 0
  std::uint64_t seed = 1;
};
DiskSet wall_row(const WallRowParams& p);

// Glues into `wall` the particles whose centre lies within `depth` of the wall's base line y = line_y on
// the sample's side (side -1, a wall below the sample: y < line_y + depth; +1, above it: y > line_y - depth):
// a rough wall cut from the packing (docs/model.md §2). The particles left keep their order. Returns how many
// moved.
std::size_t glue_into_wall(DiskSet& particles, DiskSet& wall, double line_y, double depth, int side);

// The largest gap between neighbouring disks of a row along x (periodic with `period` > 0): the widest
// opening a sample disk could fall through, m (negative: every neighbour overlaps). 0 for fewer than 2 disks.
double widest_row_gap(const DiskSet& row, double period);

struct RandomPackingParams {
  int count = 0;                 // number of disks
  double r_mean = 0.0;           // m, mean radius
  double r_spread = 0.2;         // -, radii uniform in [r_mean (1 - s), r_mean (1 + s)]
  double width = 0.0;            // m, cell width in x (the period when periodic_x)
  double y_min = 0.0, y_max = 0.0; // m, disks lie between these lines (their tangents to obstacles)
  bool periodic_x = true;
  std::uint64_t seed = 1;        // same seed, same packing, on every machine
  double max_overlap = 1.0e-4;   // -, final overlaps at most this fraction of the smaller radius
  int max_iterations = 200000;   // relaxation iteration cap, per attempt
  int attempts = 3;              // random starts tried before a jammed packing is declared too dense
  bool nest_in_obstacles = false; // true: the lines bound the centres only (y_min <= y <= y_max), so disks
                                  // settle into the hollows of the obstacle rows (interlocking with walls)
  bool relax = true;              // false: the first start's random centres, not relaxed (overlapping); for
                                  // a description of the scene (`check`), not for a run
  bool operator==(const RandomPackingParams&) const = default;
};

struct PackingReport {
  double area_fraction = 0.0;    // -, sum of disk areas / (width (y_max - y_min))
  double max_overlap = 0.0;      // -, largest overlap / smaller radius left
  int iterations = 0;            // relaxation iterations used
};

// A dense random packing: radii drawn from the seed, centres placed uniformly at random, then relaxed with
// FIRE on the harmonic overlap energy (cell list, periodic in x) until no two disks (nor a disk and an
// obstacle) overlap by more than max_overlap of the smaller radius. Centres end inside the band exactly:
// y_min + r <= y <= y_max - r (y_min <= y <= y_max with nest_in_obstacles), r <= x <= width - r when not
// periodic, x in [0, width) when periodic. A start that jams is retried from new random centres.
// Obstacles (e.g. the wall rows) stay fixed. Output order: rows of height 2 r_mean from y_min upward, each
// row by increasing x (cache-friendly contact arrays). Bitwise deterministic for a seed (own PRNG, fixed
// summation order, no library distributions or transcendental functions).
// Without p.relax, the first start's centres as placed (the same radii and order rule; the report's
// iterations 0 and max_overlap what the placement left): what the area fraction, counts and memory of a
// scene need, in a few milliseconds instead of the relaxation's seconds.
// Throws std::runtime_error when the target cannot be reached (area fraction too high: the relaxation
// jams or hits max_iterations), std::invalid_argument for inconsistent parameters.
DiskSet dense_random_packing(const RandomPackingParams& p, const DiskSet& obstacles,
                             PackingReport* report = nullptr);

}  // namespace tribo::core
