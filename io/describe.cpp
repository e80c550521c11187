// Human-readable text: the resolved scene for `tribosim check`, the schema for `tribosim schema` and docs/deck.md.
#include "io/describe.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/assemble.hpp"
#include "core/measure.hpp"
#include "core/prepare.hpp"
#include "io/columns.hpp"
#include "io/drive_params.hpp"
#include "io/law_params.hpp"
#include "io/schema.hpp"
#include "io/settings.hpp"
#include "io/units.hpp"

namespace tribo::io {

namespace {

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

// "12.3 kB" style, decimal units.
std::string format_bytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB"};
  int k = 0;
  while (bytes >= 1000.0 && k < 4) {
    bytes /= 1000.0;
    ++k;
  }
  return format_g(bytes, 3) + " " + units[k];
}

// One law's parameters that its kind reads (io/law_params.hpp); loss_gap when it is set.
std::string describe_law(const core::Law& law) {
  std::string out(law_kind_name(law.kind));
  for (const LawParam& q : law_params) {
    if (q.field == nullptr || (q.read_by & kind_bit(law.kind)) == 0) continue;
    const double v = law.*q.field;
    if (std::isfinite(v)) out += ", " + std::string(q.key) + " " + format_si(v, q.dim);
  }
  return out;
}

// How the wall dof d is driven: its mode and value, then the modifiers its mode reads that are set
// (io/drive_params.hpp).
std::string describe_dof(const core::WallDof& dof, std::size_t d) {
  const DriveKind& kind = drive_kind_of(dof.mode);
  std::string out = std::string(kind.what) + " " + format_si(dof.value, kind.unit.of(d));
  for (const DriveParam& p : drive_params) {
    if ((p.read_by & mode_bit(dof.mode)) && dof.*p.field != 0.0) {
      const double v = dof.*p.field;
      out += " (" + std::string(p.key) + " " +
             (p.symbol.empty() ? format_si(v, p.unit.of(d)) : format_g(v) + " " + std::string(p.symbol)) + ")";
    }
  }
  return out;
}

// The unit column of a key: the hint, or "-" for dimensionless reals.
std::string unit_cell(const KeySpec& k) {
  if (k.type != Type::real) return "";
  return k.dim.dimensionless() ? "-" : k.unit_hint;
}

std::string type_cell(const KeySpec& k) {
  if (k.type == Type::choice) return "choice: " + join(k.choices, ", ");
  if (k.type == Type::real && !k.dim.dimensionless()) return "real (" + dimension_name(k.dim) + ")";
  return type_name(k.type);
}

// "required", "required (random)", the default, or "" when absent means off/unset.
std::string default_cell(const KeySpec& k) {
  if (k.required) return "required";
  std::string out;
  if (!k.required_for.empty()) out = "required for " + join(k.required_for, ", ") + " packings";
  if (k.default_text) out += (out.empty() ? "" : "; ") + *k.default_text;
  return out;
}

// Which packing kinds use a key, when not all (walls are described by their section).
std::string kinds_note(const KeySpec& k) {
  if (k.kinds.empty() || k.path.rfind("walls.", 0) == 0) return "";
  return " (" + join(k.kinds, ", ") + ")";
}

// Top-level sections in schema order, with their keys.
std::vector<std::pair<std::string, std::vector<const KeySpec*>>> sections() {
  std::vector<std::pair<std::string, std::vector<const KeySpec*>>> out;
  for (const auto& k : schema()) {
    const std::size_t dot = k.path.find('.');
    const std::string top = dot == std::string::npos ? "" : k.path.substr(0, dot);
    if (out.empty() || out.back().first != top) out.push_back({top, {}});
    out.back().second.push_back(&k);
  }
  return out;
}

}  // namespace

RunEstimate estimate_run(const RunConfig& config) {
  const core::Scene& s = config.scene;
  RunEstimate e;
  e.series_rows = output_count(output_every_steps(config.output.series_interval, s.h), s.n_steps);
  e.snapshots = output_count(output_every_steps(config.output.snapshot_interval, s.h), s.n_steps);
  const double disks = static_cast<double>(s.n_disks());
  e.memory_bytes = estimated_memory_bytes(disks, config.state.heat.enabled());
  // Series: the scene's columns (io/columns.hpp); about 14 B per value in series.csv and 8 B in run.h5.
  // Snapshots: per disk x, y, r, vx, vy, omega, v and xyz (8 B each, v and xyz 3), kind and connectivity
  // (4 + 8 B), beta_i with bonds, T with heat; the contact network, about 2 contacts per disk of 92 B (i, j,
  // R_n, R_t, law, beta and the XDMF's two ends and line); 8 kB of HDF5 structure per file.
  const bool bonds = !config.state.bonds.empty();
  const bool heat = config.state.heat.enabled();  // T per disk
  const auto columns = static_cast<double>(series_columns(scene_features(s, config.state)).size());
  const double per_disk = 8.0 * 12.0 + 12.0 + (bonds ? 8.0 : 0.0) + (heat ? 8.0 : 0.0) +
                          (config.output.contacts ? 2.0 * 92.0 : 0.0);
  e.output_bytes = static_cast<double>(e.series_rows) * columns * 22.0 +
                   static_cast<double>(e.snapshots) * (disks * per_disk + 8192.0);
  return e;
}

std::string describe_scene(const RunConfig& config) {
  const core::Scene& s = config.scene;
  std::ostringstream out;

  // deck and packing
  out << "deck: " << config.deck_path << "\n";
  if (!config.title.empty()) out << "title: " << config.title << "\n";
  out << "packing: " << config.packing_kind;
  if (config.area_fraction > 0.0) out << ", area fraction " << format_g(config.area_fraction, 4);
  if (!config.packing_relaxed) out << "; placed, not relaxed (check --relax relaxes it as a run does)";
  out << "\n";

  // particles
  const auto n = static_cast<std::size_t>(s.n_particles);
  out << "particles: " << n;
  if (n > 0) {
    const auto [lo, hi] = std::minmax_element(s.r.begin(), s.r.begin() + static_cast<std::ptrdiff_t>(n));
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += s.r[i];
    out << " (radius " << format_si(*lo, dim::length) << " to " << format_si(*hi, dim::length) << ", mean "
        << format_si(sum / static_cast<double>(n), dim::length) << ")";
  }
  out << "\n";

  // walls
  out << "walls: " << s.walls.size() << "\n";
  double r_mean = 0.0;  // the probe of the walls' roughness: a mean particle
  for (std::size_t i = 0; i < n; ++i) r_mean += s.r[i] / static_cast<double>(n);
  for (std::size_t wi = 0; wi < s.walls.size(); ++wi) {
    const core::Wall& w = s.walls[wi];
    const auto first = s.r.begin() + w.first_disk;
    const auto [lo, hi] = std::minmax_element(first, first + w.disk_count);
    out << "  " << w.name << ": " << w.disk_count << " disks of radius " << format_si(*lo, dim::length);
    if (*hi > *lo) out << " to " << format_si(*hi, dim::length);
    if (n > 0 && s.period_x > 0.0) {
      // How rough it is for a mean particle rolling over it (docs/model.md §2).
      const core::WallRoughness rough = core::wall_roughness(s, config.state, static_cast<core::Index>(wi), r_mean);
      out << " (valleys " << format_si(rough.peak_to_valley, dim::length) << " = "
          << format_g(rough.peak_to_valley / (2.0 * r_mean), 2) << " d deep, steepest slope "
          << format_g(rough.steepest_deg, 2) << " deg)";
    }
    out << ", mass " << format_si(w.mass, dim::mass) << ", law " << w.law;
    for (std::size_t d = 0; d < dof_keys.size(); ++d) out << "; " << dof_keys[d] << ": " << describe_dof(w.dof[d], d);
    out << "\n";
    const std::size_t role = w.name == core::wall_role_lower ? 0 : 1;
    if (config.preparation && config.preparation->cut_depth[role] > 0.0) {
      out << "    cut from the packing after the preparation: the particles within "
          << format_si(config.preparation->cut_depth[role], dim::length) << " of its base line are glued into it\n";
    }
  }

  // laws
  out << "laws:\n";
  for (std::size_t l = 0; l < s.laws.size(); ++l) {
    std::string role = l == static_cast<std::size_t>(s.sample_law) ? "sample-sample" : "";
    std::string prefix = "laws.sample";
    for (const auto& w : s.walls) {
      if (static_cast<std::size_t>(w.law) == l) {
        role = "sample-" + w.name + " wall";
        prefix = "walls." + w.name + ".law";
      }
    }
    out << "  " << l << " (" << role << "): " << describe_law(s.laws[l]);
    for (const auto& r : config.resolved) {
      if (r.path == prefix + ".eta" && !r.value_si.empty()) out << ", eta " << format_g(std::stod(r.value_si), 4);
    }
    out << "\n";
  }

  // geometry and fields
  out << "period in x: " << (s.period_x > 0.0 ? format_si(s.period_x, dim::length) : std::string("not periodic"))
      << "\n";
  out << "depth: " << format_si(s.depth, dim::length) << "\n";
  out << "gravity: (" << format_g(s.gravity_x) << ", " << format_g(s.gravity_y) << ") m/s^2\n";

  // time stepping and solver
  const double t_end = static_cast<double>(s.n_steps) * s.h;
  out << "time: h " << format_si(s.h, dim::time) << ", theta " << format_g(s.theta) << ", " << s.n_steps
      << " steps, simulated time " << format_si(t_end, dim::time) << "\n";
  out << "solver: " << describe_settings(s.solver, solver_settings) << "\n";
  out << "detection: alert " << format_si(s.alert, dim::length) << ", skin " << format_si(s.skin, dim::length)
      << "\n";

  // heat
  if (s.thermal.enabled) {
    const core::ThermalState& th = config.state.heat;
    const core::ThermalNetwork& net = s.heat;
    const double dt = (s.mechanics ? s.thermal.every : 1) * s.h;
    const bool expl = s.thermal.integrator == core::ThermalIntegrator::explicit_euler;
    long held = 0;
    for (core::Index d = 0; d < net.n_disks; ++d) held += net.fixed[static_cast<std::size_t>(d)];
    // (the bound, the auto choice and the mean coordination come from the contact network: of a packing as
    // placed they would describe overlaps, not the run)
    const bool network = config.packing_relaxed;
    out << "heat: T0 " << format_g(s.thermal.T0) << " K, psi " << format_g(s.thermal.psi) << ", ";
    if (s.thermal.integrator_auto && !network) {
      out << "auto (explicit or implicit, chosen on the relaxed packing)";
    } else {
      out << (expl ? "explicit" : "implicit") << (s.thermal.integrator_auto ? " (auto)" : "");
    }
    out << " Euler, thermal step " << format_si(dt, dim::time)
        << (s.mechanics ? " (every " + std::to_string(s.thermal.every) + " steps)" : "");
    if (network) {
      out << ", explicit bound at t = 0 " << format_si(th.dt_bound, dim::time);
      if (expl && dt > 0.9 * th.dt_bound) out << " (" << std::ceil(dt / (0.9 * th.dt_bound)) << " sub-steps)";
    } else {
      out << ", explicit bound: of the relaxed packing (check --relax)";
    }
    out << ", nu "
        << (s.thermal.nu > 0.0 ? format_g(s.thermal.nu)
                               : s.thermal.nu_pair ? std::string("per pair")
                               : network           ? format_g(net.nu_mean)
                                                   : std::string("of the relaxed packing"))
        << ", " << held << " held disks\n";
    for (const core::ThermalDomain& d : net.domains) {
      double height = 0.0;
      for (double dy : d.dy) height += dy;
      out << "  boundary domain " << (d.side > 0 ? "above " : "below ") << s.walls[static_cast<std::size_t>(d.wall)].name
          << ": " << d.nx << " x " << d.ny << " cells, " << format_si(height, dim::length) << " deep, rows "
          << format_si(d.dy.front(), dim::length) << " to " << format_si(d.dy.back(), dim::length) << "\n";
    }
  }
  if (!s.mechanics) out << "mechanics: off (each step is one thermal step)\n";

  // preparation (docs/model.md §6)
  if (config.preparation) {
    const PreparationConfig& p = *config.preparation;
    const core::Scene& ps = p.scene;
    const double E_ref = core::load_energy_scale(ps);
    // (bonds are made only where a law is a cohesive zone)
    const bool bonded_laws = std::any_of(s.laws.begin(), s.laws.end(), [](const core::Law& l) {
      return l.kind == core::LawKind::czm;
    });
    out << "preparation: compaction" << (bonded_laws ? " with bonds off" : "") << ", at rest when E_kin < " << format_g(p.rest.fraction) << " E_ref = "
        << format_g(p.rest.fraction * E_ref) << " J" << ", within " << format_si(static_cast<double>(p.rest.max_steps) * ps.h, dim::time)
        << " (" << p.rest.max_steps << " steps of " << format_si(ps.h, dim::time) << "); then "
        << (bonded_laws ? "bonds for the pairs within bond_distance, then " : "") << "the shear\n";
    out << "  laws: sample-sample mu " << format_g(ps.laws[static_cast<std::size_t>(ps.sample_law)].mu);
    for (const auto& w : ps.walls) out << ", sample-" << w.name << " wall mu " << format_g(ps.laws[static_cast<std::size_t>(w.law)].mu);
    out << " (Coulomb)\n";
    for (const auto& w : ps.walls) {
      out << "  " << w.name << ": x and rotation held; y: " << describe_dof(w.dof[1], 1) << "\n";
    }
  }

  // outputs and estimates
  const RunEstimate e = estimate_run(config);
  out << "outputs:\n";
  if (config.output.series_interval > 0.0) {
    out << "  series: every " << format_si(config.output.series_interval, dim::time) << ", " << e.series_rows
        << " rows\n";
  } else {
    out << "  series: none\n";
  }
  if (config.output.snapshot_interval > 0.0) {
    out << "  snapshots: every " << format_si(config.output.snapshot_interval, dim::time) << ", " << e.snapshots
        << " snapshots" << (config.output.contacts ? ", with contacts" : "") << "\n";
  } else {
    out << "  snapshots: none\n";
  }
  if (config.output.checkpoint) {
    out << "  checkpoints (OUT/checkpoint.h5):";
    if (config.output.checkpoint_interval > 0.0) out << " every " << format_si(config.output.checkpoint_interval, dim::time) << ",";
    if (config.output.checkpoint_wall_interval > 0.0) {
      out << " every " << format_si(config.output.checkpoint_wall_interval, dim::time) << " of wall time,";
    }
    out << " at the end and on a stop signal\n";
  } else {
    out << "  checkpoints: on a stop signal only\n";
  }
  out << "estimated memory: " << format_bytes(e.memory_bytes);
  for (const auto& r : config.resolved) {
    if (r.path == "limits.memory") out << " (limits.memory: " << format_g(std::stod(r.value_si), 3) << " GiB)";
  }
  out << "\n";
  out << "estimated output size: " << format_bytes(e.output_bytes) << "\n";

  // warnings
  if (!config.warnings.empty()) {
    out << "warnings:\n";
    for (const auto& w : config.warnings) out << "  " << w.str() << "\n";
  }
  return out.str();
}

std::string schema_text() {
  std::ostringstream out;
  out << "tribosim deck keys. Dimensional values need a unit ('3 mm', '10 MPa', '1e5 MPa/mm'); r_mean in a\n"
         "default means packing.r_mean (lattice: packing.radius; file: the mean radius of the file's disks).\n\n";
  std::size_t width = 0;
  for (const auto& k : schema()) width = std::max(width, k.path.size());
  for (const auto& k : schema()) {
    out << k.path << std::string(width + 2 - k.path.size(), ' ') << type_cell(k);
    const std::string unit = unit_cell(k);
    if (!unit.empty() && unit != "-") out << ", in " << unit;
    const std::string def = default_cell(k);
    if (!def.empty()) out << "; " << (k.required || !k.required_for.empty() ? "" : "default ") << def;
    const std::string range = range_text(k);
    if (!range.empty()) out << "; " << range;
    out << "\n" << std::string(width + 2, ' ') << k.doc << kinds_note(k) << "\n";
  }
  return out.str();
}

std::string schema_markdown() {
  std::ostringstream out;
  out << "# Deck reference\n\n"
         "<!-- Generated from io/schema.cpp: regenerate with `tribosim schema --markdown > docs/deck.md`. "
         "A test fails when this file and the schema differ. -->\n\n"
         "A deck is a YAML file of nested sections. Keys are written nested (`time:` then `h: 1e-8 s`); this\n"
         "page names them by their dotted path (`time.h`), which is also how `--set time.h=\"2e-8 s\"` overrides\n"
         "them on the command line.\n\n"
         "## Units\n\n"
         "Every dimensional value carries its unit: `3 mm`, `10 MPa`, `1e-8 s`, `1e5 MPa/mm`, `0.1 mJ/mm^2`,\n"
         "`10 W/(m K)`, `1750 kg/m^3`, `9.81 m/s^2`. A bare number for a dimensional key is an error;\n"
         "dimensionless keys (`theta`, `mu`, `eta`, ...) take bare numbers.\n\n"
         "- Units: `m g s K N Pa J W Hz rad`, and `min`, `h` (60 s, 3600 s; no prefix) and `bar` (1e5 Pa) (`kg`\n"
         "  is k + g; `rad` is dimensionless). Temperatures are in `K` (no `degC`: a temperature scale is not a\n"
         "  unit factor).\n"
         "- Prefixes: `p n u µ m c k M G` (`u` and `µ` both mean micro). A symbol is read as a unit first, then\n"
         "  as prefix + unit: `m` is a metre, `mm` a millimetre, `ms` a millisecond, `Pa` a pascal.\n"
         "- Factors are separated by spaces or `*`; `^N` is an integer power (`m^-3`); one `/` per group puts\n"
         "  everything after it in the denominator (`J/kg K` is `J/(kg K)`); parentheses group.\n\n"
         "## Rules between keys\n\n"
         "- `packing.kind` decides which packing keys apply: `random` needs both walls; `lattice` allows no\n"
         "  walls; `file` allows walls (then `packing.width` and `packing.height` are required).\n"
         "- Keys used only by another packing kind are ignored, with a warning.\n"
         "- `r_mean` in a default means `packing.r_mean` (lattice: `packing.radius`; file: the mean radius of\n"
         "  the file's disks).\n"
         "- Random packings: the walls are rows of `round(width / (2 disk_radius))` disks on `y = 0` and\n"
         "  `y = height`; the sample fills the band between their inner tangents. A deck whose implied area\n"
         "  fraction `count pi r_mean^2 (1 + r_spread^2 / 3) / (width band)` exceeds 0.84 is refused.\n"
         "- Each wall degree of freedom takes at most one of `velocity`, `force` (and, for `y`, `pressure`);\n"
         "  none means velocity 0. A pressure P becomes the force `P width depth` towards the sample.\n"
         "- Laws: give `gamma` or `eta` (`gamma = eta P d_mean depth`, P of the wall with a pressure, upper\n"
         "  first), not both. `czm` needs `C_n`, `C_t` and `w`. Keys a law kind does not use give a warning.\n"
         "- `cohesion.gamma` or `cohesion.eta` is the third body's cohesion in one key: the gamma of every\n"
         "  cohesive and czm law (sample and walls), which then give none of their own. Its eta is reported.\n"
         "- Time: exactly one of `time.duration` (`n_steps = round(duration / h)`) and `time.steps`. Output\n"
         "  intervals may not be shorter than `time.h`.\n"
         "- A `ramp` on a force- or pressure-driven wall degree of freedom raises it linearly from 0 over that time.\n"
         "- `preparation` (its presence switches it on; docs/model.md §6) compacts the sample before the shear:\n"
         "  a random or file packing between walls `lower` and `upper`, bonds off, no heat, Coulomb contacts with\n"
         "  `preparation.laws.<group>.mu`, the walls held in x and rotation and driven in y by\n"
         "  `preparation.walls.<wall>.y` (absent: the shear's force or pressure, else at rest). It ends when the\n"
         "  kinetic energy of the moving bodies falls below `rest` x E_ref (E_ref: the applied wall forces times\n"
         "  the mean particle diameter), after the ramps; not at rest within `max_time`, the run stops (exit 3).\n"
         "  The bonds are then made on the prepared sample, and the shear starts from it at t = 0.\n"
         "- A prepared sample (`prepared.h5` of `tribosim prepare` or `output.prepared`) is a packing file that\n"
         "  carries its cell: as `packing.file` it fixes `packing.width` and `packing.height`, and the deck's\n"
         "  preparation is skipped.\n\n"
         "## Errors\n\n"
         "All errors of a deck are reported at once, as `file:line:col: key.path: message`. Errors in an\n"
         "override are located as `--set:N:col`, N counting the `--set` options from 1.\n\n"
         "## Keys\n";
  for (const auto& [top, keys] : sections()) {
    out << "\n### " << (top.empty() ? std::string("Top level") : "`" + top + "`") << "\n\n";
    out << "| key | type | unit | default | range | description |\n";
    out << "|---|---|---|---|---|---|\n";
    for (const KeySpec* k : keys) {
      const std::string def = default_cell(*k);
      const std::string range = range_text(*k);
      out << "| `" << k->path << "` | " << type_cell(*k) << " | " << unit_cell(*k) << " | "
          << (def.empty() ? std::string() : (k->required || !k->required_for.empty()) && !k->default_text
                                                ? def
                                                : "`" + def + "`")
          << " | " << (range.empty() ? std::string() : "`" + range + "`") << " | " << k->doc << kinds_note(*k)
          << " |\n";
    }
  }
  return out.str();
}

}  // namespace tribo::io
