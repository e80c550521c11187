// Parameter sweeps (README, "Campaigns"): a sweep file names a base deck and its axes; expanding it writes
// one run folder per point, each holding the fully resolved deck (`tribosim run POINT/deck.yaml -o POINT`
// reruns it alone). Running the points is left to an existing engine (GNU parallel, Slurm: scripts/campaign).
//
//   base: ../decks/paper/cell-medium.yaml   # relative to the sweep file
//   output: ../results/campaign             # default: results/<sweep file name>, relative to the sweep file
//   set: {time.duration: 10 ms}             # overrides for every point (as --set)
//   axes:                                   # their product, the first axis outermost
//     - P: {key: walls.upper.y.pressure, values: [1 MPa, 2 MPa, 5 MPa, 10 MPa]}   # names of one axis are
//       V: {key: walls.lower.x.velocity, values: [10 m/s, 5 m/s, 2 m/s, 1 m/s]}   # zipped (equal lengths)
//     - gamma: {key: cohesion.gamma, values: [0 N, 3.8e-5 N, 3.8e-4 N]}
//
// A point's folder is named by its parameters: P=1MPa_V=10m-s_gamma=3.8e-5N.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/deck.hpp"
#include "io/deck_tree.hpp"

namespace tribo::io {

struct SweepParam {
  std::string name;                 // the axis name (folder names, points.csv)
  std::string key;                  // deck key path
  std::vector<std::string> values;  // deck texts, with units
  std::vector<Mark> marks;          // of each value in the sweep file
  std::size_t axis = 0;             // which axis it belongs to
};

struct SweepPoint {
  std::string name;                       // folder name
  std::vector<std::string> values;        // one per parameter, in Sweep::params order
  std::vector<std::string> overrides;     // "key=value": the sweep's set, then the point's parameters
  std::vector<Mark> marks;                // of each override in the sweep file
};

// The most points a sweep expands to unless its `limits: {points: N}` says otherwise: a campaign of more is
// almost always a typo (each point is a run folder, validated on expansion).
inline constexpr std::size_t default_max_points = 10000;

struct Sweep {
  std::string file;                       // the sweep file
  std::string text;                       // its text (copied into the campaign folder)
  std::filesystem::path base;             // the base deck
  std::filesystem::path output;           // the campaign folder
  std::size_t n_set = 0;                  // the first n_set overrides of every point are the sweep's set
  std::size_t max_points = default_max_points;  // limits.points: a larger product of the axes is refused
  std::vector<SweepParam> params;         // every axis's parameters, axes in order
  std::vector<SweepPoint> points;         // the product of the axes, the first axis outermost
};

// Reads and expands a sweep file (no deck is read). Throws DeckErrors located in the sweep file.
Sweep read_sweep(const std::string& path);

// A folder-name text for a value: spaces dropped, any character but letters, digits and ".+-" as '-'.
std::string name_part(const std::string& value);

// The deck tree as YAML text (block maps, flow lists of scalars), after `header` (comment lines).
std::string deck_yaml(const Node& root, const std::string& header);

// What expanding a sweep did to each point.
enum class PointState { created, unchanged, finished };
struct ExpandResult {
  std::vector<PointState> state;          // per Sweep::points
  std::vector<std::string> stale;         // folders with a deck.yaml that are not points of the sweep
};

// Validates every point's deck (base + overrides; errors located in the sweep file, named by point), then
// writes output/<point>/deck.yaml (the base deck with the overrides applied, relative paths rebased),
// output/points.csv (name, one column per parameter) and output/points.list (the point folders, one a
// line, for GNU parallel and Slurm arrays). A point whose folder already holds the same deck is left as it
// is (its outputs kept); one holding another deck is refused (nothing written). Throws DeckErrors.
ExpandResult expand_sweep(const Sweep& sweep);

}  // namespace tribo::io
