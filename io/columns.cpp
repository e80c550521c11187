// The time-series column table and the rows it computes (docs/model.md §7-8).
#include "io/columns.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/thermal.hpp"

namespace tribo::io {

bool SceneFeatures::has(Needs n) const {
  switch (n) {
    case Needs::always: return true;
    case Needs::upper_wall: return upper_wall;
    case Needs::bonds: return bonds;
    case Needs::cell: return cell;
    case Needs::walls: return walls;
    case Needs::heat: return heat;
    case Needs::damped_bonds: return damped_bonds;
    case Needs::cohesion: return cohesion;
  }
  return false;
}

SceneFeatures scene_features(const core::Scene& scene, const core::State& state) {
  SceneFeatures f;
  f.upper_wall = scene.upper_wall >= 0;
  f.bonds = !state.bonds.empty();
  f.walls = f.upper_wall && scene.lower_wall >= 0;
  f.cell = f.bonds && f.walls;
  f.heat = state.heat.enabled();
  f.damped_bonds = f.bonds && scene.bond_theta != 0.5;
  f.cohesion = std::any_of(scene.laws.begin(), scene.laws.end(),
                           [](const core::Law& l) { return l.kind != core::LawKind::coulomb && l.gamma != 0.0; });
  return f;
}

namespace {

using C = const RowContext&;

// The table. The order is the series' order; `value` is how the column is computed from the row's
// measures (RowContext, filled once per row by SeriesRows::row).
const ColumnSpec table[] = {
    {"t", "s", Needs::always, false, "simulated time since the start of the shear", [](C c) { return c.state.t; }},
    {"mu", "-", Needs::upper_wall, true,
     "friction coefficient F_t / F_n, the sample's force on the upper wall over the last step (eq. 20; 0 when F_n = 0)",
     [](C c) { return c.upper.fy != 0.0 ? c.upper.fx / c.upper.fy : 0.0; }},
    {"beta", "-", Needs::bonds, false, "global damage: mean beta of the bonds created at t = 0, broken ones 0 (eq. 19)",
     [](C c) { return c.damage->beta; }},
    {"broken_bonds", "-", Needs::bonds, false, "bonds broken so far",
     [](C c) { return static_cast<double>(c.damage->broken_bonds); }},
    {"third_body_particles", "-", Needs::bonds, false, "particles bonded at t = 0 whose bonds are all broken",
     [](C c) { return static_cast<double>(c.damage->third_body_particles); }},
    {"H_3c", "m", Needs::cell, false, "third-body thickness (core::DamageMeter: bins of a mean diameter)",
     [](C c) { return c.damage->H_3c; }},
    {"H_3c_d", "-", Needs::cell, false, "H_3c in mean particle diameters (the bins in the third body)",
     [](C c) { return c.damage->H_3c_d; }},
    {"H_3c_over_h", "-", Needs::cell, false, "H_3c over the cell height (the distance between the walls' base lines now)",
     [](C c) { return c.damage->H_3c_over_h; }},
    {"I", "-", Needs::cell, false, "inertial number of the third body (eq. 21; NaN while H_3c = 0)",
     [](C c) { return c.damage->I; }},
    {"slip_lw", "-", Needs::walls, true,
     "riding indicator: slip at the lower wall over the walls' sliding speed, (vx_lw - <vx>) / (vx_lw - vx_uw), "
     "<vx> over the particles touching the lower wall (about 1: the sample rides the wall; NaN: nothing touches)",
     [](C c) { return c.slip; }},
    {"nlgs_sweeps", "-", Needs::always, true, "NLGS sweeps of the last step",
     [](C c) { return static_cast<double>(c.stats.sweeps); }},
    {"nlgs_residual", "-", Needs::always, true, "Quad residual reached by the last step's solve",
     [](C c) { return c.stats.residual; }},
    {"W_walls", "J", Needs::always, false, "work of the walls on the sample since t = 0 (docs/model.md §8)",
     [](C c) { return c.energy.W_walls; }},
    {"W_gravity", "J", Needs::always, false, "work of gravity on the sample since t = 0",
     [](C c) { return c.energy.W_gravity; }},
    {"E_kin", "J", Needs::always, false, "kinetic energy of the particles", [](C c) { return c.energy.E_kin; }},
    {"E_stored", "J", Needs::always, false, "elastic energy stored in the intact bonds",
     [](C c) { return c.energy.E_stored; }},
    {"D_damage", "J", Needs::always, false, "energy dissipated by damage since t = 0",
     [](C c) { return c.energy.D_damage; }},
    {"D_contact", "J", Needs::always, false,
     "energy dissipated by contacts (impacts, friction; a cohesive contact's -rho . U_mid; the bonds' unilateral part) "
     "since t = 0 (docs/model.md §8)",
     [](C c) { return c.energy.D_contact; }},
    {"E_coh", "J", Needs::cohesion, false,
     "energy stored in the cohesion's pull inside d_w since t = 0, the sum of gamma h U_mid,n (V(g) = -gamma (d_w - "
     "g)+: falls as a pair is drawn in, rises by gamma d_w as it is pulled out; docs/model.md §8)",
     [](C c) { return c.energy.E_coh; }},
    {"E_regap", "J", Needs::bonds, false,
     "energy stored in the bonds by re-measuring their openings from the moved disks at each step's start, since "
     "t = 0 (the step's geometric nonlinearity; docs/model.md §8)",
     [](C c) { return c.energy.E_regap; }},
    {"D_theta", "J", Needs::damped_bonds, false,
     "energy the bond springs' theta above 0.5 damped numerically since t = 0 (docs/model.md §8)",
     [](C c) { return c.energy.D_theta; }},
    {"energy_residual", "-", Needs::always, false, "relative defect of the energy balance (core::EnergyTerms)",
     [](C c) { return c.energy.residual; }},
    {"energy_error", "-", Needs::always, false,
     "share of the energy balance that is numerical: (|E_regap| + |D_theta| + |D_unrepaid| + |defect|) / scale "
     "(core::EnergyTerms; checks.energy_error)",
     [](C c) { return c.energy.error; }},
    {"contacts", "-", Needs::always, true, "contacts in the last step's local problem",
     [](C c) { return static_cast<double>(c.stats.n_contacts); }},
    {"active_contacts", "-", Needs::always, true, "contacts with a non-zero impulse",
     [](C c) { return static_cast<double>(c.stats.n_active); }},
    {"F_t", "N", Needs::upper_wall, true, "tangential force of the sample on the upper wall", [](C c) { return c.upper.fx; }},
    {"F_n", "N", Needs::upper_wall, true, "normal force of the sample on the upper wall", [](C c) { return c.upper.fy; }},
    {"upper_wall_y", "m", Needs::upper_wall, false, "height of the upper wall's reference point",
     [](C c) { return c.state.y[static_cast<std::size_t>(c.scene.n_particles + c.scene.upper_wall)]; }},
    {"lower_wall_x", "m", Needs::walls, false,
     "x of the lower wall's reference point: its start plus its travel (the fretting loop is F_t against it)",
     [](C c) { return c.state.x[static_cast<std::size_t>(c.scene.n_particles + c.scene.lower_wall)]; }},
    {"dT_max", "K", Needs::heat, false, "hottest particle's temperature minus T0",
     [](C c) { return c.T_max - c.scene.thermal.T0; }},
    {"T_uw_minus_T_lw", "K", Needs::heat, false, "mean temperature of the upper wall's disks minus the lower's",
     [](C c) { return c.T_upper - c.T_lower; }},
    {"Q_gen", "J", Needs::heat, false,
     "heat generated since t = 0: psi (D_contact + D_damage - D_deferred - D_unrepaid), never decreasing "
     "(docs/model.md §5)",
     [](C c) { return c.state.heat.Q_gen; }},
    {"D_deferred", "J", Needs::heat, false,
     "the live interactions' carried heat deficits (<= 0): energy a step handed back after its heat was "
     "deposited, repaid by the same interaction's later dissipation before it heats again (docs/model.md §5)",
     [](C c) { return c.energy.D_deferred; }},
    {"D_unrepaid", "J", Needs::heat, false,
     "the deficits of interactions that ended with one since t = 0 (<= 0): heat deposited ahead of a "
     "dissipation that never came, numerical (counted in energy_error)",
     [](C c) { return c.energy.D_unrepaid; }},
    {"Q_out", "J", Needs::heat, false, "heat that left through held disks and the boundary domains' far edges",
     [](C c) { return c.state.heat.Q_out; }},
    {"E_internal", "J", Needs::heat, false, "heat stored, relative to t = 0",
     [](C c) { return core::internal_energy(c.scene, c.state.heat) - c.state.heat.E_internal0; }},
    {"heat_residual", "-", Needs::heat, false, "relative defect of Q_gen = E_internal + Q_out",
     [](C c) { return core::heat_residual(c.scene, c.state.heat); }},
};

const char* needs_text(Needs n) {
  switch (n) {
    case Needs::always: return "always";
    case Needs::upper_wall: return "a wall `upper`";
    case Needs::bonds: return "CZM bonds";
    case Needs::cell: return "CZM bonds and walls `lower` and `upper`";
    case Needs::walls: return "walls `lower` and `upper`";
    case Needs::heat: return "a `thermal` section";
    case Needs::damped_bonds: return "CZM bonds and `time.bond_theta` above 0.5";
    case Needs::cohesion: return "a law with a cohesion `gamma`";
  }
  return "";
}

}  // namespace

std::span<const ColumnSpec> column_table() { return table; }

std::vector<const ColumnSpec*> series_columns(const SceneFeatures& features) {
  std::vector<const ColumnSpec*> out;
  for (const ColumnSpec& c : table) {
    if (features.has(c.needs)) out.push_back(&c);
  }
  return out;
}

std::string columns_markdown() {
  std::ostringstream out;
  out << "# Time-series columns\n\n"
         "The columns of `series.csv` (header `name[unit]`) and of `run.h5`'s `/series`, in order, and when a\n"
         "scene has them. Generated by `tribosim schema --series` from the table in `io/columns.cpp`; a test\n"
         "fails when the two differ. Columns marked *of the step* are figures of the last step's solve: in the\n"
         "row of a step that failed they are NaN.\n\n"
         "| column | unit | present with | what it is |\n|---|---|---|---|\n";
  for (const ColumnSpec& c : table) {
    out << "| `" << c.name << "` | " << c.unit << " | " << needs_text(c.needs) << " | " << c.doc
        << (c.of_step ? " (*of the step*)" : "") << " |\n";
  }
  return out.str();
}

SeriesRows::SeriesRows(const core::Scene& scene, const core::State& state, core::DamageMeter& meter)
    : features_(scene_features(scene, state)),
      columns_(series_columns(features_)),
      upper_(scene.upper_wall),
      lower_(scene.lower_wall),
      meter_(meter),
      forces_(scene.walls.size()) {
  row_.reserve(columns_.size());
}

std::vector<Column> SeriesRows::columns() const {
  std::vector<Column> out;
  for (const ColumnSpec* c : columns_) out.push_back({c->name, c->unit});
  return out;
}

const std::vector<double>& SeriesRows::row(const core::Scene& scene, const core::State& state,
                                           const core::Workspace& ws, bool solved) {
  RowContext ctx{scene, state, ws.stats, {}, nullptr, {}, 0.0, 0.0, 0.0, 0.0};
  if (features_.walls && solved) ctx.slip = core::lower_wall_slip(scene, state, ws.contacts);
  if (upper_ >= 0 && solved) {
    core::wall_forces(scene, ws.contacts, ws.bonds, forces_);
    ctx.upper = forces_[static_cast<std::size_t>(upper_)];
  }
  if (features_.bonds) ctx.damage = &meter_.measure(scene, state);
  ctx.energy = core::energy_terms(scene, state);
  energy_ = ctx.energy;
  if (features_.heat) {
    // dT_max over the sample's particles; T_uw - T_lw: mean temperature of the walls' disks (docs/model.md §7).
    const core::ThermalState& th = state.heat;
    double T_max = -HUGE_VAL;
    for (core::Index i = 0; i < scene.n_particles; ++i) T_max = std::max(T_max, th.T[static_cast<std::size_t>(i)]);
    auto wall_mean = [&](core::Index w) {
      if (w < 0) return std::nan("");
      const core::Wall& wall = scene.walls[static_cast<std::size_t>(w)];
      double sum = 0.0;
      for (core::Index d = wall.first_disk; d < wall.first_disk + wall.disk_count; ++d) sum += th.T[static_cast<std::size_t>(d)];
      return wall.disk_count > 0 ? sum / wall.disk_count : std::nan("");
    };
    ctx.T_max = T_max;
    ctx.T_upper = wall_mean(upper_);
    ctx.T_lower = wall_mean(lower_);
  }
  row_.clear();
  for (const ColumnSpec* c : columns_) row_.push_back(solved || !c->of_step ? c->value(ctx) : std::nan(""));
  return row_;
}

}  // namespace tribo::io
