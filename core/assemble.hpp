// Assembles a Scene and its initial State from disks, walls and laws: the one place that turns
// geometry into masses, inverse masses, wall frames and body numbering (used by the deck loader, the
// tests and the benchmarks).
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/packing.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

namespace tribo::core {

// The names that give a wall its role in a cell (Scene::lower_wall, upper_wall): the deck's names.
inline constexpr const char* wall_role_lower = "lower";
inline constexpr const char* wall_role_upper = "upper";
// The two walls of a cell, lower first: the deck's `walls.<name>` sections.
inline constexpr const char* cell_walls[] = {wall_role_lower, wall_role_upper};

struct WallInput {
  std::string name;                  // wall_role_lower or wall_role_upper give the wall its role
  DiskSet disks;                     // m, wall disks in world coordinates at t = 0
  std::array<WallDof, 3> dof{};      // x, y, rotation; default: all velocity-driven at 0 (fixed)
  double mass = 0.0;                 // kg; 0: the sum of the disks' masses (rho pi r^2 L_z)
  double inertia = 0.0;              // kg m^2 about the centroid; 0: from the disks (scaled by mass / their
                                     // mass when the mass is given)
  Law law{};                         // sample-wall law
  double line_y = NAN;               // m, the wall's base line at t = 0 (Wall::line_y, in world y); NaN: the
                                     // disks' centroid (a row's centre line)
};

struct SceneInput {
  DiskSet particles;                 // m, free disks at t = 0
  bool spatial_order = false;        // number the particles in spatial order (rows of a diameter, bottom to
                                     // top, left to right), so that neighbours are near in memory (decks
                                     // do; false keeps the given order, as tests index particles by it)
  std::vector<WallInput> walls;
  Law sample_law{};
  Material material{};
  double depth = 1.0e-3;             // m, L_z
  double period_x = 0.0;             // m, 0 = not periodic
  double gravity_x = 0.0, gravity_y = 0.0;  // m/s^2
  double h = 1.0e-8;                 // s
  double theta = 0.5;                // -
  double bond_theta = 0.5;           // -, theta of the CZM bond springs
  std::int64_t n_steps = 0;
  double alert = -1.0;               // m (0 is a valid alert); negative: 0.05 of the mean particle radius (or of the smallest disk)
  double skin = -1.0;                // m; negative: 0.5 of the mean particle radius (or of the smallest disk)
  SolverSettings solver{};
  bool mechanics = true;             // false: bodies stay put, steps are thermal steps of h
  ThermalSettings thermal{};         // heat (docs/model.md §5); wall_T indexed like walls
};

// Builds the scene (bodies: particles then walls, each wall's reference point at its disks' centroid)
// and the initial state (particles at rest, driven wall dofs at their imposed velocity).
void assemble(const SceneInput& in, Scene& scene, State& state);

}  // namespace tribo::core
