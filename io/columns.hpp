// The time-series columns: one table (name, unit, when a scene has the column, what it is, how it is
// computed) from which series.csv's header and rows, run.h5's /series, check's size estimate and
// docs/series.md all come. Adding a column is one entry in io/columns.cpp.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/measure.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"
#include "core/step.hpp"
#include "io/series.hpp"

namespace tribo::io {

// What a scene must have for a column to be written.
enum class Needs : std::uint8_t {
  always,
  upper_wall,  // a wall named upper (the friction and its forces)
  bonds,       // CZM bonds
  cell,        // bonds and walls lower and upper (the third-body measures)
  walls,       // walls lower and upper (the riding indicator)
  heat,        // a thermal section
  damped_bonds,  // CZM bonds with time.bond_theta above 0.5 (their numerical damping)
  cohesion,    // a law with a cohesion gamma (a cohesive law, or a czm law's once its bonds break)
};

// What a scene has, for Needs.
struct SceneFeatures {
  bool upper_wall = false, bonds = false, cell = false, walls = false, heat = false, damped_bonds = false,
       cohesion = false;
  bool has(Needs n) const;
};
SceneFeatures scene_features(const core::Scene& scene, const core::State& state);

// The measures of one state, computed once per row, that the columns read.
struct RowContext {
  const core::Scene& scene;
  const core::State& state;
  const core::StepStats& stats;          // the last step's solve
  core::WallForce upper;                 // the sample's force on the upper wall over the last step
  const core::DamageMeasures* damage;    // with bonds
  core::EnergyTerms energy;
  double T_max = 0.0, T_upper = 0.0, T_lower = 0.0;  // K, with heat: hottest particle, walls' mean
  double slip = 0.0;                     // -, with both walls: core::lower_wall_slip of the last step
};

struct ColumnSpec {
  const char* name;  // [A-Za-z0-9_]+
  const char* unit;  // SI, "-" when dimensionless
  Needs needs;
  bool of_step;      // a figure of the last step's solve: NaN in the row of a step that failed
  const char* doc;   // what it is (docs/series.md)
  double (*value)(const RowContext&);
};

// Every column, in series order.
std::span<const ColumnSpec> column_table();

// The columns a scene has, in order.
std::vector<const ColumnSpec*> series_columns(const SceneFeatures& features);

// docs/series.md: the table as markdown.
std::string columns_markdown();

// The rows of a run: its columns, and the values of a state.
class SeriesRows {
 public:
  SeriesRows(const core::Scene& scene, const core::State& state, core::DamageMeter& meter);
  std::vector<Column> columns() const;
  // `solved`: the last step's solver figures belong to the state (false after a failed step: the
  // of_step columns are NaN).
  const std::vector<double>& row(const core::Scene& scene, const core::State& state, const core::Workspace& ws,
                                 bool solved = true);
  // The energy budget's terms of the last row.
  const core::EnergyTerms& energy() const { return energy_; }

 private:
  SceneFeatures features_;
  std::vector<const ColumnSpec*> columns_;
  core::Index upper_, lower_;
  core::DamageMeter& meter_;
  std::vector<core::WallForce> forces_;
  std::vector<double> row_;
  core::EnergyTerms energy_;
};

}  // namespace tribo::io
