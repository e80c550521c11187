// The measures of docs/model.md §7-8 on hand-made states with exact answers: a bonded square lattice between a
// lower (sliding, cohesive) and an upper (bonded, pressed) wall, whose bonds are broken or damaged by hand.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/measure.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;
using Catch::Matchers::WithinRel;

namespace {

constexpr double r = 1e-3;       // m, particle and wall disk radius
constexpr double depth = 1e-3;   // m
constexpr double rho = 1000.0;   // kg/m^3
constexpr double F = 400.0;      // N, applied on the upper wall: P = F / (8 r depth) = 50 MPa
constexpr double V = 2.0;        // m/s, lower wall
constexpr int nx = 4, ny = 5;    // lattice columns and rows
constexpr double C_n = 1e14;     // Pa/m

// nx x ny touching disks of radius r at x = (2c + 1) r, y = 2 (row + 1) r, periodic with L = 8 r; the
// lower wall's row of nx disks on y = 0 (cohesive: no bonds), the upper wall's on y = 12 r (czm: bonded to
// the top row). Bonds: 5 x 4 horizontal (with the periodic ones), 4 x 4 vertical, 4 to the upper wall.
// `small` (row, column) gets radius r / 2 (a never-bonded particle), or none when row < 0.
struct Lattice {
  core::Scene scene;
  core::State state;
  explicit Lattice(int small_row = -1, int small_col = -1) {
    core::Law czm;
    czm.kind = core::LawKind::czm;
    czm.C_n = czm.C_t = C_n;
    czm.w = 100.0;
    czm.bond_distance = 0.01 * r;
    core::Law cohesive;
    cohesive.kind = core::LawKind::cohesive;
    cohesive.gamma = 0.01;
    test::SceneSpec spec;
    for (int row = 0; row < ny; ++row) {
      for (int c = 0; c < nx; ++c) {
        const double radius = row == small_row && c == small_col ? 0.5 * r : r;
        spec.particles.push_back({(2 * c + 1) * r, 2 * (row + 1) * r, radius});
      }
    }
    test::WallSpec lower, upper;
    lower.name = "lower";
    upper.name = "upper";
    for (int c = 0; c < nx; ++c) {
      lower.disks.push_back({(2 * c + 1) * r, 0.0, r});
      upper.disks.push_back({(2 * c + 1) * r, 12 * r, r});
    }
    lower.dof[0] = {core::DofMode::velocity, V};
    lower.law = cohesive;
    upper.dof[1] = {core::DofMode::force, -F};
    upper.law = czm;
    spec.walls = {lower, upper};
    spec.sample_law = czm;
    spec.rho = rho;
    spec.depth = depth;
    spec.period_x = 2 * nx * r;
    spec.h = 1e-8;
    test::build(spec, scene, state);
  }
  core::Index particle(int row, int c) const { return row * nx + ((c + nx) % nx); }
  core::Index bond(core::Index a, core::Index b) const {
    const core::Index k = scene.bonds.find(a, b);
    REQUIRE(k >= 0);
    return k;
  }
  void set_beta(core::Index k, double beta) {
    state.bonds.beta[k] = beta;
    if (beta == 0.0) {
      state.bonds.broken[k] = 1;
      ++state.bonds.n_broken;
    }
  }
  // The bonds of particle (row, c) to its right neighbour and to the one above.
  core::Index right(int row, int c) const { return bond(particle(row, c), particle(row, c + 1)); }
  core::Index up(int row, int c) const { return bond(particle(row, c), particle(row + 1, c)); }
};

}  // namespace

TEST_CASE("measures: an intact bonded lattice: beta 1, no third body, H_3c 0, I undefined", "[measures]") {
  Lattice lat;
  const core::BondTopology& bonds = lat.scene.bonds;
  REQUIRE(bonds.size() == 40);
  // n0: bottom row 3 (no bond to the cohesive lower wall), the others 4 (the top row has the upper wall's).
  for (int c = 0; c < nx; ++c) {
    CHECK(bonds.n0[lat.particle(0, c)] == 3);
    for (int row = 1; row < ny; ++row) CHECK(bonds.n0[lat.particle(row, c)] == 4);
  }
  core::DamageMeter meter(lat.scene);
  REQUIRE(meter.has_cell());
  CHECK_THAT(meter.d_mean(), WithinRel(2 * r, 1e-15));
  const core::DamageMeasures& m = meter.measure(lat.scene, lat.state);
  CHECK(m.beta == 1.0);
  CHECK(m.broken_bonds == 0);
  CHECK(m.third_body_particles == 0);
  for (const double b : meter.beta_i()) CHECK(b == 1.0);
  CHECK(m.H_3c == 0.0);
  CHECK_THAT(m.h, WithinRel(12 * r, 1e-14));
  CHECK(m.H_3c_over_h == 0.0);
  CHECK(std::isnan(m.I));
}

TEST_CASE("measures: a broken bottom row is one bin of third body, a damaged second row makes it two",
          "[measures]") {
  Lattice lat;
  // Break every bond of the bottom row: its 4 horizontal bonds and its 4 bonds to the second row.
  for (int c = 0; c < nx; ++c) {
    lat.set_beta(lat.right(0, c), 0.0);
    lat.set_beta(lat.up(0, c), 0.0);
  }
  core::DamageMeter meter(lat.scene);
  const core::DamageMeasures& m = meter.measure(lat.scene, lat.state);
  CHECK(m.broken_bonds == 8);
  CHECK_THAT(m.beta, WithinRel(32.0 / 40.0, 1e-15));
  CHECK(m.third_body_particles == 4);
  for (int c = 0; c < nx; ++c) {
    CHECK(meter.beta_i()[lat.particle(0, c)] == 0.0);
    CHECK(meter.third_body()[lat.particle(0, c)] == 1);
    CHECK_THAT(meter.beta_i()[lat.particle(1, c)], WithinRel(0.75, 1e-15));  // 3 of its 4 bonds intact
    CHECK(meter.third_body()[lat.particle(1, c)] == 0);
  }
  // Bins of d = 2 r from the lower wall's top (y = r): the bottom row (y = 2 r) fills bin 0, mean 0.
  CHECK_THAT(m.H_3c, WithinRel(2 * r, 1e-15));
  CHECK_THAT(m.H_3c_over_h, WithinRel(1.0 / 6.0, 1e-14));
  // I = V / H_3c sqrt(rho d^2 / P) with P = F / (L depth), L = 8 r.
  const double P = F / (8 * r * depth);
  CHECK_THAT(m.I, WithinRel(V / (2 * r) * std::sqrt(rho * 4 * r * r / P), 1e-14));

  SECTION("damage the second row below 0.5 on average: two bins") {
    // Second row: horizontal bonds at 0.3, bonds up at 0.2: beta_i = (0.3 + 0.3 + 0.2 + 0) / 4 = 0.2;
    // third row: (1 + 1 + 0.2 + 1) / 4 = 0.8.
    for (int c = 0; c < nx; ++c) {
      lat.set_beta(lat.right(1, c), 0.3);
      lat.set_beta(lat.up(1, c), 0.2);
    }
    const core::DamageMeasures& m2 = meter.measure(lat.scene, lat.state);
    CHECK(m2.broken_bonds == 8);
    CHECK_THAT(m2.beta, WithinRel((32.0 - 4 * 0.7 - 4 * 0.8) / 40.0, 1e-14));
    CHECK(m2.third_body_particles == 4);
    for (int c = 0; c < nx; ++c) {
      CHECK_THAT(meter.beta_i()[lat.particle(1, c)], WithinRel(0.2, 1e-14));
      CHECK_THAT(meter.beta_i()[lat.particle(2, c)], WithinRel(0.8, 1e-14));
    }
    CHECK_THAT(m2.H_3c, WithinRel(4 * r, 1e-15));
    CHECK_THAT(m2.H_3c_over_h, WithinRel(1.0 / 3.0, 1e-14));
    CHECK_THAT(m2.I, WithinRel(V / (4 * r) * std::sqrt(rho * 4 * r * r / P), 1e-14));
  }

  SECTION("the run is contiguous from the lower wall: an intact bottom bin gives H_3c = 0") {
    Lattice top;  // break the bonds of the third row only: a damaged band away from the wall
    for (int c = 0; c < nx; ++c) {
      top.set_beta(top.right(2, c), 0.0);
      top.set_beta(top.up(2, c), 0.0);
      top.set_beta(top.up(1, c), 0.0);
    }
    core::DamageMeter top_meter(top.scene);
    const core::DamageMeasures& mt = top_meter.measure(top.scene, top.state);
    CHECK(mt.third_body_particles == 4);
    CHECK(mt.H_3c == 0.0);
    CHECK(std::isnan(mt.I));
  }

  SECTION("the upper wall lifted by 2 r: h follows it") {
    lat.state.y[lat.scene.n_particles + 1] += 2 * r;
    core::update_disk_positions(lat.scene, lat.state);
    const core::DamageMeasures& m3 = meter.measure(lat.scene, lat.state);
    CHECK_THAT(m3.h, WithinRel(14 * r, 1e-14));
    CHECK_THAT(m3.H_3c, WithinRel(2 * r, 1e-15));
    CHECK_THAT(m3.H_3c_over_h, WithinRel(1.0 / 7.0, 1e-14));
  }
}

TEST_CASE("measures: a never-bonded particle has beta_i 0, is not third body, and stays out of the bins",
          "[measures]") {
  // The bottom-left disk has radius r / 2: its gaps (r / 2) exceed the bonding distance, so n0 = 0; its
  // neighbours lose one bond each (40 - 3 bonds).
  Lattice lat(0, 0);
  REQUIRE(lat.state.bonds.size() == 37);
  const core::Index loose = lat.particle(0, 0);
  CHECK(lat.scene.bonds.n0[loose] == 0);
  // The bottom row's 5 bonds at beta 0.6: the three bonded particles of bin 0 have beta_i 0.6 (mean 0.6,
  // not a third body); counting the loose one at beta_i 0 would make the mean 0.45 (third body).
  for (int c = 1; c < nx; ++c) lat.set_beta(lat.up(0, c), 0.6);
  lat.set_beta(lat.right(0, 1), 0.6);
  lat.set_beta(lat.right(0, 2), 0.6);
  core::DamageMeter meter(lat.scene);
  const core::DamageMeasures& m = meter.measure(lat.scene, lat.state);
  CHECK(meter.beta_i()[loose] == 0.0);
  CHECK(meter.third_body()[loose] == 0);
  CHECK(m.third_body_particles == 0);
  for (int c = 1; c < nx; ++c) CHECK_THAT(meter.beta_i()[lat.particle(0, c)], WithinRel(0.6, 1e-15));
  CHECK(m.H_3c == 0.0);
  CHECK_THAT(m.beta, WithinRel((37.0 - 5 * 0.4) / 37.0, 1e-15));

  SECTION("all its neighbours' bonds broken: the bonded ones are third body, the loose one still not") {
    for (int c = 1; c < nx; ++c) lat.set_beta(lat.up(0, c), 0.0);
    lat.set_beta(lat.right(0, 1), 0.0);
    lat.set_beta(lat.right(0, 2), 0.0);
    const core::DamageMeasures& m2 = meter.measure(lat.scene, lat.state);
    CHECK(m2.broken_bonds == 5);
    CHECK(m2.third_body_particles == 3);
    CHECK(meter.third_body()[loose] == 0);
    CHECK_THAT(m2.H_3c, WithinRel(meter.d_mean(), 1e-15));
  }
}

TEST_CASE("measures: a scene without bonds or walls: beta 1, nothing broken, no cell figures", "[measures]") {
  test::SceneSpec spec;
  spec.particles.push_back({0.0, 0.0, r});
  spec.particles.push_back({3 * r, 0.0, r});
  core::Scene scene;
  core::State state;
  test::build(spec, scene, state);
  core::DamageMeter meter(scene);
  CHECK_FALSE(meter.has_cell());
  const core::DamageMeasures& m = meter.measure(scene, state);
  CHECK(m.beta == 1.0);
  CHECK(m.broken_bonds == 0);
  CHECK(m.third_body_particles == 0);
  CHECK(meter.beta_i()[0] == 0.0);
  CHECK(std::isnan(m.H_3c));
  CHECK(std::isnan(m.I));
}

TEST_CASE("measures: energy terms and the relative residual of the balance", "[measures][energy]") {
  Lattice lat;
  core::record_initial_energy(lat.scene, lat.state);
  CHECK(lat.state.energy.E_kin0 == 0.0);  // at rest, bonds at zero opening
  CHECK(lat.state.energy.E_stored0 == 0.0);
  core::EnergyTerms e = core::energy_terms(lat.scene, lat.state);
  CHECK(e.residual == 0.0);  // nothing happened: the scale is 0, the residual reported 0

  // One particle moving (E_kin), one bond opened by u (E_stored), some damage and contact dissipation.
  const double m0 = lat.scene.mass[0];
  lat.state.v[0] = {3.0, 4.0, 0.0};
  const double E_kin = 0.5 * m0 * 25.0;
  const core::Index k = lat.right(2, 1);
  const double u = 2e-7;
  lat.state.bonds.open_n[k] = u;
  const double E_stored = 0.5 * lat.scene.bonds.S[k] * C_n * u * u;
  lat.state.bonds.damage_dissipated = 2.0 * E_kin;
  lat.state.energy.D_contact = 3.0 * E_kin;
  lat.state.energy.W_walls = E_kin + E_stored + 5.0 * E_kin;  // balanced
  e = core::energy_terms(lat.scene, lat.state);
  CHECK_THAT(e.E_kin, WithinRel(E_kin, 1e-15));
  CHECK_THAT(e.E_stored, WithinRel(E_stored, 1e-15));
  CHECK(e.D_damage == 2.0 * E_kin);
  CHECK(e.D_contact == 3.0 * E_kin);
  CHECK(std::abs(e.residual) < 1e-15);

  // 1 % more work than the changes account for: residual 0.01 (the walls' work is the larger side).
  lat.state.energy.W_walls *= 1.01;
  e = core::energy_terms(lat.scene, lat.state);
  CHECK_THAT(e.residual, WithinRel(0.01 / 1.01, 1e-12));

  // No work at all but energy released from the initial state: the scale is the changes' side.
  lat.state.energy = {};
  lat.state.energy.E_kin0 = 2.0 * E_kin;
  lat.state.energy.E_stored0 = E_stored;
  lat.state.bonds.damage_dissipated = 0.0;
  e = core::energy_terms(lat.scene, lat.state);
  // Delta = E_kin - 2 E_kin = -E_kin (the stored part cancels), scale = |dK| = E_kin: residual 1.
  CHECK_THAT(e.residual, WithinRel(1.0, 1e-12));
}

TEST_CASE("measures: the walls' forces count the intact bonds' impulses", "[measures]") {
  Lattice lat;
  // A hand-made record of a bond between the top-left particle (body i) and the upper wall (body j),
  // pulling: R_n < 0 along n = e_y is a force -R_n / h upwards on the particle, R_n / h on the wall.
  core::BondContact c;
  c.i = lat.particle(ny - 1, 0);
  c.j = lat.scene.n_particles + 1;
  c.nx = 0.0;
  c.ny = 1.0;
  c.R_n = -2e-9;
  c.R_t = 1e-9;
  core::BondRecords bonds;
  bonds.hot.push_back(c);
  std::vector<core::WallForce> f(2);
  core::wall_forces(lat.scene, core::ContactRecords{}, bonds, f);
  CHECK(f[0].fx == 0.0);
  CHECK(f[0].fy == 0.0);
  CHECK_THAT(f[1].fy, WithinRel(-2e-9 / lat.scene.h, 1e-15));
  CHECK_THAT(f[1].fx, WithinRel(-1e-9 / lat.scene.h, 1e-15));  // t = (-n_y, n_x) = -e_x
}
