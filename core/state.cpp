// Initial sizing of the state and the placement of wall disks from their wall's pose.
#include "core/state.hpp"

#include <cmath>
#include <stdexcept>

namespace tribo::core {

void init_state(const Scene& scene, State& state) {
  const auto nb = static_cast<std::size_t>(scene.n_bodies());
  if (state.x.size() != nb || state.y.size() != nb) {
    throw std::invalid_argument("init_state: x and y must hold one entry per body");
  }
  state.phi.resize(nb, 0.0);
  state.v.resize(nb);
  state.disk_x.assign(scene.r.size(), 0.0);
  state.disk_y.assign(scene.r.size(), 0.0);
  update_disk_positions(scene, state);
  state.contacts = ContactSet{};
}

void update_disk_positions(const Scene& scene, State& state) {
  // Particles: their body's centre.
  for (Index i = 0; i < scene.n_particles; ++i) {
    state.disk_x[i] = state.x[i];
    state.disk_y[i] = state.y[i];
  }
  // Wall disks: x_w + R(phi_w) offset, wrapped into the period.
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    const Index b = scene.n_particles + static_cast<Index>(w);
    const double c = std::cos(state.phi[b]), s = std::sin(state.phi[b]);
    for (Index d = wall.first_disk; d < wall.first_disk + wall.disk_count; ++d) {
      double x = state.x[b] + c * scene.offset_x[d] - s * scene.offset_y[d];
      if (scene.period_x > 0.0) x -= scene.period_x * std::floor(x / scene.period_x);
      state.disk_x[d] = x;
      state.disk_y[d] = state.y[b] + s * scene.offset_x[d] + c * scene.offset_y[d];
    }
  }
}

}  // namespace tribo::core
