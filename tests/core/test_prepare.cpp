// The preparation stage (docs/model.md §6): a compacted packing is at rest and carries the load; bonding
// the prepared sample bonds exactly the pairs within bond_distance (stress-free); and the bonded sample
// transmits an imposed shear from wall to wall.
#include <catch2/catch.hpp>

#include <cmath>
#include <iomanip>
#include <vector>

#include "core/measure.hpp"
#include "core/packing.hpp"
#include "core/prepare.hpp"
#include "core/step.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;

namespace {

// A small cell with the paper's scales: 60 disks of radius 19 um (1 +- 0.2) between rows of 8 wall disks,
// 0.3 mm wide, area fraction 0.78 before the load compacts it; P = 10 MPa on the upper wall.
constexpr double r_mean = 19e-6, width = 0.3e-3, depth = 1e-3, P = 10e6;  // m, m, m, Pa
constexpr int n_particles = 60, n_wall = 8;
const double load = P * width * depth;  // N

core::DiskSet wall_row_at(double y) { return core::wall_row(n_wall, r_mean, width, y); }

// The loose packing between its walls, with `sample`, `lower`, `upper` laws and the upper wall's drives.
core::SceneInput cell_input(const core::DiskSet& particles, double height, const core::Law& sample,
                            const core::Law& lower, const core::Law& upper) {
  core::SceneInput in;
  in.particles = particles;
  core::WallInput lw{"lower", wall_row_at(0.0), {}, 0.0, 0.0, lower};
  core::WallInput uw{"upper", wall_row_at(height), {}, 0.0, 0.0, upper};
  uw.dof[1] = {core::DofMode::force, -load};
  in.walls = {lw, uw};
  in.sample_law = sample;
  in.material.rho = 1750.0;
  in.depth = depth;
  in.period_x = width;
  in.h = 1e-7;
  return in;
}

core::DiskSet loose_packing(double height) {
  core::RandomPackingParams p;
  p.count = n_particles;
  p.r_mean = r_mean;
  p.width = width;
  p.y_min = r_mean;
  p.y_max = height - r_mean;
  p.seed = 3;
  core::DiskSet obstacles = wall_row_at(0.0);
  const core::DiskSet top = wall_row_at(height);
  obstacles.x.insert(obstacles.x.end(), top.x.begin(), top.x.end());
  obstacles.y.insert(obstacles.y.end(), top.y.begin(), top.y.end());
  obstacles.r.insert(obstacles.r.end(), top.r.begin(), top.r.end());
  return core::dense_random_packing(p, obstacles);
}

// Height of the cell (wall row to wall row) for the loose area fraction 0.78.
double loose_height() {
  const double area = n_particles * M_PI * r_mean * r_mean * (1.0 + 0.2 * 0.2 / 3.0);
  return area / (width * 0.78) + 2.0 * r_mean;
}

struct Compacted {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  core::CompactionResult result;
  core::PreparedSample sample;
};

// Compacts the loose cell frictionless under P until E_kin < 1e-10 E_ref.
const Compacted& compacted() {
  static const Compacted c = [] {
    Compacted out;
    const double height = loose_height();
    const core::Law coulomb{};
    core::assemble(cell_input(loose_packing(height), height, coulomb, coulomb, coulomb), out.scene, out.state);
    core::RestCriterion rest;
    rest.fraction = 1e-10;
    rest.max_steps = 100000;
    out.result = core::compact(out.scene, out.state, out.ws, rest);
    out.sample = core::prepared_sample(out.scene, out.state, 0, 1);
    return out;
  }();
  return c;
}

core::Law czm(double bond_distance) {
  core::Law law = test::paper_czm();
  law.bond_distance = bond_distance;
  return law;
}

}  // namespace

TEST_CASE("prepare: a compacted packing is at rest and carries the pressure from wall to wall", "[prepare]") {
  const Compacted& c = compacted();
  REQUIRE(c.result.status == core::StepStatus::ok);
  REQUIRE(c.result.at_rest);
  // E_ref = load x mean diameter; at rest below 1e-10 of it (the criterion that ended the stage).
  CHECK(c.result.E_ref == Approx(load * 2.0 * r_mean).epsilon(0.05));
  CHECK(c.result.E_kin < 1e-10 * c.result.E_ref);
  CHECK(core::moving_kinetic_energy(c.scene, c.state) == c.result.E_kin);
  // The load went through the sample: the sample pushes the upper wall up with P L L_z and the lower wall
  // down with the same force (static: nothing accelerates), within 1 %.
  std::vector<core::WallForce> f(2);
  core::wall_forces(c.scene, c.ws.contacts, c.ws.bonds, f);
  INFO(std::setprecision(9) << "upper fy " << f[1].fy << " N, lower fy " << f[0].fy << " N, load " << load << " N");
  CHECK(f[1].fy == Approx(load).epsilon(0.01));
  CHECK(f[0].fy == Approx(-load).epsilon(0.01));
  // It compacted: the wall rows came closer, and the prepared sample is the state relative to the lower row.
  CHECK(c.sample.height < loose_height() - 0.1 * r_mean);
  CHECK(c.sample.height == c.state.y[c.scene.n_particles + 1] - c.state.y[c.scene.n_particles]);
  CHECK(c.sample.width == width);
  REQUIRE(c.sample.particles.size() == static_cast<std::size_t>(n_particles));
  for (std::size_t i = 0; i < c.sample.particles.size(); ++i) CHECK(c.sample.particles.y[i] == c.state.y[i]);
}

TEST_CASE("prepare: bonding the prepared sample bonds every pair within bond_distance, stress-free", "[prepare]") {
  const Compacted& c = compacted();
  REQUIRE(c.result.at_rest);
  const double bd_sample = 0.01 * r_mean, bd_upper = 0.5 * r_mean;
  core::Law lower;
  lower.kind = core::LawKind::cohesive;
  lower.gamma = 0.038;
  core::Scene scene;
  core::State state;
  core::assemble(cell_input(c.sample.particles, c.sample.height, czm(bd_sample), lower, czm(bd_upper)), scene, state);
  const core::BondTopology& bonds = scene.bonds;
  REQUIRE(bonds.size() > static_cast<std::size_t>(n_particles));
  // Every pair, brute force: bonded exactly when its law is czm and its gap is below the law's distance.
  const core::Index n = scene.n_disks();
  int expected = 0, mismatched = 0;
  std::vector<int> upper_bonds(static_cast<std::size_t>(n_wall), 0);
  for (core::Index a = 0; a < n; ++a) {
    for (core::Index b = a + 1; b < n; ++b) {
      if (scene.wall_of[a] != core::sample_group && scene.wall_of[b] != core::sample_group) continue;
      const core::Law& law = scene.laws[static_cast<std::size_t>(scene.law_between(a, b))];
      const double dx = core::min_image(state.disk_x[b] - state.disk_x[a], width);
      const double dy = state.disk_y[b] - state.disk_y[a];
      const double gap = std::sqrt(dx * dx + dy * dy) - scene.r[a] - scene.r[b];
      const bool want = law.kind == core::LawKind::czm && gap < law.bond_distance;
      const core::Index k = bonds.find(a, b);
      expected += want ? 1 : 0;
      mismatched += want != (k >= 0) ? 1 : 0;
      if (k >= 0) {
        // stress-free at creation: opening measured from the gap it was made at
        CHECK(bonds.g0[static_cast<std::size_t>(k)] == std::max(0.0, gap));
        if (scene.wall_of[b] == 1) ++upper_bonds[static_cast<std::size_t>(b - scene.walls[1].first_disk)];
      }
    }
  }
  CHECK(mismatched == 0);
  CHECK(static_cast<int>(bonds.size()) == expected);
  CHECK(core::stored_energy(scene, state.bonds) == 0.0);
  // With the upper wall's bond distance at half a radius, every upper-wall disk is bonded to the sample.
  for (int k = 0; k < n_wall; ++k) {
    INFO("upper-wall disk " << k);
    CHECK(upper_bonds[static_cast<std::size_t>(k)] >= 1);
  }
}

TEST_CASE("prepare: a bonded sample under pure shear transmits the imposed tangential force", "[prepare]") {
  const Compacted& c = compacted();
  REQUIRE(c.result.at_rest);
  // Bonded to both walls (0.5 r_mean), damped bond springs (implicit Euler) so that it comes to rest; the
  // upper wall is free in x under F and pressed with P; the lower wall is fixed.
  core::SceneInput in = cell_input(c.sample.particles, c.sample.height, czm(0.01 * r_mean), czm(0.5 * r_mean),
                                   czm(0.5 * r_mean));
  const double F = 0.1 * load;  // N, well below the bonds' strength
  in.walls[1].dof[0] = {core::DofMode::force, F};
  in.h = 1e-8;
  in.bond_theta = 1.0;
  in.solver.tol = 1e-6;
  in.solver.max_sweeps = 5000;
  core::Scene scene;
  core::State state;
  core::assemble(in, scene, state);
  core::Workspace ws;
  std::vector<core::WallForce> f(2);
  double fx_upper = 0.0, fx_lower = 0.0;
  const int steps = 3000, averaged = 1000;
  for (int k = 0; k < steps; ++k) {
    REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
    if (k >= steps - averaged) {
      core::wall_forces(scene, ws.contacts, ws.bonds, f);
      fx_upper += f[1].fx / averaged;
      fx_lower += f[0].fx / averaged;
    }
  }
  CHECK(state.bonds.n_broken == 0);
  INFO(std::setprecision(9) << "upper fx " << fx_upper << " N, lower fx " << fx_lower << " N, imposed " << F << " N");
  // The sample holds the upper wall against F, and passes F on to the lower wall: within 1 %.
  CHECK(fx_upper == Approx(-F).epsilon(0.01));
  CHECK(fx_lower == Approx(F).epsilon(0.01));
}

TEST_CASE("prepare: a load ramp reaches its full force at the ramp's end, integrated exactly", "[prepare]") {
  // A free wall disk (no contact) under F(t) = F t / T: v(t) = F t^2 / (2 m T) for t <= T, then F / m more per
  // unit time. The theta-method with (1 - theta) F(t_n) + theta F(t_n+1) is exact for a linear force at theta
  // = 1/2 (the trapezoidal rule), to round-off.
  test::SceneSpec spec;
  test::WallSpec wall;
  wall.disks.push_back({0.0, 0.0, 1e-3});
  wall.dof[1] = {core::DofMode::force, 2.0};
  wall.dof[1].ramp = 1e-3;
  spec.walls.push_back(wall);
  spec.h = 1e-5;
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  core::Workspace ws;
  const double m = scene.walls[0].mass, F = 2.0, T = 1e-3;
  for (int k = 0; k < 100; ++k) REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  CHECK(state.v[0].vy == Approx(F * T * T / (2.0 * m * T)).epsilon(1e-12));
  for (int k = 0; k < 50; ++k) REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
  CHECK(state.v[0].vy == Approx(F * T / (2.0 * m) + F * 0.5e-3 / m).epsilon(1e-12));
  CHECK(scene.walls[0].dof[1].force_at(0.25e-3) == Approx(0.5));
  CHECK(scene.walls[0].dof[1].force_at(5e-3) == 2.0);
}
