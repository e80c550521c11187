// Disk packings: square lattices, wall rows and dense random polydisperse packings relaxed with FIRE.
#include "core/packing.hpp"

#include "core/stop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

// Bitwise determinism: no contraction of a * b + c into a fused multiply-add, whatever -march says (GCC
// contracts by default in C++ when the target has FMA, which changes the packing's last bits).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

namespace tribo::core {

DiskSet square_lattice(int nx, int ny, double r, double x0, double y0) {
  if (nx < 0 || ny < 0 || !(r > 0.0)) {
    throw std::invalid_argument("square_lattice: needs nx, ny >= 0 and r > 0");
  }
  DiskSet s;
  const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  s.x.reserve(n);
  s.y.reserve(n);
  s.r.assign(n, r);
  // Row by row (y then x), pitch 2r: neighbours touch with a gap of 0 up to round-off.
  const double pitch = 2.0 * r;  // m
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      s.x.push_back(x0 + pitch * i);
      s.y.push_back(y0 + pitch * j);
    }
  }
  return s;
}

DiskSet wall_row(int count, double r, double length, double y0) {
  if (count < 1 || !(r > 0.0) || !(length > 0.0)) {
    throw std::invalid_argument("wall_row: needs count >= 1, r > 0 and length > 0");
  }
  DiskSet s;
  s.x.reserve(static_cast<std::size_t>(count));
  s.y.assign(static_cast<std::size_t>(count), y0);
  s.r.assign(static_cast<std::size_t>(count), r);
  // x_k = (k + 1/2) length / count, written (2k + 1) length / (2 count) for a single rounding of each step.
  for (int k = 0; k < count; ++k) {
    s.x.push_back((2.0 * k + 1.0) * length / (2.0 * count));
  }
  return s;
}

namespace {

// xoshiro256** seeded by splitmix64: the same stream of 64-bit words on every machine.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& w : s_) {
      seed += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      w = z ^ (z >> 31);
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1): the top 53 bits scaled exactly, no library distribution involved.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  static std::uint64_t rotl(std::uint64_t v, int k) { return (v << k) | (v >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

// The relaxation problem: disks pushed apart by the harmonic energy E = sum delta^2 / 2 (delta the
// overlap of a pair, of a disk with a wall line or with a fixed obstacle disk), minimized with FIRE.
// Unit mass and stiffness: the fictitious time is dimensionless, forces have the unit of length.
class Relaxation {
 public:
  Relaxation(const RandomPackingParams& p, const DiskSet& obstacles, std::vector<double> r)
      : p_(p), r_(std::move(r)), n_(r_.size()) {
    r_max_ = *std::max_element(r_.begin(), r_.end());
    r_min_ = *std::min_element(r_.begin(), r_.end());
    skin_ = 0.6 * p.r_mean;

    // Keep only the obstacles that can reach the band; wrap them into the period.
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      const double reach = obstacles.r[k] + 2.0 * r_max_ + skin_;  // m
      if (obstacles.y[k] < p.y_min - reach || obstacles.y[k] > p.y_max + reach) continue;
      ox_.push_back(p.periodic_x ? wrap(obstacles.x[k]) : obstacles.x[k]);
      oy_.push_back(obstacles.y[k]);
      or_.push_back(obstacles.r[k]);
    }
    const double ro_max = or_.empty() ? 0.0 : *std::max_element(or_.begin(), or_.end());  // m

    // Cell grid: a cell is at least the largest cut-off, so neighbours lie in the 3 x 3 block around.
    const double cut = std::max(2.0 * r_max_, r_max_ + ro_max) + skin_;  // m
    if (p.periodic_x && p.width < 2.0 * cut) {
      throw std::invalid_argument("dense_random_packing: width must be at least 4 r_max + 2 skin");
    }
    grid_y0_ = p.y_min;
    double grid_y1 = p.y_max;  // m
    for (std::size_t k = 0; k < oy_.size(); ++k) {
      grid_y0_ = std::min(grid_y0_, oy_[k]);
      grid_y1 = std::max(grid_y1, oy_[k]);
    }
    // At least `cut` wide, and at most a few cells per disk (a sparse packing gets larger cells).
    double fx = std::max(1.0, std::floor(p.width / cut)), fy = std::max(1.0, std::floor((grid_y1 - grid_y0_) / cut));
    const double max_cells = std::max(64.0, 4.0 * static_cast<double>(n_ + oy_.size()));
    if (fx * fy > max_cells) {
      const double shrink = std::sqrt(fx * fy / max_cells);
      fx = std::max(std::min(fx, 3.0), std::floor(fx / shrink));  // keep 3 columns when there were
      fy = std::max(1.0, std::floor(fy / shrink));
    }
    fx = std::min(fx, max_cells);  // when one side could not shrink, the other takes it all
    fy = std::min(fy, std::max(1.0, std::floor(max_cells / fx)));
    ncx_ = static_cast<int>(fx);
    ncy_ = static_cast<int>(fy);
    cell_w_ = p.width / ncx_;
    cell_h_ = (grid_y1 - grid_y0_) / ncy_;
    cell_start_.assign(static_cast<std::size_t>(ncx_) * ncy_ + 1, 0);

    x_.resize(n_);
    y_.resize(n_);
    fx_.assign(n_, 0.0);
    fy_.assign(n_, 0.0);
    vx_.assign(n_, 0.0);
    vy_.assign(n_, 0.0);
    x_ref_.resize(n_);
    y_ref_.resize(n_);
  }

  std::vector<double>& x() { return x_; }
  std::vector<double>& y() { return y_; }
  const std::vector<double>& r() const { return r_; }

  // Minimum image of a separation in x, m.
  double image(double dx) const {
    if (!p_.periodic_x) return dx;
    if (dx > 0.5 * p_.width) return dx - p_.width;
    if (dx < -0.5 * p_.width) return dx + p_.width;
    return dx;
  }

  // A position brought back into [0, width).
  double wrap(double x) const {
    if (x >= p_.width) {
      x -= p_.width;
    } else if (x < 0.0) {
      x += p_.width;
      if (x >= p_.width) x = 0.0;
    }
    return x;
  }

  // Relax with FIRE (Bitzek et al. 2006, with the FIRE 2.0 half-step correction of Guenole et al.
  // 2020) until every overlap is at most `target` of the smaller radius. Returns false when the
  // packing jams (forces balanced with overlaps left) or max_iterations more iterations are used.
  bool relax(double target, int& iterations) {
    constexpr int n_min = 5;
    constexpr double f_inc = 1.1, f_dec = 0.5, alpha_start = 0.1, f_alpha = 0.99;
    constexpr double dt_start = 0.1, dt_max = 0.5, dt_min = 1.0e-3;  // -, fictitious time
    // Jammed: every net force below 1e-3 of the largest overlap (or of the target overlap).
    constexpr double balance_ratio = 1.0e-3;                        // -
    const double f_jam = 1.0e-3 * target * r_min_;                  // m, balanced-force floor

    double dt = dt_start, alpha = alpha_start;
    int n_positive = 0, used = 0;
    capped_ = false;
    std::fill(vx_.begin(), vx_.end(), 0.0);
    std::fill(vy_.begin(), vy_.end(), 0.0);
    build_neighbours();
    while (used < p_.max_iterations) {
      ++used;
      ++iterations;
      if ((used & 255) == 0) throw_if_stop_requested("while generating the random packing");
      if (needs_rebuild()) build_neighbours();
      const Forces f = compute_forces();
      if (f.max_relative_overlap <= target) return true;
      jam_overlap_ = f.max_relative_overlap;
      const double f_balanced = std::max(f_jam, balance_ratio * f.max_overlap);  // m
      if (f.max_force2 < f_balanced * f_balanced) return false;

      // FIRE: power test, then time-step and mixing adaptation.
      double power = 0.0, v2 = 0.0, f2 = 0.0;
      for (std::size_t i = 0; i < n_; ++i) {
        power += fx_[i] * vx_[i] + fy_[i] * vy_[i];
      }
      if (power > 0.0) {
        if (++n_positive > n_min) {
          dt = std::min(dt * f_inc, dt_max);
          alpha *= f_alpha;
        }
      } else {
        n_positive = 0;
        dt = std::max(dt * f_dec, dt_min);
        alpha = alpha_start;
        for (std::size_t i = 0; i < n_; ++i) {
          x_[i] -= 0.5 * dt * vx_[i];
          y_[i] -= 0.5 * dt * vy_[i];
          vx_[i] = 0.0;
          vy_[i] = 0.0;
        }
      }

      // Semi-implicit Euler step, velocities mixed towards the force direction.
      for (std::size_t i = 0; i < n_; ++i) {
        vx_[i] += dt * fx_[i];
        vy_[i] += dt * fy_[i];
        v2 += vx_[i] * vx_[i] + vy_[i] * vy_[i];
        f2 += fx_[i] * fx_[i] + fy_[i] * fy_[i];
      }
      const double mix = f2 > 0.0 ? alpha * std::sqrt(v2 / f2) : 0.0;
      for (std::size_t i = 0; i < n_; ++i) {
        vx_[i] = (1.0 - alpha) * vx_[i] + mix * fx_[i];
        vy_[i] = (1.0 - alpha) * vy_[i] + mix * fy_[i];
        x_[i] = p_.periodic_x ? wrap(x_[i] + dt * vx_[i]) : x_[i] + dt * vx_[i];
        y_[i] += dt * vy_[i];
      }
    }
    capped_ = true;
    return false;
  }

  // Largest overlap / smaller radius when the last relaxation stopped without reaching its target, and
  // whether it stopped on the iteration cap rather than jammed.
  double jam_overlap() const { return jam_overlap_; }
  bool capped() const { return capped_; }

  // Put every centre inside its allowed band exactly (the walls' overlaps, at most target r, vanish).
  void clamp_to_band() {
    for (std::size_t i = 0; i < n_; ++i) {
      const double line_r = p_.nest_in_obstacles ? 0.0 : r_[i];  // m
      y_[i] = std::clamp(y_[i], p_.y_min + line_r, p_.y_max - line_r);
      if (!p_.periodic_x) x_[i] = std::clamp(x_[i], r_[i], p_.width - r_[i]);
    }
  }

  // Largest overlap / smaller radius over all pairs, obstacles and walls, on a fresh neighbour list.
  double max_relative_overlap() {
    build_neighbours();
    return compute_forces().max_relative_overlap;
  }

 private:
  struct Forces {
    double max_relative_overlap = 0.0;  // -
    double max_overlap = 0.0;           // m
    double max_force2 = 0.0;            // m^2, largest |F_i|^2
  };

  int cell_x(double x) const {
    return std::clamp(static_cast<int>(std::floor(x / cell_w_)), 0, ncx_ - 1);
  }
  int cell_y(double y) const {
    return std::clamp(static_cast<int>(std::floor((y - grid_y0_) / cell_h_)), 0, ncy_ - 1);
  }

  // Verlet list: rebuilt when some disk has moved more than half the skin since the last build.
  bool needs_rebuild() const {
    const double limit2 = 0.25 * skin_ * skin_;  // m^2
    for (std::size_t i = 0; i < n_; ++i) {
      const double dx = image(x_[i] - x_ref_[i]), dy = y_[i] - y_ref_[i];
      if (dx * dx + dy * dy > limit2) return true;
    }
    return false;
  }

  // Cell list by counting sort (disks first, then obstacles as items n_ + k), then the pair lists in a
  // fixed order: disk i ascending, neighbour cells in a fixed order, items ascending in each cell.
  void build_neighbours() {
    const std::size_t n_items = n_ + ox_.size();
    item_cell_.resize(n_items);
    for (std::size_t i = 0; i < n_items; ++i) {
      const double xi = i < n_ ? x_[i] : ox_[i - n_];
      const double yi = i < n_ ? y_[i] : oy_[i - n_];
      item_cell_[i] = static_cast<std::uint32_t>(cell_y(yi) * ncx_ + cell_x(xi));
    }
    std::fill(cell_start_.begin(), cell_start_.end(), 0u);
    for (std::size_t i = 0; i < n_items; ++i) ++cell_start_[item_cell_[i] + 1];
    std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
    cell_items_.resize(n_items);
    cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n_items; ++i) {
      cell_items_[cell_fill_[item_cell_[i]]++] = static_cast<std::uint32_t>(i);
    }

    pair_i_.clear();
    pair_j_.clear();
    obst_i_.clear();
    obst_k_.clear();
    for (std::size_t i = 0; i < n_; ++i) {
      // The distinct cells of the 3 x 3 block (a narrow periodic grid would repeat some).
      const int cx = cell_x(x_[i]), cy = cell_y(y_[i]);
      std::array<int, 9> cells{};
      int n_cells = 0;
      for (int oy = -1; oy <= 1; ++oy) {
        const int ny = cy + oy;
        if (ny < 0 || ny >= ncy_) continue;
        for (int ox = -1; ox <= 1; ++ox) {
          int nx = cx + ox;
          if (p_.periodic_x) {
            nx = (nx + ncx_) % ncx_;
          } else if (nx < 0 || nx >= ncx_) {
            continue;
          }
          const int c = ny * ncx_ + nx;
          if (std::find(cells.begin(), cells.begin() + n_cells, c) == cells.begin() + n_cells) {
            cells[static_cast<std::size_t>(n_cells++)] = c;
          }
        }
      }
      // Pairs within the cut-off r_i + r_j + skin.
      for (int ci = 0; ci < n_cells; ++ci) {
        const auto c = static_cast<std::size_t>(cells[static_cast<std::size_t>(ci)]);
        for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
          const std::uint32_t j = cell_items_[s];
          const bool obstacle = j >= n_;
          if (!obstacle && j <= i) continue;
          const double xj = obstacle ? ox_[j - n_] : x_[j];
          const double yj = obstacle ? oy_[j - n_] : y_[j];
          const double rj = obstacle ? or_[j - n_] : r_[j];
          const double dx = image(xj - x_[i]), dy = yj - y_[i];
          const double cut = r_[i] + rj + skin_;  // m
          if (dx * dx + dy * dy >= cut * cut) continue;
          if (obstacle) {
            obst_i_.push_back(static_cast<std::uint32_t>(i));
            obst_k_.push_back(static_cast<std::uint32_t>(j - n_));
          } else {
            pair_i_.push_back(static_cast<std::uint32_t>(i));
            pair_j_.push_back(j);
          }
        }
      }
    }
    x_ref_ = x_;
    y_ref_ = y_;
  }

  // Forces F = -grad E in a fixed order (pairs, obstacles, then walls), and the largest overlaps.
  // A pair with delta = r_i + r_j - d > 0 pushes each disk by delta along the line of centres.
  Forces compute_forces() {
    Forces out;
    std::fill(fx_.begin(), fx_.end(), 0.0);
    std::fill(fy_.begin(), fy_.end(), 0.0);

    // Disk-disk pairs.
    for (std::size_t a = 0; a < pair_i_.size(); ++a) {
      const std::size_t i = pair_i_[a], j = pair_j_[a];
      const double dx = image(x_[j] - x_[i]), dy = y_[j] - y_[i];
      const double sum_r = r_[i] + r_[j];  // m
      const double d2 = dx * dx + dy * dy;  // m^2
      if (d2 >= sum_r * sum_r) continue;
      const double d = std::sqrt(d2);  // m
      const double delta = sum_r - d;  // m
      const double nx = d > 0.0 ? dx / d : 1.0, ny = d > 0.0 ? dy / d : 0.0;
      fx_[i] -= delta * nx;
      fy_[i] -= delta * ny;
      fx_[j] += delta * nx;
      fy_[j] += delta * ny;
      out.max_relative_overlap = std::max(out.max_relative_overlap, delta / std::min(r_[i], r_[j]));
      out.max_overlap = std::max(out.max_overlap, delta);
    }

    // Fixed obstacle disks.
    for (std::size_t a = 0; a < obst_i_.size(); ++a) {
      const std::size_t i = obst_i_[a], k = obst_k_[a];
      const double dx = image(ox_[k] - x_[i]), dy = oy_[k] - y_[i];
      const double sum_r = r_[i] + or_[k];  // m
      const double d2 = dx * dx + dy * dy;   // m^2
      if (d2 >= sum_r * sum_r) continue;
      const double d = std::sqrt(d2);  // m
      const double delta = sum_r - d;  // m
      const double nx = d > 0.0 ? dx / d : 0.0, ny = d > 0.0 ? dy / d : 1.0;
      fx_[i] -= delta * nx;
      fy_[i] -= delta * ny;
      out.max_relative_overlap = std::max(out.max_relative_overlap, delta / std::min(r_[i], or_[k]));
      out.max_overlap = std::max(out.max_overlap, delta);
    }

    // Wall lines y_min, y_max (and x = 0, width when not periodic), then the largest force.
    for (std::size_t i = 0; i < n_; ++i) {
      const double line_r = p_.nest_in_obstacles ? 0.0 : r_[i];                     // m
      const double below = p_.y_min + line_r - y_[i], above = y_[i] + line_r - p_.y_max;  // m
      double worst = 0.0;                                                                 // m
      if (below > 0.0) {
        fy_[i] += below;
        worst = below;
      }
      if (above > 0.0) {
        fy_[i] -= above;
        worst = std::max(worst, above);
      }
      if (!p_.periodic_x) {
        const double left = r_[i] - x_[i], right = x_[i] + r_[i] - p_.width;  // m
        if (left > 0.0) {
          fx_[i] += left;
          worst = std::max(worst, left);
        }
        if (right > 0.0) {
          fx_[i] -= right;
          worst = std::max(worst, right);
        }
      }
      out.max_relative_overlap = std::max(out.max_relative_overlap, worst / r_[i]);
      out.max_overlap = std::max(out.max_overlap, worst);
      out.max_force2 = std::max(out.max_force2, fx_[i] * fx_[i] + fy_[i] * fy_[i]);
    }
    return out;
  }

  const RandomPackingParams& p_;
  std::vector<double> r_;  // m
  std::size_t n_;
  double r_max_ = 0.0, r_min_ = 0.0;  // m
  double skin_ = 0.0;                 // m, Verlet-list margin
  double jam_overlap_ = 0.0;          // -
  bool capped_ = false;
  std::vector<double> ox_, oy_, or_;  // m, obstacles kept
  int ncx_ = 1, ncy_ = 1;
  double cell_w_ = 0.0, cell_h_ = 0.0, grid_y0_ = 0.0;  // m
  std::vector<std::uint32_t> cell_start_, cell_fill_, cell_items_, item_cell_;
  std::vector<std::uint32_t> pair_i_, pair_j_, obst_i_, obst_k_;
  std::vector<double> x_, y_;          // m
  std::vector<double> fx_, fy_;        // m (unit stiffness)
  std::vector<double> vx_, vy_;        // m per unit fictitious time
  std::vector<double> x_ref_, y_ref_;  // m, positions at the last neighbour build
};

// A start that jams with overlaps above this fraction of a radius is far too dense: no retry.
constexpr double retry_overlap = 3.0e-2;  // -

// Relax-and-clamp rounds tried before an attempt counts as failed (one is almost always enough).
constexpr int clamp_rounds = 10;

// The parameters a packing needs; throws std::invalid_argument with the first one that is wrong.
void check_params(const RandomPackingParams& p) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("dense_random_packing: " + what);
  };
  if (p.count < 1) fail("count must be at least 1");
  if (!(p.r_mean > 0.0)) fail("r_mean must be positive");
  if (!(p.r_spread >= 0.0 && p.r_spread < 1.0)) fail("r_spread must be in [0, 1)");
  if (!(p.width > 0.0)) fail("width must be positive");
  if (!(p.y_max - p.y_min > 2.0 * p.r_mean * (1.0 + p.r_spread))) {
    fail("y_max - y_min must exceed the largest diameter");
  }
  if (!(p.max_overlap > 0.0)) fail("max_overlap must be positive");
  if (p.max_iterations < 1) fail("max_iterations must be at least 1");
  if (p.attempts < 1) fail("attempts must be at least 1");
}

}  // namespace

DiskSet wall_row(const WallRowParams& p) {
  DiskSet s = wall_row(p.count, p.r, p.length, p.y0);
  if (!(p.r_spread >= 0.0 && p.r_spread < 1.0) || !(p.y_spread >= 0.0)) {
    throw std::invalid_argument("wall_row: needs 0 <= r_spread < 1 and y_spread >= 0");
  }
  if (p.r_spread == 0.0 && p.y_spread == 0.0) return s;
  Rng rng(p.seed);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double u = 2.0 * rng.uniform() - 1.0, v = 2.0 * rng.uniform() - 1.0;
    s.r[k] = p.r * (1.0 + p.r_spread * u);
    s.y[k] = p.y0 + p.y_spread * v;
  }
  return s;
}

std::size_t glue_into_wall(DiskSet& particles, DiskSet& wall, double line_y, double depth, int side) {
  std::size_t kept = 0, moved = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const double y = particles.y[i];
    const bool glued = side < 0 ? y < line_y + depth : y > line_y - depth;
    if (glued) {
      wall.x.push_back(particles.x[i]);
      wall.y.push_back(y);
      wall.r.push_back(particles.r[i]);
      ++moved;
      continue;
    }
    particles.x[kept] = particles.x[i];
    particles.y[kept] = y;
    particles.r[kept] = particles.r[i];
    ++kept;
  }
  particles.x.resize(kept);
  particles.y.resize(kept);
  particles.r.resize(kept);
  return moved;
}

double widest_row_gap(const DiskSet& row, double period) {
  const std::size_t n = row.size();
  if (n < 2) return 0.0;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return row.x[a] < row.x[b]; });
  // The gap between two neighbours: their centres' distance less their radii.
  const auto gap = [&](std::size_t a, std::size_t b, double shift) {
    const double dx = row.x[b] + shift - row.x[a], dy = row.y[b] - row.y[a];
    return std::sqrt(dx * dx + dy * dy) - row.r[a] - row.r[b];
  };
  double widest = -HUGE_VAL;
  for (std::size_t k = 0; k + 1 < n; ++k) widest = std::max(widest, gap(order[k], order[k + 1], 0.0));
  if (period > 0.0) widest = std::max(widest, gap(order[n - 1], order[0], period));
  return widest;
}

DiskSet dense_random_packing(const RandomPackingParams& p, const DiskSet& obstacles,
                             PackingReport* report) {
  check_params(p);
  const auto n = static_cast<std::size_t>(p.count);
  Rng rng(p.seed);

  // Radii uniform in [r_mean (1 - s), r_mean (1 + s)], and the area fraction they give.
  std::vector<double> r(n);  // m
  for (auto& ri : r) ri = p.r_mean * (1.0 + p.r_spread * (2.0 * rng.uniform() - 1.0));
  double area = 0.0;  // m^2
  for (const double ri : r) area += std::numbers::pi * ri * ri;
  const double fraction = area / (p.width * (p.y_max - p.y_min));  // -
  auto too_high = [&](const std::string& why) {
    throw std::runtime_error("dense_random_packing: area fraction " + std::to_string(fraction) +
                             " too high for " + std::to_string(p.count) + " disks: " + why);
  };
  if (fraction > std::numbers::pi / (2.0 * std::sqrt(3.0))) too_high("above the hexagonal maximum");

  // Attempts: centres uniform in the box (each inside its own band), relaxed to half the allowed overlap,
  // clamped into the band and checked on a fresh neighbour list. A jammed attempt starts again from new
  // random centres (the stream goes on), since the jamming fraction varies from one start to the next,
  // unless its overlaps say it is far above jamming.
  Relaxation relax(p, obstacles, std::move(r));
  int iterations = 0;
  double overlap = 0.0;  // -
  for (int attempt = 1;; ++attempt) {
    for (std::size_t i = 0; i < n; ++i) {
      const double ri = relax.r()[i];
      const double lo = p.y_min + (p.nest_in_obstacles ? 0.0 : ri);  // m
      const double hi = p.y_max - (p.nest_in_obstacles ? 0.0 : ri);  // m
      relax.x()[i] = relax.wrap(p.periodic_x ? p.width * rng.uniform()
                                             : ri + (p.width - 2.0 * ri) * rng.uniform());
      relax.y()[i] = lo + (hi - lo) * rng.uniform();
    }
    if (!p.relax) {
      overlap = relax.max_relative_overlap();
      break;
    }
    bool relaxed = false;
    for (int round = 0; round < clamp_rounds && !relaxed; ++round) {
      if (!relax.relax(0.5 * p.max_overlap, iterations)) break;
      relax.clamp_to_band();
      overlap = relax.max_relative_overlap();
      relaxed = overlap <= p.max_overlap;
    }
    if (relaxed) break;
    if (attempt == p.attempts || relax.jam_overlap() > retry_overlap) {
      const std::string how = relax.capped() ? "reached max_iterations" : "jammed";
      too_high("the relaxation " + how + " with overlaps of " + std::to_string(relax.jam_overlap()) +
               " of a radius left after " + std::to_string(attempt) + " attempt(s), " +
               std::to_string(iterations) + " iterations (random disks jam near 0.84)");
    }
  }

  // Output order: rows one mean diameter high from y_min, each row by x (cache-friendly contact arrays).
  const double row_h = 2.0 * p.r_mean;  // m
  std::vector<std::size_t> order(n);
  std::vector<long> row(n);
  for (std::size_t i = 0; i < n; ++i) {
    order[i] = i;
    row[i] = static_cast<long>(std::clamp(std::floor((relax.y()[i] - p.y_min) / row_h), -1e15, 1e15));
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (row[a] != row[b]) return row[a] < row[b];
    if (relax.x()[a] != relax.x()[b]) return relax.x()[a] < relax.x()[b];
    return a < b;
  });
  DiskSet out;
  out.x.resize(n);
  out.y.resize(n);
  out.r.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    out.x[k] = relax.x()[order[k]];
    out.y[k] = relax.y()[order[k]];
    out.r[k] = relax.r()[order[k]];
  }

  if (report != nullptr) {
    report->area_fraction = fraction;
    report->max_overlap = overlap;
    report->iterations = iterations;
  }
  return out;
}

}  // namespace tribo::core
