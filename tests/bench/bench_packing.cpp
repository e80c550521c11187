// Benchmarks of the packings: the paper's dense random cell of 6360 disks (time, area fraction, work).
#include <benchmark/benchmark.h>

#include <cstdint>

#include "core/packing.hpp"

namespace {

using tribo::core::DiskSet;
using tribo::core::PackingReport;
using tribo::core::RandomPackingParams;

constexpr double mm = 1.0e-3;  // m

// The paper's cell (docs/model.md §6): 3 mm x 3 mm, rough walls of 79 disks of 0.019 mm at y = 0 and y = 3 mm,
// `count` disks of mean radius 0.019 mm, radii uniform within +/- 20 %, periodic in x.
struct Cell {
  RandomPackingParams params;
  DiskSet walls;
};

Cell paper_cell(int count, double size, int wall_disks, std::uint64_t seed) {
  const double r_wall = 0.019 * mm;  // m
  Cell c;
  c.params.count = count;
  c.params.r_mean = 0.019 * mm;
  c.params.r_spread = 0.2;
  c.params.width = size;
  c.params.y_min = r_wall;
  c.params.y_max = size - r_wall;
  c.params.periodic_x = true;
  c.params.seed = seed;
  c.walls = tribo::core::wall_row(wall_disks, r_wall, size, 0.0);
  const DiskSet top = tribo::core::wall_row(wall_disks, r_wall, size, size);
  c.walls.x.insert(c.walls.x.end(), top.x.begin(), top.x.end());
  c.walls.y.insert(c.walls.y.end(), top.y.begin(), top.y.end());
  c.walls.r.insert(c.walls.r.end(), top.r.begin(), top.r.end());
  return c;
}

// One packing per iteration; the counters say what was reached.
void run(benchmark::State& state, const Cell& cell) {
  PackingReport report;
  for (auto _ : state) {
    DiskSet d = tribo::core::dense_random_packing(cell.params, cell.walls, &report);
    benchmark::DoNotOptimize(d.x.data());
    benchmark::ClobberMemory();
  }
  state.counters["disks"] = cell.params.count;
  state.counters["area_fraction"] = report.area_fraction;
  state.counters["max_overlap"] = report.max_overlap;
  state.counters["fire_iterations"] = report.iterations;
}

// The paper's cell, one seed per run (the argument).
void BM_dense_random_packing_6360(benchmark::State& state) {
  run(state, paper_cell(6360, 3.0 * mm, 79, static_cast<std::uint64_t>(state.range(0))));
}
BENCHMARK(BM_dense_random_packing_6360)->DenseRange(1, 4)->Iterations(1)->Unit(benchmark::kMillisecond);

// A cell 25 times smaller at the same density (0.6 mm x 0.6 mm, 241 disks), for quick profiling.
void BM_dense_random_packing_241(benchmark::State& state) {
  run(state, paper_cell(241, 0.6 * mm, 16, static_cast<std::uint64_t>(state.range(0))));
}
BENCHMARK(BM_dense_random_packing_241)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
