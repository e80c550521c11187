// The wall drives (docs/model.md §2) against closed forms: an oscillating wall follows A sin(2 pi f t) to the
// time scheme's order, and a disk on an oscillating floor rolls at a third of the floor's velocity, or slides
// at mu g once the floor's acceleration exceeds 3 mu g (a solid disk, I = m r^2 / 2), with the walls' work
// balancing the kinetic energy and the friction's dissipation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/measure.hpp"
#include "core/step.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double g = 9.81;          // m/s^2
constexpr double r = 1e-3;          // m, the disk's radius
constexpr double R_floor = 1000.0;  // m: a flat floor, one disk whose top is at y = 0
constexpr double pi = std::numbers::pi;

// A floor oscillating in x with amplitude A at frequency f, and a disk resting on it (friction mu), at the
// rolling velocity of the floor's start (v = A omega / 3, spin 2 A omega / (3 r)) or at rest.
struct OscillatingFloor {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  double A, f;
  OscillatingFloor(double amplitude, double frequency, double mu, double h, bool rolling) : A(amplitude), f(frequency) {
    test::SceneSpec spec;
    const double w = 2.0 * pi * f;
    spec.particles.push_back({0.0, r, r, rolling ? A * w / 3.0 : 0.0, 0.0, rolling ? 2.0 * A * w / (3.0 * r) : 0.0});
    test::WallSpec floor;
    floor.disks.push_back({0.0, -R_floor, R_floor});
    floor.dof[0] = {core::DofMode::oscillation, A, 0.0, f};
    floor.law.mu = mu;
    spec.walls.push_back(floor);
    spec.gy = -g;
    spec.h = h;
    spec.solver.tol = 1e-10;
    spec.solver.max_sweeps = 1000;
    test::build(spec, scene, state);
    core::record_initial_energy(scene, state);
    ws.track_energy = true;
  }
  std::size_t wall() const { return static_cast<std::size_t>(scene.n_particles); }
  // The energy balance's defect, J: the walls' and gravity's work less the kinetic energy's change and the
  // contacts' dissipation.
  double energy_defect() const {
    const core::EnergyTerms e = core::energy_terms(scene, state);
    return e.W_walls + e.W_gravity - (e.E_kin - state.energy.E_kin0) - e.D_contact;
  }
  // The contact's impulse in the last step (the floor is body 1).
  core::Impulse impulse() const {
    return ws.contacts.size() == 1 ? core::Impulse{ws.contacts.hot[0].R_n, ws.contacts.hot[0].R_t} : core::Impulse{0, 0};
  }
  void step() { REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok); }
};

// The largest |x_wall - x0 - A sin(2 pi f t)| over one period of steps h, relative to A.
double displacement_error(double h) {
  OscillatingFloor cell(1e-4, 100.0, 0.0, h, false);
  const double x0 = cell.state.x[cell.wall()];
  const int n = static_cast<int>(std::lround(1.0 / (cell.f * h)));
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    cell.step();
    const double t = cell.state.t;
    // the velocity is imposed at every step's end (t to its last bit: the step's clock is n h)
    REQUIRE_THAT(cell.state.v[cell.wall()].vx, WithinAbs(cell.scene.walls[0].dof[0].velocity_at(t), 1e-12 * cell.A * 2.0 * pi * cell.f));
    worst = std::max(worst, std::abs(cell.state.x[cell.wall()] - x0 - cell.A * std::sin(2.0 * pi * cell.f * t)));
  }
  return worst / cell.A;
}

}  // namespace

TEST_CASE("drives: an oscillating wall follows A sin(2 pi f t), its displacement to second order in h",
          "[drives][mechanics]") {
  // The position integrates the imposed velocity by the trapezoid (theta = 1/2): an error of
  // (omega h)^2 / 12 times the phase swept, at most about 2 pi (omega h)^2 / 12 A over a period.
  const double coarse = displacement_error(1e-4), fine = displacement_error(5e-5);
  const double wh = 2.0 * pi * 100.0 * 1e-4;
  CHECK(coarse < 2.0 * pi * wh * wh / 12.0);
  CHECK(coarse > 0.0);
  CHECK_THAT(coarse / fine, WithinRel(4.0, 0.05));
}

TEST_CASE("drives: a disk on an oscillating floor rolls at a third of its velocity while A omega^2 < 3 mu g",
          "[drives][mechanics]") {
  // Rolling without slip: friction F = m a / 3 accelerates the centre, F r = I alpha the spin; needs
  // F <= mu m g. A omega^2 = 1.58 m/s^2 against 3 mu g = 8.8 m/s^2.
  OscillatingFloor cell(1e-4, 20.0, 0.3, 1e-5, true);
  const double x0 = cell.state.x[0], w = 2.0 * pi * cell.f;
  const double E_scale = 0.5 * cell.scene.mass[0] * std::pow(cell.A * w, 2);  // J, the disk's kinetic energy
  double work = 0.0;
  for (int k = 0; k < 5000; ++k) {  // two periods
    cell.step();
    const double v_floor = cell.state.v[cell.wall()].vx;
    // the contact point moves with the floor, v + omega r = v_floor, to the solver's round-off
    REQUIRE_THAT(cell.state.v[0].vx + cell.state.v[0].omega * r, WithinAbs(v_floor, 1e-12 * cell.A * w));
    // 1e-5: the floor is a disk of radius 1000 m, whose normal under the disk tilts by its 2 A / 3 relative
    // travel over R; gravity along it moves the disk by about 3e-8 m/s = 3e-6 A omega over a period
    REQUIRE_THAT(cell.state.v[0].vx, WithinAbs(v_floor / 3.0, 1e-5 * cell.A * w));
    // stuck: the friction stays inside the cone
    REQUIRE(std::abs(cell.impulse().t) < 0.5 * 0.3 * cell.impulse().n);
    // no slip, no dissipation: the floor's work is the kinetic energy's change
    REQUIRE(std::abs(cell.energy_defect()) < 1e-9 * E_scale);
    work = std::min(work, core::energy_terms(cell.scene, cell.state).W_walls);
  }
  CHECK_THAT(cell.state.x[0] - x0, WithinAbs(cell.A * std::sin(w * cell.state.t) / 3.0, 1e-5 * cell.A));
  CHECK(std::abs(core::energy_terms(cell.scene, cell.state).D_contact) < 1e-7 * E_scale);  // round-off, 5000 steps
  // The floor takes back all of the rolling disk's kinetic energy when both stop, a quarter period in: at v,
  // the spin is 2 v / r (v + omega r = 3 v), so E = m v^2 / 2 + (m r^2 / 4) (2 v / r)^2 = 3/2 m v^2.
  CHECK_THAT(work, WithinRel(-1.5 * cell.scene.mass[0] * std::pow(cell.A * w / 3.0, 2), 1e-4));
}

TEST_CASE("drives: a disk on a floor oscillating faster than 3 mu g allows slides, at Coulomb's force",
          "[drives][mechanics]") {
  // mu = 0.02: 3 mu g = 0.59 m/s^2 < A omega^2 = 1.58 m/s^2. Started at rest on a floor moving at A omega, the
  // disk slides: the friction is then on the cone, |R_t| = mu R_n, and the disk's x momentum changes by R_t.
  OscillatingFloor cell(1e-4, 20.0, 0.02, 1e-5, false);
  const double m = cell.scene.mass[0], E_scale = 0.5 * m * std::pow(cell.A * 2.0 * pi * cell.f, 2);
  int sliding = 0;
  double v_prev = cell.state.v[0].vx;
  for (int k = 0; k < 5000; ++k) {
    cell.step();
    const core::Impulse R = cell.impulse();
    REQUIRE(R.n > 0.0);
    REQUIRE(std::abs(R.t) <= 0.02 * R.n * (1.0 + 1e-12));
    sliding += std::abs(R.t) >= 0.02 * R.n * (1.0 - 1e-12);
    // 1e-5 of mu: the x share of the normal impulse, tilted by the disk's travel over the floor's radius
    REQUIRE_THAT(m * (cell.state.v[0].vx - v_prev), WithinAbs(-R.t, 1e-5 * 0.02 * R.n));
    v_prev = cell.state.v[0].vx;
    REQUIRE(std::abs(cell.energy_defect()) < 1e-9 * E_scale);
  }
  // it slid most of the time (and stuck near the floor's turning points, where it needs less than mu g)
  CHECK(sliding > 2500);
  CHECK(sliding < 5000);
  // the sliding dissipates what the floor's work does not leave as kinetic energy
  CHECK(core::energy_terms(cell.scene, cell.state).D_contact > 0.01 * E_scale);
}
