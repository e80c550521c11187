// Measures of a state: kinetic energy, the forces on the walls, the energy budget's terms, and the damage
// measures of the tribological cell (beta_i, beta, third body, H_3c, I).
#include "core/measure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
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

void wall_forces(const Scene& scene, const ContactRecords& contacts, const BondRecords& bonds,
                 std::span<WallForce> out) {
  std::fill(out.begin(), out.end(), WallForce{});
  const Index np = scene.n_particles;
  // Impulse on body j is +R (n, t); on body i it is -R.
  auto add = [&](Index i, Index j, double nx, double ny, double R_n, double R_t) {
    const double fx = (R_n * nx - R_t * ny) / scene.h;
    const double fy = (R_n * ny + R_t * nx) / scene.h;
    if (j >= np) {
      out[j - np].fx += fx;
      out[j - np].fy += fy;
    }
    if (i >= np) {
      out[i - np].fx -= fx;
      out[i - np].fy -= fy;
    }
  };
  for (const Contact& c : contacts.hot) add(c.i, c.j, c.nx, c.ny, c.R_n, c.R_t);
  for (const BondContact& c : bonds.hot) add(c.i, c.j, c.nx, c.ny, c.R_n, c.R_t);
}

WallProfileGrid profile_grid(const Scene& scene, Index wall, double r_probe, double dx_max) {
  const Wall& w = scene.walls[static_cast<std::size_t>(wall)];
  WallProfileGrid g;
  double L = scene.period_x;
  if (!(L > 0.0)) {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (Index k = w.first_disk; k < w.first_disk + w.disk_count; ++k) {
      lo = std::min(lo, scene.offset_x[k] - scene.r[k] - r_probe);
      hi = std::max(hi, scene.offset_x[k] + scene.r[k] + r_probe);
    }
    L = hi - lo;
    g.x0 = lo;  // in the wall's frame: rolling_profile adds the wall's x
  }
  g.n = std::max(1, static_cast<int>(std::ceil(L / dx_max)));
  g.dx = L / g.n;
  return g;
}

void rolling_profile(const Scene& scene, const State& state, Index wall, double r_probe, const WallProfileGrid& g,
                     std::span<double> out) {
  const Wall& w = scene.walls[static_cast<std::size_t>(wall)];
  const bool periodic = scene.period_x > 0.0;
  // A lower wall is met from above (side +1: the highest probe centre), an upper wall from below.
  const double side = wall == scene.upper_wall ? -1.0 : 1.0;
  const double x_ref = periodic ? 0.0 : state.x[static_cast<std::size_t>(scene.n_particles + wall)];
  const double none = -side * HUGE_VAL;
  std::fill(out.begin(), out.end(), none);
  for (Index k = w.first_disk; k < w.first_disk + w.disk_count; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double reach = scene.r[kk] + r_probe, xc = state.disk_x[kk], yc = state.disk_y[kk];
    const long j0 = static_cast<long>(std::ceil((xc - reach - x_ref - g.x0) / g.dx - 0.5));
    const long j1 = static_cast<long>(std::floor((xc + reach - x_ref - g.x0) / g.dx - 0.5));
    for (long j = j0; j <= j1; ++j) {
      long jj = j;
      if (periodic) {
        jj %= g.n;
        if (jj < 0) jj += g.n;
      } else if (j < 0 || j >= g.n) {
        continue;
      }
      const double dx = x_ref + g.x0 + (static_cast<double>(j) + 0.5) * g.dx - xc;
      const double q = reach * reach - dx * dx;
      if (q < 0.0) continue;
      const double c = yc + side * std::sqrt(q);
      double& o = out[static_cast<std::size_t>(jj)];
      o = side > 0.0 ? std::max(o, c) : std::min(o, c);
    }
  }
  // Samples out of every disk's reach (a gap wider than the probe): the deepest reached value.
  double deepest = -none;
  for (const double c : out) {
    if (c != none) deepest = side > 0.0 ? std::min(deepest, c) : std::max(deepest, c);
  }
  for (double& c : out) {
    if (c == none) c = deepest;
  }
}

WallRoughness wall_roughness(const Scene& scene, const State& state, Index wall, double r_probe) {
  const WallProfileGrid g = profile_grid(scene, wall, r_probe, r_probe / 1024.0);  // valley depth to ~0.1 %
  std::vector<double> c(static_cast<std::size_t>(g.n));
  rolling_profile(scene, state, wall, r_probe, g, c);
  WallRoughness out;
  const auto [lo, hi] = std::minmax_element(c.begin(), c.end());
  out.peak_to_valley = *hi - *lo;
  const bool periodic = scene.period_x > 0.0;
  double steepest = 0.0;
  for (int j = 0; j + 1 < g.n || (periodic && j < g.n && g.n > 1); ++j) {
    const double dc = c[static_cast<std::size_t>((j + 1) % g.n)] - c[static_cast<std::size_t>(j)];
    steepest = std::max(steepest, std::abs(dc) / g.dx);
  }
  out.steepest_deg = std::atan(steepest) * 180.0 / std::numbers::pi;
  return out;
}

double lower_wall_slip(const Scene& scene, const State& state, const ContactRecords& contacts) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (scene.lower_wall < 0 || scene.upper_wall < 0) return nan;
  const Index np = scene.n_particles, lw = np + scene.lower_wall;
  const double v_lw = state.v[static_cast<std::size_t>(lw)].vx;
  const double V = v_lw - state.v[static_cast<std::size_t>(np + scene.upper_wall)].vx;
  if (V == 0.0) return nan;
  double sum = 0.0;
  std::size_t n = 0;
  for (const Contact& c : contacts.hot) {
    if (c.R_n == 0.0 && c.R_t == 0.0) continue;
    const Index p = c.i == lw ? c.j : c.j == lw ? c.i : -1;
    if (p < 0 || p >= np) continue;
    sum += state.v[static_cast<std::size_t>(p)].vx;
    ++n;
  }
  return n > 0 ? (v_lw - sum / static_cast<double>(n)) / V : nan;
}

double heat_deficit(const State& state) {
  double c = 0.0;
  for (const double x : state.contacts.cand_deficit) c += x;
  for (const double x : state.bonds.deficit) c += x;
  return c;
}

EnergyTerms energy_terms(const Scene& scene, const State& state) {
  const EnergyBudget& b = state.energy;
  EnergyTerms e;
  e.W_walls = b.W_walls;
  e.W_gravity = b.W_gravity;
  e.E_kin = kinetic_energy(scene, state);
  e.E_stored = state.bonds.empty() ? 0.0 : stored_energy(scene, state.bonds);
  e.D_damage = state.bonds.damage_dissipated;
  e.D_contact = b.D_contact;
  e.E_coh = b.E_coh;
  e.E_regap = state.bonds.regap_energy;
  e.D_theta = state.bonds.theta_dissipated;
  // Relative defect of W = Delta, scaled by the larger side in magnitude (0 when both are 0).
  const double dK = e.E_kin - b.E_kin0, dS = e.E_stored - b.E_stored0;
  const double work = e.W_walls + e.W_gravity + e.E_regap;
  const double change = dK + dS + e.D_damage + e.D_contact + e.D_theta + e.E_coh;
  const double scale = std::max(std::abs(e.W_walls) + std::abs(e.W_gravity) + std::abs(e.E_regap),
                                std::abs(dK) + std::abs(dS) + std::abs(e.D_damage) + std::abs(e.D_contact) +
                                    std::abs(e.D_theta) + std::abs(e.E_coh));
  if (state.heat.enabled()) {
    e.D_deferred = heat_deficit(state);
    e.D_unrepaid = state.heat.deficit_lost;
  }
  e.residual = scale > 0.0 ? (work - change) / scale : 0.0;
  e.error = scale > 0.0
                ? (std::abs(e.E_regap) + std::abs(e.D_theta) + std::abs(e.D_unrepaid) + std::abs(work - change)) / scale
                : 0.0;
  return e;
}

void record_initial_energy(const Scene& scene, State& state) {
  state.energy.E_kin0 = kinetic_energy(scene, state);
  state.energy.E_stored0 = state.bonds.empty() ? 0.0 : stored_energy(scene, state.bonds);
}

DamageMeter::DamageMeter(const Scene& scene)
    : lower_(scene.lower_wall), upper_(scene.upper_wall) {
  const auto np = static_cast<std::size_t>(scene.n_particles);
  beta_i_.assign(np, 0.0);
  intact_.assign(np, 0);
  third_.assign(np, 0);
  // d: the particles' mean diameter (the bins' height).
  double sum_r = 0.0;
  for (Index i = 0; i < scene.n_particles; ++i) sum_r += scene.r[i];
  d_ = np > 0 ? 2.0 * sum_r / static_cast<double>(np) : 0.0;
  // The walls' rolling profiles for a mean particle, sampled every d / 32.
  if (has_cell() && d_ > 0.0) {
    grid_l_ = profile_grid(scene, lower_, 0.5 * d_, d_ / 32.0);
    grid_u_ = profile_grid(scene, upper_, 0.5 * d_, d_ / 32.0);
    floor_.assign(static_cast<std::size_t>(grid_l_.n), 0.0);
    ceiling_.assign(static_cast<std::size_t>(grid_u_.n), 0.0);
  }
  // P: the upper wall's applied force over L L_z, L the period or the span of the wall's disks.
  if (upper_ >= 0) {
    const Wall& w = scene.walls[static_cast<std::size_t>(upper_)];
    double L = scene.period_x;
    if (!(L > 0.0) && w.disk_count > 0) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (Index k = w.first_disk; k < w.first_disk + w.disk_count; ++k) {
        lo = std::min(lo, scene.offset_x[k] - scene.r[k]);
        hi = std::max(hi, scene.offset_x[k] + scene.r[k]);
      }
      L = hi - lo;
    }
    if (w.dof[1].mode == DofMode::force && L > 0.0) P_ = std::abs(w.dof[1].value) / (L * scene.depth);
  }
}

const DamageMeasures& DamageMeter::measure(const Scene& scene, const State& state) {
  const BondTopology& topo = scene.bonds;
  const BondSet& bonds = state.bonds;
  const Index np = scene.n_particles;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // beta_i (eq. 18): sum of the bonds' beta per particle over n0; global beta (eq. 19) on the way.
  std::fill(beta_i_.begin(), beta_i_.end(), 0.0);
  std::fill(intact_.begin(), intact_.end(), 0);
  double beta_sum = 0.0;
  const std::size_t nbonds = bonds.size();
  for (std::size_t k = 0; k < nbonds; ++k) {
    if (bonds.broken[k]) continue;
    const double beta = bonds.beta[k];
    const Index a = topo.disk_a[k], b = topo.disk_b[k];
    beta_sum += beta;
    if (a < np) {
      beta_i_[a] += beta;
      ++intact_[a];
    }
    if (b < np) {
      beta_i_[b] += beta;
      ++intact_[b];
    }
  }
  m_.beta = nbonds > 0 ? beta_sum / static_cast<double>(nbonds) : 1.0;
  m_.broken_bonds = bonds.n_broken;

  // Normalize by n0, flag the third body.
  Index third = 0;
  const bool has_n0 = topo.n0.size() == beta_i_.size();
  for (Index i = 0; i < np; ++i) {
    const std::int32_t n0 = has_n0 ? topo.n0[i] : 0;
    beta_i_[i] = n0 > 0 ? beta_i_[i] / n0 : 0.0;
    third_[i] = n0 > 0 && intact_[i] == 0;
    third += third_[i];
  }
  m_.third_body_particles = third;

  if (!has_cell() || grid_l_.n == 0 || grid_u_.n == 0) {  // (no particles: no mean diameter, no bins)
    m_.H_3c = m_.H_3c_d = m_.h = m_.H_3c_over_h = m_.I = nan;
    return m_;
  }

  // The band between the walls' rolling profiles, in bins of height d that follow the lower wall's.
  const double r_probe = 0.5 * d_;
  rolling_profile(scene, state, lower_, r_probe, grid_l_, floor_);
  rolling_profile(scene, state, upper_, r_probe, grid_u_, ceiling_);
  const bool periodic = scene.period_x > 0.0;
  // A profile at x (linear between samples; periodic, or held at the ends).
  const auto at = [&](const WallProfileGrid& g, const std::vector<double>& c, Index wall, double x) {
    const double x_ref = periodic ? 0.0 : state.x[static_cast<std::size_t>(np + wall)];
    double u = (x - x_ref - g.x0) / g.dx - 0.5;
    if (periodic) {
      u -= g.n * std::floor(u / g.n);
    } else {
      u = std::clamp(u, 0.0, static_cast<double>(g.n - 1));
    }
    const auto j = std::min(static_cast<std::size_t>(u), static_cast<std::size_t>(g.n - 1));
    const std::size_t j1 = periodic ? (j + 1) % static_cast<std::size_t>(g.n) : std::min(j + 1, static_cast<std::size_t>(g.n - 1));
    const double f = u - static_cast<double>(j);
    return c[j] + f * (c[j1] - c[j]);
  };
  double widest = 0.0;
  for (std::size_t j = 0; j < static_cast<std::size_t>(grid_u_.n); ++j) {
    const double x = (periodic ? 0.0 : state.x[static_cast<std::size_t>(np + upper_)]) + grid_u_.x0 +
                     (static_cast<double>(j) + 0.5) * grid_u_.dx;
    widest = std::max(widest, ceiling_[j] - at(grid_l_, floor_, lower_, x));
  }
  const std::size_t n_bins =
      d_ > 0.0 && widest > 0.0 ? static_cast<std::size_t>(std::floor((widest + r_probe) / d_)) + 1 : std::size_t{1};
  if (bin_sum_.size() < n_bins) {
    bin_sum_.resize(n_bins);
    bin_count_.resize(n_bins);
  }
  std::fill(bin_sum_.begin(), bin_sum_.begin() + static_cast<std::ptrdiff_t>(n_bins), 0.0);
  std::fill(bin_count_.begin(), bin_count_.begin() + static_cast<std::ptrdiff_t>(n_bins), 0);

  // Mean beta_i of the bonded particles per bin (below the first bin in it, above the last in it).
  const double inv_d = d_ > 0.0 ? 1.0 / d_ : 0.0;
  const auto last = static_cast<double>(n_bins - 1);
  for (Index i = 0; i < np; ++i) {
    if (!has_n0 || topo.n0[i] == 0) continue;
    const double height = state.y[i] - at(grid_l_, floor_, lower_, state.x[i]) + r_probe;
    const double u = std::clamp(std::floor(height * inv_d), 0.0, last);
    const auto bin = static_cast<std::size_t>(u);
    bin_sum_[bin] += beta_i_[i];
    ++bin_count_[bin];
  }

  // H_3c: the contiguous run of bins from the lower wall with mean beta_i < 0.5.
  std::size_t run = 0;
  while (run < n_bins && bin_count_[run] > 0 && bin_sum_[run] < 0.5 * bin_count_[run]) ++run;
  m_.H_3c = static_cast<double>(run) * d_;
  m_.H_3c_d = static_cast<double>(run);
  const Wall& lw = scene.walls[static_cast<std::size_t>(lower_)];
  const Wall& uw = scene.walls[static_cast<std::size_t>(upper_)];
  m_.h = state.y[np + upper_] + uw.line_y - (state.y[np + lower_] + lw.line_y);
  m_.H_3c_over_h = m_.h > 0.0 ? m_.H_3c / m_.h : nan;

  // I = V / H_3c sqrt(rho d^2 / P) (eq. 21).
  const double V = std::abs(state.v[np + lower_].vx - state.v[np + upper_].vx);
  m_.I = m_.H_3c > 0.0 && P_ > 0.0 ? V / m_.H_3c * std::sqrt(scene.material.rho * d_ * d_ / P_) : nan;
  return m_;
}

}  // namespace tribo::core
