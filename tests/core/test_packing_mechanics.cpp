// The NSCD solver on dense packings: isostatic coordination of a compressed frictionless packing, and
// the Quad residual reported on a dense loaded packing.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "core/measure.hpp"
#include "core/nlgs.hpp"
#include "core/step.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;

namespace {

struct Compressed {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
};

// `count` frictionless polydisperse disks (r in 1 mm (1 +- 0.2)) between two frictionless rough walls,
// periodic in x, no gravity; the lower wall is fixed, the upper one pressed down with `force`.
void compressed_packing(Compressed& c, int count, double force, double tol,
                        core::Acceleration accel = core::Acceleration::anderson) {
  const double r = 1e-3, width = 30e-3;
  const int n_wall = 15;
  core::RandomPackingParams p;
  p.count = count;
  p.r_mean = r;
  p.r_spread = 0.2;
  p.width = width;
  p.seed = 7;
  // Band height for an initial area fraction of 0.78 (loose: the load compacts it).
  const double area = count * M_PI * r * r * (1.0 + p.r_spread * p.r_spread / 3.0);
  const double height = area / (width * 0.78);
  p.y_min = r;
  p.y_max = r + height;
  core::DiskSet lower = core::wall_row(n_wall, r, width, 0.0);
  core::DiskSet upper = core::wall_row(n_wall, r, width, p.y_max + r);
  core::DiskSet obstacles = lower;
  obstacles.x.insert(obstacles.x.end(), upper.x.begin(), upper.x.end());
  obstacles.y.insert(obstacles.y.end(), upper.y.begin(), upper.y.end());
  obstacles.r.insert(obstacles.r.end(), upper.r.begin(), upper.r.end());
  core::SceneInput in;
  in.particles = core::dense_random_packing(p, obstacles);
  core::WallInput lw{"lower", lower, {}, 0.0, 0.0, {}};
  core::WallInput uw{"upper", upper, {}, 0.0, 0.0, {}};
  uw.dof[1] = {core::DofMode::force, -force};
  in.walls = {lw, uw};
  in.material.rho = 1000.0;
  in.depth = 1e-3;
  in.period_x = width;
  in.h = 2e-5;
  in.solver.tol = tol;
  in.solver.max_sweeps = 20000;
  in.solver.acceleration = accel;
  core::assemble(in, c.scene, c.state);
}

}  // namespace

TEST_CASE("a compressed frictionless packing is isostatic: coordination 4 without rattlers", "[packing][slow]") {
  // Compacted with plain sweeps and with Anderson acceleration: each path jams into a configuration of its own.
  const auto accel = GENERATE(core::Acceleration::none, core::Acceleration::anderson);
  INFO("acceleration " << static_cast<int>(accel));
  Compressed c;
  const int count = 300;
  compressed_packing(c, count, 1.0, 1e-6, accel);
  const core::Scene& scene = c.scene;
  // Compact until the upper wall is at rest and carries the load (rigid disks with inelastic impacts come
  // to rest at jamming; rattlers may keep drifting inside their cages, which does not matter here).
  const core::Index upper = scene.n_particles + 1;
  std::vector<core::WallForce> forces(scene.walls.size());
  int steps = 0;
  double v_wall = 0.0, f_wall = 0.0;
  for (; steps < 20000; ++steps) {
    REQUIRE(core::step(scene, c.state, c.ws) == core::StepStatus::ok);
    if (steps < 2000 || steps % 100 != 0) continue;
    core::wall_forces(scene, c.ws.contacts, c.ws.bonds, forces);
    v_wall = c.state.v[upper].vy;
    f_wall = forces[1].fy;
    if (std::abs(v_wall) < 1e-7 && std::abs(f_wall - 1.0) < 1e-4) break;
  }
  INFO("steps " << steps << ", upper wall v_y " << v_wall << " m/s, contact force on it " << f_wall << " N");
  REQUIRE(std::abs(v_wall) < 1e-7);
  REQUIRE(std::abs(f_wall - 1.0) < 1e-4);  // static equilibrium of the pressed wall

  // Force-carrying contacts: R_n above 1e-4 of the mean of the active ones. The solve is converged to a tolerance
  // of 1e-6, so a contact the exact solution leaves unloaded may carry about that much of the mean (measured
  // with Anderson acceleration and no FMA: two contacts between 1e-6 and 1e-4 of it); a contact of a jammed
  // packing carrying less than 1e-4 of the mean for real is rare (the force distribution vanishes at 0).
  const core::ContactRecords& set = c.ws.contacts;
  double sum = 0.0;
  int n_pos = 0;
  for (const auto& k : set.hot) {
    if (k.R_n > 0.0) {
      sum += k.R_n;
      ++n_pos;
    }
  }
  REQUIRE(n_pos > 0);
  const double threshold = 1e-4 * sum / n_pos;
  std::vector<char> carrying(set.hot.size());
  for (std::size_t k = 0; k < set.hot.size(); ++k) carrying[k] = set.hot[k].R_n > threshold;

  // Rattlers: remove, repeatedly, particles with fewer than 3 force-carrying contacts (a frictionless
  // disk in 2D needs 3 to be in equilibrium generically).
  const core::Index np = scene.n_particles;
  std::vector<char> kept(static_cast<std::size_t>(np), 1);
  std::vector<int> z(static_cast<std::size_t>(np));
  for (bool changed = true; changed;) {
    std::fill(z.begin(), z.end(), 0);
    for (std::size_t k = 0; k < set.hot.size(); ++k) {
      if (!carrying[k]) continue;
      const core::Index i = set.hot[k].i, j = set.hot[k].j;
      const bool ok_i = i >= np || kept[i], ok_j = j >= np || kept[j];
      if (!(ok_i && ok_j)) continue;
      if (i < np) ++z[i];
      if (j < np) ++z[j];
    }
    changed = false;
    for (core::Index i = 0; i < np; ++i) {
      if (kept[i] && z[i] < 3) {
        kept[i] = 0;
        changed = true;
      }
    }
  }
  int n_kept = 0, n_contacts = 0;
  long z_sum = 0;
  for (std::size_t k = 0; k < set.hot.size(); ++k) {
    const core::Index i = set.hot[k].i, j = set.hot[k].j;
    if (carrying[k] && (i >= np || kept[i]) && (j >= np || kept[j])) ++n_contacts;
  }
  for (core::Index i = 0; i < np; ++i) {
    if (kept[i]) {
      ++n_kept;
      z_sum += z[i];
    }
  }
  const double z_mean = static_cast<double>(z_sum) / n_kept;
  INFO("force-carrying particles " << n_kept << " of " << np << ", contacts " << n_contacts
                                    << ", mean coordination " << z_mean);
  CHECK(n_kept > count * 8 / 10);
  CHECK(std::abs(z_mean - 4.0) <= 0.2);
  // Isostaticity: one unknown force per contact, two equations per particle plus the wall's y. Exactly, for
  // the plain sweeps' packing; the accelerated path's packing (a different configuration) is isostatic with
  // FMA and has 2 contacts more without (the sanitizer build; its smallest forces are 1.7e-3 and 2.4e-3 of the
  // mean, so they carry load: a configuration with two redundant contacts, not a solver residue).
  if (accel == core::Acceleration::none) {
    CHECK(n_contacts == 2 * n_kept + 1);
  } else {
    CHECK(n_contacts >= 2 * n_kept + 1);
    CHECK(n_contacts <= 2 * n_kept + 3);
  }
}

TEST_CASE("on a dense packing under load the reported NLGS residual is below the tolerance", "[packing][nlgs]") {
  Compressed c;
  const double tol = 1.666e-4;
  compressed_packing(c, 300, 1.0, tol);
  const core::Scene& scene = c.scene;
  int max_sweeps = 0, steps_with_impulses = 0;
  double worst_rms = 0.0;
  // The wall lands on the packing and compacts it: 1000 steps of dynamic contact.
  for (int k = 0; k < 1000; ++k) {
    REQUIRE(core::step(scene, c.state, c.ws) == core::StepStatus::ok);
    const core::StepStats& s = c.ws.stats;
    REQUIRE(s.converged);
    REQUIRE(s.residual < tol);
    // The check pass, repeated independently on the solution, gives the same verdict.
    REQUIRE(core::nlgs_check(c.ws.contacts.hot, c.ws.bodies).residual < tol);
    max_sweeps = std::max(max_sweeps, s.sweeps);
    if (s.n_active == 0) continue;
    ++steps_with_impulses;
    // The laws themselves at the solution (end-of-step velocities): an active frictionless contact has
    // u_n = 0, an inactive one u_n >= 0 (docs/model.md §3-4.1). Their RMS violation, in units of the RMS
    // velocity the impulses produce (Quad's QuadWR), is of the order of the tolerance.
    double violation2 = 0.0, wr2 = 0.0;
    for (const auto& ct : c.ws.contacts.hot) {
      const auto& bi = c.ws.bodies[static_cast<std::size_t>(ct.i)];
      const auto& bj = c.ws.bodies[static_cast<std::size_t>(ct.j)];
      const double u_n = ct.nx * (bj.vx - bi.vx) + ct.ny * (bj.vy - bi.vy) + ct.cnj * bj.omega -
                         ct.cni * bi.omega + ct.gap_rate;
      const double v = ct.R_n > 0.0 ? u_n : std::min(0.0, u_n);
      violation2 += v * v;
      wr2 += ct.W_nn * ct.R_n * ct.W_nn * ct.R_n;
    }
    worst_rms = std::max(worst_rms, std::sqrt(violation2 / wr2));
  }
  INFO("max sweeps " << max_sweeps << ", worst RMS law violation / QuadWR " << worst_rms);
  CHECK(steps_with_impulses > 600);
  CHECK(worst_rms < 10.0 * tol);
}
