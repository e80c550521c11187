// Verlet list with a cell list, periodic in x.
#include "core/detection.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace tribo::core {

bool verlet_list_stale(const Scene& scene, std::span<const double> x, std::span<const double> y,
                       const ContactSet& set) {
  if (!set.valid) return true;
  const double limit2 = 0.25 * scene.skin * scene.skin;
  const double L = scene.period_x, inv_L = L > 0.0 ? 1.0 / L : 0.0;
  const std::size_t n = x.size();
  bool stale = false;
  for (std::size_t d = 0; d < n; ++d) {
    const double dx = min_image(x[d] - set.ref_x[d], L, inv_L);
    const double dy = y[d] - set.ref_y[d];
    stale |= dx * dx + dy * dy > limit2;  // no early exit: the loop vectorizes
  }
  return stale;
}

CellShape bin_disks(std::span<const double> x, std::span<const double> y, double cell, double L, CellGrid& grid) {
  const Index n = static_cast<Index>(x.size());
  CellShape shape;
  if (n == 0) {
    grid.cell_start.assign(2, 0);
    grid.cell_disks.clear();
    grid.disk_cell.clear();
    return shape;
  }
  shape.periodic = L > 0.0;
  const auto [ymin_it, ymax_it] = std::minmax_element(y.begin(), y.end());
  const double y0 = *ymin_it;
  double x0 = 0.0, xspan = L;
  if (L <= 0.0) {
    const auto [xmin_it, xmax_it] = std::minmax_element(x.begin(), x.end());
    x0 = *xmin_it;
    xspan = *xmax_it - x0;
  }
  // Cells of at least `cell`, and no more cells than a few per disk: a sparse scene (disks spread over a
  // huge box) gets larger cells, not billions of empty ones (the stencil stays correct with larger cells).
  const double yspan = *ymax_it - y0;
  double fx = std::max(1.0, std::floor(xspan / cell)), fy = std::max(1.0, std::floor(yspan / cell) + 1.0);
  const double max_cells = std::max(64.0, 4.0 * static_cast<double>(n));
  if (fx * fy > max_cells) {
    const double shrink = std::sqrt(fx * fy / max_cells);
    fx = std::max(1.0, std::floor(fx / shrink));
    fy = std::max(1.0, std::floor(fy / shrink));
  }
  fx = std::min(fx, max_cells);  // when one side could not shrink, the other takes it all
  fy = std::min(fy, std::max(1.0, std::floor(max_cells / fx)));
  // Periodic rows need at least 3 cells so the half stencil never visits a cell twice.
  Index nx = static_cast<Index>(fx);
  if (L > 0.0 && nx < 3) nx = 1;
  const double cw = (L > 0.0) ? L / nx : std::max(cell, xspan / nx + 1e-300);
  const Index ny = static_cast<Index>(fy);
  const double ch = std::max(cell, yspan / ny + 1e-300);  // cell height: (ny - 1) ch <= yspan < ny ch
  const std::size_t n_cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  shape.nx = nx;
  shape.ny = ny;

  // Bin disks (counting sort into CSR arrays: each cell's disks in ascending order).
  grid.cell_start.assign(n_cells + 1, 0);
  grid.disk_cell.resize(static_cast<std::size_t>(n));
  grid.cell_disks.resize(static_cast<std::size_t>(n));
  for (Index d = 0; d < n; ++d) {
    double xr = x[d] - x0;
    if (L > 0.0) xr -= L * std::floor(xr / L);
    const Index cx = std::min<Index>(nx - 1, std::max<Index>(0, static_cast<Index>(xr / cw)));
    const Index cy = std::min<Index>(ny - 1, static_cast<Index>((y[d] - y0) / ch));
    grid.disk_cell[d] = cy * nx + cx;
    ++grid.cell_start[grid.disk_cell[d] + 1];
  }
  std::partial_sum(grid.cell_start.begin(), grid.cell_start.end(), grid.cell_start.begin());
  grid.cursor.assign(grid.cell_start.begin(), grid.cell_start.end() - 1);
  for (Index d = 0; d < n; ++d) grid.cell_disks[grid.cursor[grid.disk_cell[d]]++] = d;
  return shape;
}

void build_verlet_list(const Scene& scene, std::span<const double> x, std::span<const double> y,
                       ContactSet& set, CellGrid& grid) {
  const Index n = static_cast<Index>(x.size());
  // The old pairs, whose impulses colour_order carries over.
  grid.old_a.swap(set.cand_a);
  grid.old_b.swap(set.cand_b);
  set.cand_a.clear();
  set.cand_b.clear();
  set.ref_x.assign(x.begin(), x.end());
  set.ref_y.assign(y.begin(), y.end());
  set.valid = true;
  ++set.generation;
  if (n < 2) {
    colour_order(scene, set, grid);
    return;
  }

  // Cell size: the largest pair reach, 2 r_max + alert + skin.
  const double r_max = *std::max_element(scene.r.begin(), scene.r.end());
  const double reach = scene.alert + scene.skin;
  const double cell = 2.0 * r_max + reach;
  const double L = scene.period_x;
  if (L > 0.0 && L < 2.0 * cell) {
    throw std::invalid_argument("detection: the period must be at least twice the cell size 2 r_max + alert + skin");
  }
  const CellShape shape = bin_disks(x, y, cell, L, grid);
  // Keep a pair within reach (not two disks of one wall, nor of two walls).
  for_each_cell_pair(shape, grid, [&](Index a, Index b) {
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
  });

  colour_order(scene, set, grid);
}

// Orders the candidates by colour (see ContactSet) and carries the warm-start impulses over by key.
void colour_order(const Scene& scene, ContactSet& set, CellGrid& grid) {
  const std::size_t m = set.cand_a.size();
  // Colour of each pair: the lowest colour free at both bodies; wall pairs and pairs of a body whose 63
  // colours are taken go to the last group.
  constexpr int last = 63;
  grid.body_colours.assign(static_cast<std::size_t>(scene.n_bodies()), 0);
  grid.pair_colour.resize(m);
  std::array<Index, last + 2> count{};
  for (std::size_t k = 0; k < m; ++k) {
    const Index a = set.cand_a[k], b = set.cand_b[k];
    int colour = last;
    if (scene.wall_of[a] == sample_group && scene.wall_of[b] == sample_group) {
      const std::uint64_t taken = grid.body_colours[a] | grid.body_colours[b] | (std::uint64_t{1} << last);
      colour = std::countr_one(taken);
      if (colour < last) {
        grid.body_colours[a] |= std::uint64_t{1} << colour;
        grid.body_colours[b] |= std::uint64_t{1} << colour;
      }
    }
    grid.pair_colour[k] = static_cast<std::uint8_t>(colour);
    ++count[static_cast<std::size_t>(colour) + 1];
  }
  std::partial_sum(count.begin(), count.end(), count.begin());

  // Old impulses and heat deficits by key, for the carry-over.
  const bool heat = scene.thermal.enabled;
  grid.old_keys.clear();
  for (std::size_t k = 0; k < set.cand_R_n.size(); ++k) {
    const double c = k < set.cand_deficit.size() ? set.cand_deficit[k] : 0.0;
    if (set.cand_R_n[k] != 0.0 || set.cand_R_t[k] != 0.0 || c != 0.0) {
      grid.old_keys.push_back({pair_key(grid.old_a[k], grid.old_b[k]), set.cand_R_n[k], set.cand_R_t[k], c});
    }
  }
  std::sort(grid.old_keys.begin(), grid.old_keys.end(),
            [](const CellGrid::KeyedImpulse& p, const CellGrid::KeyedImpulse& q) { return p.key < q.key; });

  // Scatter into colour order (stable: within a colour, the cell-list order).
  grid.new_a.resize(m);
  grid.new_b.resize(m);
  std::array<Index, last + 2> cursor = count;
  for (std::size_t k = 0; k < m; ++k) {
    const Index slot = cursor[grid.pair_colour[k]]++;
    grid.new_a[slot] = set.cand_a[k];
    grid.new_b[slot] = set.cand_b[k];
  }
  set.cand_a.swap(grid.new_a);
  set.cand_b.swap(grid.new_b);
  set.cand_R_n.assign(m, 0.0);
  set.cand_R_t.assign(m, 0.0);
  if (heat) {
    set.cand_deficit.assign(m, 0.0);
  } else {
    set.cand_deficit.clear();
  }
  if (!grid.old_keys.empty()) {
    for (std::size_t k = 0; k < m; ++k) {
      const PairKey key = pair_key(set.cand_a[k], set.cand_b[k]);
      const auto it = std::lower_bound(grid.old_keys.begin(), grid.old_keys.end(), key,
                                       [](const CellGrid::KeyedImpulse& p, PairKey q) { return p.key < q; });
      if (it != grid.old_keys.end() && it->key == key) {
        set.cand_R_n[k] = it->R_n;
        set.cand_R_t[k] = it->R_t;
        if (heat) set.cand_deficit[k] = std::exchange(it->deficit, 0.0);
      }
    }
  }
  // The deficits of the old pairs that found no new one end here (commit_contacts books them).
  grid.dropped_deficit = 0.0;
  for (const CellGrid::KeyedImpulse& p : grid.old_keys) grid.dropped_deficit += p.deficit;
}

}  // namespace tribo::core
