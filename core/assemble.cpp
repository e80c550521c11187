// Scene assembly: masses, inverse masses (zero for velocity-driven wall dofs), wall frames.
#include "core/assemble.hpp"

#include "core/bonds.hpp"
#include "core/thermal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>

namespace tribo::core {

namespace {

std::vector<std::size_t> particle_order(const DiskSet& p, bool spatial) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (!spatial || p.size() < 2) return order;
  const double r_max = *std::max_element(p.r.begin(), p.r.end());
  const double y_min = *std::min_element(p.y.begin(), p.y.end());
  const double band = 2.0 * r_max;
  std::vector<long long> row(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) row[i] = static_cast<long long>(std::floor((p.y[i] - y_min) / band));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return row[a] != row[b] ? row[a] < row[b] : p.x[a] < p.x[b];
  });
  return order;
}

}  // namespace

void assemble(const SceneInput& in, Scene& scene, State& state) {
  constexpr double pi = std::numbers::pi;
  scene = Scene{};
  state = State{};
  scene.n_particles = static_cast<Index>(in.particles.size());
  scene.depth = in.depth;
  scene.period_x = in.period_x;
  scene.gravity_x = in.gravity_x;
  scene.gravity_y = in.gravity_y;
  scene.material = in.material;
  scene.h = in.h;
  scene.theta = in.theta;
  scene.bond_theta = in.bond_theta;
  scene.n_steps = in.n_steps;
  scene.solver = in.solver;
  scene.mechanics = in.mechanics;
  scene.thermal = in.thermal;
  scene.laws.push_back(in.sample_law);
  scene.sample_law = 0;
  const double rho = in.material.rho, Lz = in.depth;

  // Particles: m = rho pi r^2 L_z, I = m r^2 / 2 (docs/model.md §1-2). In spatial order when asked:
  // rows of one largest diameter, bottom to top, each left to right (the cell list's order).
  const std::vector<std::size_t> order = particle_order(in.particles, in.spatial_order);
  double r_sum = 0.0, r_min = HUGE_VAL;
  for (const std::size_t i : order) {
    const double r = in.particles.r[i];
    if (!(r > 0.0)) throw std::invalid_argument("assemble: particle radius must be > 0");
    const double m = rho * pi * r * r * Lz;
    scene.r.push_back(r);
    scene.wall_of.push_back(sample_group);
    scene.offset_x.push_back(0.0);
    scene.offset_y.push_back(0.0);
    scene.mass.push_back(m);
    scene.inv_mx.push_back(1.0 / m);
    scene.inv_my.push_back(1.0 / m);
    scene.inv_I.push_back(2.0 / (m * r * r));
    state.x.push_back(in.particles.x[i]);
    state.y.push_back(in.particles.y[i]);
    r_sum += r;
    r_min = std::min(r_min, r);
  }

  // Walls: one rigid body each, reference point at the centroid of its disks.
  for (std::size_t w = 0; w < in.walls.size(); ++w) {
    const WallInput& wi = in.walls[w];
    const std::size_t n = wi.disks.size();
    if (n == 0) throw std::invalid_argument("assemble: wall '" + wi.name + "' has no disks");
    Wall wall;
    wall.name = wi.name;
    if (wi.name == wall_role_lower) scene.lower_wall = static_cast<Index>(scene.walls.size());
    if (wi.name == wall_role_upper) scene.upper_wall = static_cast<Index>(scene.walls.size());
    wall.dof = wi.dof;
    wall.first_disk = static_cast<Index>(scene.r.size());
    wall.disk_count = static_cast<Index>(n);
    wall.law = static_cast<Index>(scene.laws.size());
    scene.laws.push_back(wi.law);
    double cx = 0.0, cy = 0.0, m_disks = 0.0, I_disks = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      cx += wi.disks.x[k] / static_cast<double>(n);
      cy += wi.disks.y[k] / static_cast<double>(n);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const double r = wi.disks.r[k];
      const double m = rho * pi * r * r * Lz;
      const double dx = wi.disks.x[k] - cx, dy = wi.disks.y[k] - cy;
      scene.r.push_back(r);
      scene.wall_of.push_back(static_cast<Index>(w));
      scene.offset_x.push_back(dx);
      scene.offset_y.push_back(dy);
      m_disks += m;
      I_disks += m * (0.5 * r * r + dx * dx + dy * dy);
      r_min = std::min(r_min, r);
    }
    wall.mass = wi.mass > 0.0 ? wi.mass : m_disks;
    // A given mass scales the disks' inertia with it (the wall's disks, denser or lighter).
    wall.inertia = wi.inertia > 0.0 ? wi.inertia : wi.mass > 0.0 ? I_disks * wi.mass / m_disks : I_disks;
    const auto inv = [](const WallDof& dof, double m) { return dof.free() ? 1.0 / m : 0.0; };
    scene.mass.push_back(wall.mass);
    scene.inv_mx.push_back(inv(wall.dof[0], wall.mass));
    scene.inv_my.push_back(inv(wall.dof[1], wall.mass));
    scene.inv_I.push_back(inv(wall.dof[2], wall.inertia));
    wall.line_y = std::isnan(wi.line_y) ? 0.0 : wi.line_y - cy;
    state.x.push_back(cx);
    state.y.push_back(cy);
    scene.walls.push_back(wall);
  }

  // Detection distances default to fractions of the mean particle radius.
  const double r_ref = scene.n_particles > 0 ? r_sum / scene.n_particles : r_min;
  scene.alert = in.alert >= 0.0 ? in.alert : alert_per_r_mean * r_ref;
  scene.skin = in.skin >= 0.0 ? in.skin : skin_per_r_mean * r_ref;

  // Initial velocities: at rest, driven wall dofs at their imposed value.
  state.phi.assign(state.x.size(), 0.0);
  state.v.assign(state.x.size(), BodyVelocity{});
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const auto& dof = scene.walls[w].dof;
    BodyVelocity& v = state.v[scene.n_particles + w];
    const auto imposed = [](const WallDof& d) { return d.free() ? 0.0 : d.velocity_at(0.0); };
    v = {imposed(dof[0]), imposed(dof[1]), imposed(dof[2])};
  }
  init_state(scene, state);
  create_bonds(scene, state);  // CZM bonds at t = 0 (scene.bonds, state.bonds; none without a czm law)
  init_thermal(scene, state);  // the heat network (nothing unless the scene has heat); the last write to the scene
}

}  // namespace tribo::core
