// How the implicit damage closes a step (solver.damage_scheme, docs/model.md §4.3): every state a solve returns
// meets Quad on its final operators and carries the beta the damage law gives at its own end-of-step jumps,
// on a lattice damaged by its load and on a softening bond under force control (where a beta one refresh behind
// its state would show: the displacement-driven [czm] tests impose the opening and cannot see it).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>

#include "core/nlgs.hpp"
#include "core/step.hpp"
#include "bench/cell_scene.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;
using Catch::Matchers::WithinRel;

namespace {

// beta the damage law (b = 0) gives from beta at t_n and the end-of-step jumps (docs/model.md §4.3).
double law_beta(const core::Law& law, double beta_n, double e_n, double e_t) {
  const double open = std::max(0.0, e_n);
  const double Y = law.C_n * open * open + law.C_t * e_t * e_t;
  if (!(beta_n * Y >= law.w)) return beta_n;
  return std::min(beta_n, law.w / Y);
}

// Over the bonds the step kept intact: the largest |beta - law_beta(jumps)| / beta.
double largest_beta_lag(const core::Scene& scene, const core::State& state, const std::vector<double>& beta_n) {
  double worst = 0.0;
  for (std::size_t k = 0; k < state.bonds.size(); ++k) {
    if (state.bonds.broken[k]) continue;
    const core::Law& law = scene.laws[static_cast<std::size_t>(scene.bonds.law[k])];
    const double expected = law_beta(law, beta_n[k], state.bonds.open_n[k], state.bonds.open_t[k]);
    worst = std::max(worst, std::abs(state.bonds.beta[k] - expected) / state.bonds.beta[k]);
  }
  return worst;
}

}  // namespace

TEST_CASE("damage scheme: in a sheared bonded cell every step ends meeting Quad on its final operators with the "
          "law's beta",
          "[czm][nlgs][damage]") {
  const auto scheme = GENERATE(core::DamageScheme::recheck, core::DamageScheme::fixed_point);
  INFO("scheme " << static_cast<int>(scheme));
  // A small cell with the paper's laws (294 disks between two rows, 10 MPa, Anderson at the Quad tolerance
  // 1.666e-4: tests/bench/cell_scene.hpp), the lower row set sliding at 5 m/s from rest: the rows drag the sample
  // at rest and its bonds damage from the first steps (the damage moves at a converged check in 150 of the
  // 1000 steps, measured).
  bench::Cell cell;
  bench::make_cell(cell, 0.0, 0, 294, 0.66e-3, true);
  core::Scene& scene = cell.scene;
  scene.walls[0].dof[0].value = 5.0;
  scene.solver.damage_scheme = scheme;
  const double tol = scene.solver.tol, damage_tol = scene.solver.damage_tol;
  int refreshed = 0, limited = 0, judged = 0;
  double worst_residual = 0.0, worst_mismatch = 0.0, worst_lag = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const std::vector<double> beta_n = cell.state.bonds.beta;
    REQUIRE(core::step(scene, cell.state, cell.ws) == core::StepStatus::ok);
    const core::StepStats& st = cell.ws.stats;
    INFO("step " << k << ": sweeps " << st.sweeps << ", damage passes " << st.damage_passes);
    REQUIRE(st.converged);
    CHECK_FALSE(st.quad_unmet);
    refreshed += st.damage_passes > 0 ? 1 : 0;
    // (fixed_point may stop at the refresh limit, its beta then behind by more than damage_tol: counted, not judged)
    if (st.refresh_limited) {
      ++limited;
      continue;
    }
    worst_lag = std::max(worst_lag, largest_beta_lag(scene, cell.state, beta_n));
    // The final records are the solve's when no bond broke (a broken bond's record is dropped at the step's end):
    // their Quad residual at the end velocities, taken afresh, is the solve's last one.
    if (st.bonds_broken == 0) {
      ++judged;
      const double fresh = core::nlgs_check(cell.ws.contacts.hot, cell.ws.bonds.hot, cell.ws.bodies).residual;
      worst_residual = std::max(worst_residual, fresh);
      worst_mismatch = std::max(worst_mismatch, std::abs(fresh - st.residual));
    }
  }
  INFO("steps whose damage moved " << refreshed << ", at the refresh limit " << limited << ", judged " << judged
                                   << "; bonds broken " << cell.state.bonds.n_broken << " of " << cell.state.bonds.size());
  CHECK(refreshed > 100);
  CHECK(judged > 800);
  if (scheme == core::DamageScheme::recheck) CHECK(limited == 0);
  // Quad on the final operators: the solve's last check was taken on them (the accelerated solve's velocities are
  // then recomputed from the impulses, a rounding of the same state: measured equal).
  CHECK(worst_residual < tol);
  CHECK(worst_mismatch < 1e-6 * tol);
  // beta lags the law at its own end-of-step jumps by at most damage_tol (a smaller move is not applied), up to
  // the rounding of the jumps re-measured at the step's end.
  CHECK(worst_lag <= damage_tol * (1.0 + 1e-6));
}

TEST_CASE("damage scheme: a bond pulled by a constant force overshoots onto its softening branch and ends at the "
          "closed-form beta",
          "[czm][nlgs][damage]") {
  const auto scheme = GENERATE(core::DamageScheme::recheck, core::DamageScheme::fixed_point);
  INFO("scheme " << static_cast<int>(scheme));
  // A particle bonded to a fixed wall disk, pulled away along the bond by a constant force F = f S sigma_c
  // (gravity), from rest: it overshoots its static opening, softens the bond (beta = (u_c / u)^2 past u_c,
  // traction S C_n u_c^4 / u^3) and stops where the force's work equals the traction's:
  //   f x = 1 - 1 / (2 x^2),  x = u_max / u_c  (a root for 1/2 < f < sqrt(8/27)),
  // then vibrates on the unloading line of beta = 1 / x^2 without damaging further (theta 1/2: no damping).
  constexpr double r = 1e-3, depth = 1e-3, rho = 1750.0;
  core::Law law = test::paper_czm();
  law.d_w = 0.0;
  const double S = depth * r / 2.0;  // m^2, r r / (r + r) L_z
  const double sigma_c = std::sqrt(law.w * law.C_n), u_c = std::sqrt(law.w / law.C_n);
  const double m = rho * M_PI * r * r * depth;
  const double f = 0.52;
  test::SceneSpec spec;
  spec.particles.push_back({2 * r, 0.0, r});
  test::WallSpec wall;
  wall.disks.push_back({0.0, 0.0, r});
  wall.law = law;
  spec.walls.push_back(wall);
  spec.sample_law = law;
  spec.rho = rho;
  spec.depth = depth;
  spec.gx = f * S * sigma_c / m;
  const double period = 2.0 * M_PI * std::sqrt(m / (S * law.C_n));  // s, of the intact bond
  spec.h = period / 4000.0;
  spec.solver.tol = 1e-10;
  spec.solver.damage_scheme = scheme;
  spec.solver.acceleration = core::Acceleration::none;
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  test::build(spec, scene, state);
  REQUIRE(state.bonds.size() == 1);
  // The closed form: Newton on g(x) = f x^3 - x^2 + 1/2 from x = 1 (the smaller root above 1).
  double x = 1.0;
  for (int k = 0; k < 50; ++k) x -= (f * x * x * x - x * x + 0.5) / (3.0 * f * x * x - 2.0 * x);
  REQUIRE(x > 1.0);
  REQUIRE(x < 1.2);
  double u_max = 0.0, worst_lag = 0.0, beta_prev = 1.0;
  bool healed = false;
  for (int k = 0; k < 12000; ++k) {  // three periods
    const std::vector<double> beta_n = state.bonds.beta;
    REQUIRE(core::step(scene, state, ws) == core::StepStatus::ok);
    REQUIRE(ws.stats.converged);
    REQUIRE_FALSE(state.bonds.broken[0]);
    u_max = std::max(u_max, state.bonds.open_n[0]);
    worst_lag = std::max(worst_lag, largest_beta_lag(scene, state, beta_n));
    healed = healed || state.bonds.beta[0] > beta_prev;
    beta_prev = state.bonds.beta[0];
  }
  INFO("x " << x << ": u_max / u_c " << u_max / u_c << ", beta " << state.bonds.beta[0] << " against " << 1.0 / (x * x));
  CHECK_FALSE(healed);
  CHECK(worst_lag <= scene.solver.damage_tol * (1.0 + 1e-6));
  // The time discretisation (4000 steps a period) and beta's sensitivity to f near the critical force
  // (d beta / d f = -5) leave a relative error of about 1e-4 (measured); 1e-3 allows for it.
  CHECK_THAT(u_max / u_c, WithinRel(x, 1e-3));
  CHECK_THAT(state.bonds.beta[0], WithinRel(1.0 / (x * x), 1e-3));
}
