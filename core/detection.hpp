// Contact detection: a Verlet list of candidate disk pairs built with a cell list, rebuilt only when some
// disk has moved more than half the skin since the last build (docs/model.md §3).
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/contacts.hpp"
#include "core/scene.hpp"

namespace tribo::core {

// Reusable buffers of the cell list (never freed between builds).
struct CellGrid {
  std::vector<Index> cell_start;  // CSR offsets, one per cell + 1
  std::vector<Index> cell_disks;  // disks sorted by cell
  std::vector<Index> disk_cell;   // cell of each disk
  std::vector<Index> cursor;      // insertion cursor per cell while binning
  // colouring and warm-start carry-over
  struct KeyedImpulse {
    PairKey key;
    double R_n, R_t;
    double deficit;  // J, the pair's carried heat deficit (ContactSet::cand_deficit)
  };
  double dropped_deficit = 0.0;  // J, set by each colour_order: the deficits of old pairs not in the new list
  std::vector<std::uint64_t> body_colours;  // colours taken at each body
  std::vector<std::uint8_t> pair_colour;
  std::vector<Index> old_a, old_b, new_a, new_b;
  std::vector<KeyedImpulse> old_keys;
};

// The one cell list of tribosim: disks binned into cells of at least a given size (periodic in x or not),
// each cell's disks in ascending order (CSR arrays in CellGrid). The Verlet list, the bonds' creation and the
// deck's check of a packing file find their close pairs through it.
struct CellShape {
  Index nx = 1, ny = 1;  // cells across x and y
  bool periodic = false;
};

// Bins the disks at (x, y) into cells of at least `cell` (L > 0: periodic in x with period L; a periodic row
// of fewer than 3 cells is one cell wide), with no more cells than a few per disk.
CellShape bin_disks(std::span<const double> x, std::span<const double> y, double cell, double L, CellGrid& grid);

// Calls visit(a, b) once for every pair of disks in the same or neighbouring cells of the binned grid (the half
// stencil: each cell, its right neighbour and the three cells of the row above, in a fixed order), so every
// pair closer than the cell size is visited once. The caller tests the distance.
template <class Visit>
void for_each_cell_pair(const CellShape& shape, const CellGrid& grid, Visit&& visit) {
  static constexpr int stencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  const Index nx = shape.nx, ny = shape.ny;
  for (Index cy = 0; cy < ny; ++cy) {
    for (Index cx = 0; cx < nx; ++cx) {
      const Index c = cy * nx + cx;
      for (Index p = grid.cell_start[c]; p < grid.cell_start[c + 1]; ++p) {
        for (Index q = p + 1; q < grid.cell_start[c + 1]; ++q) visit(grid.cell_disks[p], grid.cell_disks[q]);
      }
      for (const auto& s : stencil) {
        Index ox = cx + s[0];
        const Index oy = cy + s[1];
        if (oy >= ny) continue;
        if (nx == 1 && s[0] != 0) continue;  // a single periodic column: its own cell covers x
        if (shape.periodic) {
          ox = (ox + nx) % nx;
        } else if (ox < 0 || ox >= nx) {
          continue;
        }
        const Index o = oy * nx + ox;
        for (Index p = grid.cell_start[c]; p < grid.cell_start[c + 1]; ++p) {
          for (Index q = grid.cell_start[o]; q < grid.cell_start[o + 1]; ++q) visit(grid.cell_disks[p], grid.cell_disks[q]);
        }
      }
    }
  }
}

// Minimum-image x difference in a period L (L = 0: not periodic).
inline double min_image(double dx, double L) {
  return L > 0.0 ? dx - L * std::nearbyint(dx / L) : dx;
}

// The same with inv_L = 1/L (0 when not periodic), branch- and division-free for the per-step loops.
inline double min_image(double dx, double L, double inv_L) { return dx - L * std::nearbyint(dx * inv_L); }

// True when some disk moved more than skin/2 (minimum image) since the list was built.
bool verlet_list_stale(const Scene& scene, std::span<const double> x, std::span<const double> y,
                       const ContactSet& set);

// Candidate pairs: disks a < b with gap below alert + skin at positions (x, y), excluding two disks of
// the same wall and pairs of two walls. In colour order (see ContactSet), with the warm-start impulses
// of the pairs that were already candidates carried over.
void build_verlet_list(const Scene& scene, std::span<const double> x, std::span<const double> y,
                       ContactSet& set, CellGrid& grid);

// Orders set.cand_a/b (built from grid.old_a/b's successor) by colour and carries impulses over by key.
void colour_order(const Scene& scene, ContactSet& set, CellGrid& grid);

}  // namespace tribo::core
