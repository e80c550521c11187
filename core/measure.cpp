// Measures of a state: kinetic energy and the contact forces on the walls.
#include "core/measure.hpp"

#include <algorithm>
#include <string_view>

namespace tribo::core {

double kinetic_energy(const Scene& scene, const State& state) {
  double e = 0.0;
  for (Index i = 0; i < scene.n_particles; ++i) {
    const BodyVelocity& v = state.v[i];
    const double m = scene.mass[i];
    const double I = m * scene.r[i] * scene.r[i] / 2.0;
    e += 0.5 * (m * (v.vx * v.vx + v.vy * v.vy) + I * v.omega * v.omega);
  }
  return e;
}

void wall_forces(const Scene& scene, const State& state, std::span<WallForce> out) {
  std::fill(out.begin(), out.end(), WallForce{});
  const Index np = scene.n_particles;
  for (const Contact& c : state.contacts.contacts) {
    // Impulse on body j is +R (n, t); on body i it is -R.
    const double fx = (c.R_n * c.nx - c.R_t * c.ny) / scene.h;
    const double fy = (c.R_n * c.ny + c.R_t * c.nx) / scene.h;
    if (c.j >= np) {
      out[c.j - np].fx += fx;
      out[c.j - np].fy += fy;
    }
    if (c.i >= np) {
      out[c.i - np].fx -= fx;
      out[c.i - np].fy -= fy;
    }
  }
}

Index find_wall(const Scene& scene, const char* name) {
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    if (scene.walls[w].name == std::string_view(name)) return static_cast<Index>(w);
  }
  return -1;
}

}  // namespace tribo::core
