// The paper's cell geometry for benchmarks: 6360 disks (mean radius 0.019 mm) in 3 mm x 3 mm between two
// rough walls, upper wall pressed at P, lower wall sliding at V; loaded for a few hundred steps.
#pragma once

#include "core/assemble.hpp"
#include "core/packing.hpp"
#include "core/step.hpp"

namespace tribo::bench {

struct Cell {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
};

// The paper's laws (docs/model.md §4.3, Table 1): CZM sample-sample and sample-upper wall, cohesive law on the
// moving lower wall, gamma = 0.038 N.
inline void paper_laws(core::SceneInput& in) {
  core::Law czm;
  czm.kind = core::LawKind::czm;
  czm.C_n = czm.C_t = 1e14;
  czm.w = 100.0;
  czm.gamma = 0.038;
  czm.d_w = 0.005 * 0.019e-3;
  czm.bond_distance = 0.01 * 0.019e-3;
  core::Law cohesive;
  cohesive.kind = core::LawKind::cohesive;
  cohesive.gamma = 0.038;
  cohesive.d_w = czm.d_w;
  in.sample_law = czm;
  in.walls[0].law = cohesive;
  in.walls[1].law = czm;
}

// mu: friction of every law (0 is the paper's sample); warm: steps run before returning; czm: the paper's
// laws instead (mu ignored).
inline void make_cell(Cell& cell, double mu, int warm, int count = 6360, double size = 3e-3, bool czm = false,
                      double bond_theta = 0.5) {
  const double r = 0.019e-3, P = 10e6, V = 1.0, Lz = 1e-3;
  const int n_wall = static_cast<int>(std::lround(size / (2 * r)));
  core::SceneInput in;
  in.spatial_order = true;
  core::RandomPackingParams p;
  p.count = count;
  p.r_mean = r;
  p.r_spread = 0.2;
  p.width = size;
  p.y_min = r;
  p.y_max = size - r;
  p.seed = 1;
  core::DiskSet lower = core::wall_row(n_wall, r, size, 0.0);
  core::DiskSet upper = core::wall_row(n_wall, r, size, size);
  core::DiskSet obstacles = lower;
  obstacles.x.insert(obstacles.x.end(), upper.x.begin(), upper.x.end());
  obstacles.y.insert(obstacles.y.end(), upper.y.begin(), upper.y.end());
  obstacles.r.insert(obstacles.r.end(), upper.r.begin(), upper.r.end());
  in.particles = core::dense_random_packing(p, obstacles);
  core::WallInput lw{"lower", lower, {}, 0.0, 0.0, {}};
  lw.dof[0] = {core::DofMode::velocity, V};
  core::WallInput uw{"upper", upper, {}, 0.0, 0.0, {}};
  uw.dof[1] = {core::DofMode::force, -P * size * Lz};
  lw.law.mu = uw.law.mu = in.sample_law.mu = mu;
  in.walls = {lw, uw};
  if (czm) paper_laws(in);
  in.depth = Lz;
  in.period_x = size;
  in.h = 1e-8;
  in.bond_theta = bond_theta;
  in.solver.tol = 1.666e-4;
  in.solver.max_sweeps = 2000;
  core::assemble(in, cell.scene, cell.state);
  for (int k = 0; k < warm; ++k) core::step(cell.scene, cell.state, cell.ws);
}

}  // namespace tribo::bench
