// Measures of a state: kinetic energy, the forces on the walls, the energy budget's terms, and the damage
// measures of the tribological cell (beta_i, beta, third body, H_3c, I).
#include "core/measure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

EnergyTerms energy_terms(const Scene& scene, const State& state) {
  const EnergyBudget& b = state.energy;
  EnergyTerms e;
  e.W_walls = b.W_walls;
  e.W_gravity = b.W_gravity;
  e.E_kin = kinetic_energy(scene, state);
  e.E_stored = state.bonds.empty() ? 0.0 : stored_energy(scene, state.bonds);
  e.D_damage = state.bonds.damage_dissipated;
  e.D_contact = b.D_contact;
  e.E_regap = state.bonds.regap_energy;
  e.D_theta = state.bonds.theta_dissipated;
  // Relative defect of W = Delta, scaled by the larger side in magnitude (0 when both are 0).
  const double dK = e.E_kin - b.E_kin0, dS = e.E_stored - b.E_stored0;
  const double work = e.W_walls + e.W_gravity + e.E_regap;
  const double change = dK + dS + e.D_damage + e.D_contact + e.D_theta;
  const double scale = std::max(std::abs(e.W_walls) + std::abs(e.W_gravity) + std::abs(e.E_regap),
                                std::abs(dK) + std::abs(dS) + std::abs(e.D_damage) + std::abs(e.D_contact) +
                                    std::abs(e.D_theta));
  e.residual = scale > 0.0 ? (work - change) / scale : 0.0;
  e.error = scale > 0.0 ? (std::abs(e.E_regap) + std::abs(e.D_theta) + std::abs(work - change)) / scale : 0.0;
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
    const Index a = bonds.disk_a[k], b = bonds.disk_b[k];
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
  const bool has_n0 = bonds.n0.size() == beta_i_.size();
  for (Index i = 0; i < np; ++i) {
    const std::int32_t n0 = has_n0 ? bonds.n0[i] : 0;
    beta_i_[i] = n0 > 0 ? beta_i_[i] / n0 : 0.0;
    third_[i] = n0 > 0 && intact_[i] == 0;
    third += third_[i];
  }
  m_.third_body_particles = third;

  if (!has_cell()) {
    m_.H_3c = m_.h = m_.H_3c_over_h = m_.I = nan;
    return m_;
  }

  // The band between the lower wall's top and the upper wall's bottom, in bins of height d.
  const Wall& lw = scene.walls[static_cast<std::size_t>(lower_)];
  const Wall& uw = scene.walls[static_cast<std::size_t>(upper_)];
  double y0 = -std::numeric_limits<double>::infinity(), y1 = std::numeric_limits<double>::infinity();
  for (Index k = lw.first_disk; k < lw.first_disk + lw.disk_count; ++k) y0 = std::max(y0, state.disk_y[k] + scene.r[k]);
  for (Index k = uw.first_disk; k < uw.first_disk + uw.disk_count; ++k) y1 = std::min(y1, state.disk_y[k] - scene.r[k]);
  const std::size_t n_bins =
      d_ > 0.0 && y1 > y0 ? static_cast<std::size_t>(std::ceil((y1 - y0) / d_)) : std::size_t{1};
  if (bin_sum_.size() < n_bins) {
    bin_sum_.resize(n_bins);
    bin_count_.resize(n_bins);
  }
  std::fill(bin_sum_.begin(), bin_sum_.begin() + static_cast<std::ptrdiff_t>(n_bins), 0.0);
  std::fill(bin_count_.begin(), bin_count_.begin() + static_cast<std::ptrdiff_t>(n_bins), 0);

  // Mean beta_i of the bonded particles per bin (centres below the first bin in it, above the last in it).
  const double inv_d = d_ > 0.0 ? 1.0 / d_ : 0.0;
  const auto last = static_cast<double>(n_bins - 1);
  for (Index i = 0; i < np; ++i) {
    if (!has_n0 || bonds.n0[i] == 0) continue;
    const double u = std::clamp(std::floor((state.y[i] - y0) * inv_d), 0.0, last);
    const auto bin = static_cast<std::size_t>(u);
    bin_sum_[bin] += beta_i_[i];
    ++bin_count_[bin];
  }

  // H_3c: the contiguous run of bins from the lower wall with mean beta_i < 0.5.
  std::size_t run = 0;
  while (run < n_bins && bin_count_[run] > 0 && bin_sum_[run] < 0.5 * bin_count_[run]) ++run;
  m_.H_3c = static_cast<double>(run) * d_;
  m_.h = state.y[np + upper_] - state.y[np + lower_];
  m_.H_3c_over_h = m_.h > 0.0 ? m_.H_3c / m_.h : nan;

  // I = V / H_3c sqrt(rho d^2 / P) (eq. 21).
  const double V = std::abs(state.v[np + lower_].vx - state.v[np + upper_].vx);
  m_.I = m_.H_3c > 0.0 && P_ > 0.0 ? V / m_.H_3c * std::sqrt(scene.material.rho * d_ * d_ / P_) : nan;
  return m_;
}

}  // namespace tribo::core
