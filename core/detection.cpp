// Verlet list with a cell list, periodic in x.
#include "core/detection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace tribo::core {

bool verlet_list_stale(const Scene& scene, std::span<const double> x, std::span<const double> y,
                       const ContactSet& set) {
  if (!set.valid) return true;
  const double limit2 = 0.25 * scene.skin * scene.skin;
  const std::size_t n = x.size();
  for (std::size_t d = 0; d < n; ++d) {
    const double dx = min_image(x[d] - set.ref_x[d], scene.period_x);
    const double dy = y[d] - set.ref_y[d];
    if (dx * dx + dy * dy > limit2) return true;
  }
  return false;
}

void build_verlet_list(const Scene& scene, std::span<const double> x, std::span<const double> y,
                       ContactSet& set, CellGrid& grid) {
  const Index n = static_cast<Index>(x.size());
  set.cand_a.clear();
  set.cand_b.clear();
  set.ref_x.assign(x.begin(), x.end());
  set.ref_y.assign(y.begin(), y.end());
  set.valid = true;
  if (n < 2) return;

  // Cell size: the largest pair reach, 2 r_max + alert + skin.
  const double r_max = *std::max_element(scene.r.begin(), scene.r.end());
  const double reach = scene.alert + scene.skin;
  const double cell = 2.0 * r_max + reach;
  const double L = scene.period_x;
  const auto [ymin_it, ymax_it] = std::minmax_element(y.begin(), y.end());
  const double y0 = *ymin_it;
  double x0 = 0.0, xspan = L;
  if (L <= 0.0) {
    const auto [xmin_it, xmax_it] = std::minmax_element(x.begin(), x.end());
    x0 = *xmin_it;
    xspan = *xmax_it - x0;
  } else if (L < 2.0 * cell) {
    throw std::invalid_argument("detection: the period must be at least twice the cell size 2 r_max + alert + skin");
  }
  // Periodic rows need at least 3 cells so the half stencil never visits a cell twice.
  Index nx = std::max<Index>(1, static_cast<Index>(std::floor(xspan / cell)));
  if (L > 0.0 && nx < 3) nx = 1;
  const double cw = (L > 0.0) ? L / nx : std::max(cell, xspan / nx + 1e-300);
  const Index ny = std::max<Index>(1, static_cast<Index>(std::floor((*ymax_it - y0) / cell)) + 1);
  const std::size_t n_cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);

  // Bin disks (counting sort into CSR arrays).
  grid.cell_start.assign(n_cells + 1, 0);
  grid.disk_cell.resize(n);
  grid.cell_disks.resize(n);
  for (Index d = 0; d < n; ++d) {
    double xr = x[d] - x0;
    if (L > 0.0) xr -= L * std::floor(xr / L);
    const Index cx = std::min<Index>(nx - 1, std::max<Index>(0, static_cast<Index>(xr / cw)));
    const Index cy = std::min<Index>(ny - 1, static_cast<Index>((y[d] - y0) / cell));
    grid.disk_cell[d] = cy * nx + cx;
    ++grid.cell_start[grid.disk_cell[d] + 1];
  }
  std::partial_sum(grid.cell_start.begin(), grid.cell_start.end(), grid.cell_start.begin());
  grid.cursor.assign(grid.cell_start.begin(), grid.cell_start.end() - 1);
  for (Index d = 0; d < n; ++d) grid.cell_disks[grid.cursor[grid.disk_cell[d]]++] = d;

  // Test a pair and keep it when within reach.
  auto consider = [&](Index a, Index b) {
    const Index wa = scene.wall_of[a], wb = scene.wall_of[b];
    if (wa != sample_group && wb != sample_group) return;  // same wall, or two walls
    const double dx = min_image(x[b] - x[a], L);
    const double dy = y[b] - y[a];
    const double lim = scene.r[a] + scene.r[b] + reach;
    if (dx * dx + dy * dy >= lim * lim) return;
    if (a < b) {
      set.cand_a.push_back(a);
      set.cand_b.push_back(b);
    } else {
      set.cand_a.push_back(b);
      set.cand_b.push_back(a);
    }
  };

  // Half stencil: own cell (pairs once), right, and the three cells of the row above.
  static constexpr int stencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (Index cy = 0; cy < ny; ++cy) {
    for (Index cx = 0; cx < nx; ++cx) {
      const Index c = cy * nx + cx;
      for (Index p = grid.cell_start[c]; p < grid.cell_start[c + 1]; ++p) {
        for (Index q = p + 1; q < grid.cell_start[c + 1]; ++q) consider(grid.cell_disks[p], grid.cell_disks[q]);
      }
      for (const auto& s : stencil) {
        Index ox = cx + s[0];
        const Index oy = cy + s[1];
        if (oy >= ny) continue;
        if (nx == 1 && s[0] != 0) continue;  // a single periodic column: its own cell covers x
        if (L > 0.0) {
          ox = (ox + nx) % nx;
        } else if (ox < 0 || ox >= nx) {
          continue;
        }
        const Index o = oy * nx + ox;
        for (Index p = grid.cell_start[c]; p < grid.cell_start[c + 1]; ++p) {
          for (Index q = grid.cell_start[o]; q < grid.cell_start[o + 1]; ++q) {
            consider(grid.cell_disks[p], grid.cell_disks[q]);
          }
        }
      }
    }
  }

  // Sort by pair key so contacts, and the warm-start merge, walk in one order.
  const std::size_t m = set.cand_a.size();
  std::vector<PairKey>& keys = set.keys;  // scratch; rebuilt by the narrow phase each step anyway
  keys.resize(m);
  for (std::size_t k = 0; k < m; ++k) keys[k] = pair_key(set.cand_a[k], set.cand_b[k]);
  std::sort(keys.begin(), keys.end());
  for (std::size_t k = 0; k < m; ++k) {
    set.cand_a[k] = static_cast<Index>(keys[k] >> 32);
    set.cand_b[k] = static_cast<Index>(keys[k] & 0xffffffffu);
  }
}

}  // namespace tribo::core
