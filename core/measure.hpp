// Measures of a state for the time series (MODEL.md §7): energies, wall forces, contact counts.
#pragma once

#include <span>

#include "core/scene.hpp"
#include "core/state.hpp"

namespace tribo::core {

// Kinetic energy of the free particles, J: sum m v^2 / 2 + I omega^2 / 2.
double kinetic_energy(const Scene& scene, const State& state);

// Mean force exerted on each wall by the sample over the last step, N: the contacts' impulses / h.
struct WallForce {
  double fx = 0.0, fy = 0.0;  // N
};
void wall_forces(const Scene& scene, const State& state, std::span<WallForce> out);

// Index of the wall named `name`, or -1.
Index find_wall(const Scene& scene, const char* name);

}  // namespace tribo::core
