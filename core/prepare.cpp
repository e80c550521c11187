// The preparation stage: compaction to rest and the prepared sample it leaves (docs/model.md §6).
#include "core/prepare.hpp"

#include <cmath>
#include <stdexcept>

#include "core/driver.hpp"
#include "core/measure.hpp"

namespace tribo::core {

double moving_kinetic_energy(const Scene& scene, const State& state) {
  double e = kinetic_energy(scene, state);  // the particles
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    const BodyVelocity& v = state.v[static_cast<std::size_t>(scene.n_particles) + w];
    if (wall.dof[0].free()) e += 0.5 * wall.mass * v.vx * v.vx;
    if (wall.dof[1].free()) e += 0.5 * wall.mass * v.vy * v.vy;
    if (wall.dof[2].free()) e += 0.5 * wall.inertia * v.omega * v.omega;
  }
  return e;
}

double load_energy_scale(const Scene& scene) {
  double r_sum = 0.0;
  for (Index i = 0; i < scene.n_particles; ++i) r_sum += scene.r[i];
  const double d_mean = scene.n_particles > 0 ? 2.0 * r_sum / scene.n_particles : 0.0;
  double F = 0.0;
  for (const Wall& wall : scene.walls) {
    for (int k = 0; k < 2; ++k) {
      if (wall.dof[k].free()) F += std::abs(wall.dof[k].value);
    }
  }
  return F * d_mean;
}

namespace {

// The compaction's observer: counts, watches the kinetic energy, ends the drive at rest.
class RestWatch final : public StepObserver {
 public:
  RestWatch(const RestCriterion& rest, CompactionResult& out,
            const std::function<void(const State&, double E_kin)>& progress)
      : rest_(rest), out_(out), progress_(progress), bound_(rest.fraction * out.E_ref) {}

  bool after_step(const Scene& scene, const State& state, const Workspace& ws) override {
    ++out_.steps;
    out_.sweeps += ws.stats.sweeps;
    out_.capped_steps += ws.stats.hit_cap ? 1 : 0;
    out_.E_kin = moving_kinetic_energy(scene, state);
    if (state.t >= rest_.not_before && out_.E_kin < bound_) {
      out_.at_rest = true;
      return false;
    }
    if ((out_.steps & 63) == 0 && progress_) progress_(state, out_.E_kin);
    return true;
  }

 private:
  const RestCriterion& rest_;
  CompactionResult& out_;
  const std::function<void(const State&, double E_kin)>& progress_;
  double bound_;
};

}  // namespace

CompactionResult compact(const Scene& scene, State& state, Workspace& ws, const RestCriterion& rest,
                         const std::atomic<int>* stop,
                         const std::function<void(const State&, double E_kin)>& progress) {
  CompactionResult out;
  out.E_ref = load_energy_scale(scene);
  out.E_kin = moving_kinetic_energy(scene, state);
  RestWatch watch(rest, out, progress);
  StepObserver* const observers[] = {&watch};
  const DriveResult r = drive(scene, state, ws, state.step + rest.max_steps, observers, stop);
  out.status = r.status;
  out.stopped = r.end == DriveEnd::signal;
  return out;
}

PreparedSample prepared_sample(const Scene& scene, const State& state, Index lower, Index upper) {
  if (lower < 0 || upper < 0) throw std::invalid_argument("prepared_sample: needs a lower and an upper wall");
  const std::size_t bl = static_cast<std::size_t>(scene.n_particles + lower);
  const std::size_t bu = static_cast<std::size_t>(scene.n_particles + upper);
  PreparedSample s;
  s.width = scene.period_x;
  const double y0 = state.y[bl] + scene.walls[static_cast<std::size_t>(lower)].line_y;
  s.height = state.y[bu] + scene.walls[static_cast<std::size_t>(upper)].line_y - y0;
  const auto n = static_cast<std::size_t>(scene.n_particles);
  s.particles.x.assign(state.x.begin(), state.x.begin() + static_cast<std::ptrdiff_t>(n));
  s.particles.r.assign(scene.r.begin(), scene.r.begin() + static_cast<std::ptrdiff_t>(n));
  s.particles.y.resize(n);
  for (std::size_t i = 0; i < n; ++i) s.particles.y[i] = state.y[i] - y0;
  const Index roles[2] = {lower, upper};
  for (std::size_t w = 0; w < 2; ++w) {
    const Wall& wall = scene.walls[static_cast<std::size_t>(roles[w])];
    DiskSet& d = s.walls[w];
    for (Index k = wall.first_disk; k < wall.first_disk + wall.disk_count; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      d.x.push_back(state.disk_x[kk]);
      d.y.push_back(state.disk_y[kk] - y0);
      d.r.push_back(scene.r[kk]);
    }
  }
  return s;
}

std::array<std::size_t, 2> cut_walls(PreparedSample& sample, const std::array<double, 2>& depth) {
  std::array<std::size_t, 2> moved{};
  const double line[2] = {0.0, sample.height};
  for (std::size_t w = 0; w < 2; ++w) {
    if (depth[w] > 0.0) moved[w] = glue_into_wall(sample.particles, sample.walls[w], line[w], depth[w], w == 0 ? -1 : 1);
  }
  return moved;
}

}  // namespace tribo::core
