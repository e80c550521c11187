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
  };
  std::vector<std::uint64_t> body_colours;  // colours taken at each body
  std::vector<std::uint8_t> pair_colour;
  std::vector<Index> old_a, old_b, new_a, new_b;
  std::vector<KeyedImpulse> old_keys;
};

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
