// Small scenes in code for the physics tests: free disks with initial velocities, walls, laws.
#pragma once

#include <string>
#include <vector>

#include "core/assemble.hpp"

namespace tribo::test {

struct DiskSpec {
  double x, y, r;                    // m
  double vx = 0, vy = 0, omega = 0;  // m/s, rad/s
};

struct WallSpec {
  std::vector<DiskSpec> disks;              // wall disks in world coordinates at t = 0
  std::array<core::WallDof, 3> dof{};       // default: all velocity-driven at 0 (fixed)
  double mass = 0.0;                        // kg (0: from the disks)
  core::Law law{};
  std::string name;                         // "lower", "upper" for the measures and boundary domains
};

struct SceneSpec {
  std::vector<DiskSpec> particles;
  std::vector<WallSpec> walls;
  core::Law sample_law{};
  double rho = 1000.0;       // kg/m^3
  double depth = 1.0e-3;     // m
  double gx = 0.0, gy = 0.0; // m/s^2
  double h = 1.0e-4;         // s
  double theta = 0.5;
  double bond_theta = 0.5;   // theta of the CZM bond springs
  double period_x = 0.0;     // m
  double alert = -1.0;       // m (negative: default)
  double skin = -1.0;        // m (negative: default)
  core::SolverSettings solver{};
};

inline core::DiskSet disk_set(const std::vector<DiskSpec>& disks) {
  core::DiskSet s;
  for (const DiskSpec& d : disks) {
    s.x.push_back(d.x);
    s.y.push_back(d.y);
    s.r.push_back(d.r);
  }
  return s;
}

inline void build(const SceneSpec& spec, core::Scene& scene, core::State& state) {
  core::SceneInput in;
  in.particles = disk_set(spec.particles);
  for (const WallSpec& w : spec.walls) {
    core::WallInput wi;
    wi.name = w.name;
    wi.disks = disk_set(w.disks);
    wi.dof = w.dof;
    wi.mass = w.mass;
    wi.law = w.law;
    in.walls.push_back(wi);
  }
  in.sample_law = spec.sample_law;
  in.material.rho = spec.rho;
  in.depth = spec.depth;
  in.gravity_x = spec.gx;
  in.gravity_y = spec.gy;
  in.h = spec.h;
  in.theta = spec.theta;
  in.bond_theta = spec.bond_theta;
  in.period_x = spec.period_x;
  in.alert = spec.alert;
  in.skin = spec.skin;
  in.solver = spec.solver;
  core::assemble(in, scene, state);
  for (std::size_t i = 0; i < spec.particles.size(); ++i) {
    state.v[i] = {spec.particles[i].vx, spec.particles[i].vy, spec.particles[i].omega};
  }
}

// The paper's cohesive-zone law (Table 1: C_n = C_t = 1e14 Pa/m, w = 100 J/m^2, b = 0), bonding pairs
// closer than 1 nm at t = 0.
inline core::Law paper_czm() {
  core::Law law;
  law.kind = core::LawKind::czm;
  law.C_n = 1e14;
  law.C_t = 1e14;
  law.w = 100.0;
  law.bond_distance = 1e-9;
  return law;
}

// A square lattice of cols x rows touching particles of radius r between a lower wall row at y = 0 and
// an upper one at y = (2 rows + 2) r (walls[0], walls[1]; fixed until the caller drives them), periodic
// in x, every pair under `law`.
inline void lattice_between_walls(SceneSpec& spec, int cols, int rows, double r, const core::Law& law) {
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) spec.particles.push_back({(2 * i + 1) * r, (2 * j + 2) * r, r});
  }
  WallSpec lower, upper;
  for (int i = 0; i < cols; ++i) {
    lower.disks.push_back({(2 * i + 1) * r, 0.0, r});
    upper.disks.push_back({(2 * i + 1) * r, (2 * rows + 2) * r, r});
  }
  lower.law = upper.law = spec.sample_law = law;
  spec.walls = {lower, upper};
  spec.period_x = 2 * r * cols;
}

}  // namespace tribo::test
