// Deck loading: the tree with marks and the --set overrides (io/deck_tree) -> per-key checks against the
// schema, defaults and cross-field checks (io/deck_check) -> Scene, initial State and run settings (here).
// Every error is collected and thrown once.
#include "io/deck.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <array>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "core/assemble.hpp"
#include "core/detection.hpp"
#include "core/measure.hpp"
#include "core/packing.hpp"
#include "core/stop.hpp"
#include "io/deck_tree.hpp"
#include "io/deck_values.hpp"
#include "io/law_params.hpp"
#include "io/disk_file.hpp"
#include "io/hash.hpp"
#include "io/schema.hpp"
#include "io/units.hpp"
#include "io/utf8.hpp"

namespace tribo::io {

std::string DeckError::str() const {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line) + ":" + std::to_string(column);
  out += ": ";
  if (!key.empty()) out += key + ": ";
  return out + message;
}

namespace {

std::string join_errors(const std::vector<DeckError>& errors) {
  std::string out;
  for (const auto& e : errors) {
    if (!out.empty()) out += '\n';
    out += e.str();
  }
  return out;
}

}  // namespace

DeckErrors::DeckErrors(std::vector<DeckError> errors_, std::vector<DeckError> warnings_)
    : std::runtime_error(join_errors(errors_)), errors(std::move(errors_)), warnings(std::move(warnings_)) {}

namespace {

// The last random packing generated, with what it was generated from: dense_random_packing is a pure,
// bitwise-deterministic function of them, and the points of a sweep (validated one by one, each a full
// load) mostly share their packing keys, so they share its generation (93 % of a cell-small load) instead
// of repeating it. One entry: bounded, and a sweep's packing axes vary slowest or not at all.
struct PackingMemo {
  std::mutex lock;
  bool valid = false;
  core::RandomPackingParams params;
  core::DiskSet obstacles, packing;
  core::PackingReport report;
  std::int64_t generated = 0;
};
PackingMemo& packing_memo() {
  static PackingMemo memo;
  return memo;
}

core::DiskSet memo_random_packing(const core::RandomPackingParams& p, const core::DiskSet& obstacles,
                                  core::PackingReport& report) {
  PackingMemo& m = packing_memo();
  const std::lock_guard<std::mutex> guard(m.lock);
  if (m.valid && m.params == p && m.obstacles == obstacles) {
    report = m.report;
    return m.packing;
  }
  m.valid = false;
  m.packing = core::dense_random_packing(p, obstacles, &m.report);  // (an exception leaves nothing cached)
  ++m.generated;
  m.params = p;
  m.obstacles = obstacles;
  m.valid = true;
  report = m.report;
  return m.packing;
}

// The disks of a disk file, hashed (RunConfig::file_hashes): their centres and radii as read.
std::uint64_t disks_hash(const core::DiskSet& d) {
  std::uint64_t h = fnv_offset;
  for (const std::vector<double>* v : {&d.x, &d.y, &d.r}) {
    h = fnv1a(h, reinterpret_cast<const char*>(v->data()), v->size() * sizeof(double));
  }
  return h;
}

// Phase 6: the scene, its initial state and the run's settings from the checked values.
class SceneBuilder : public DeckValues {
 public:
  SceneBuilder(DeckValues&& deck, const LoadOptions& options) : DeckValues(std::move(deck)), options_(options) {}

  RunConfig run() {
    RunConfig config = build();
    if (!errors_.empty()) throw_errors();
    config.warnings = sorted(warnings_);
    return config;
  }

 private:
  LoadOptions options_;
  std::vector<std::pair<std::string, std::uint64_t>> file_hashes_;  // RunConfig::file_hashes
  std::vector<std::filesystem::path> input_files_;                   // RunConfig::input_files

  // ---- Phase 6: Scene and State ----
  RunConfig build() {
    RunConfig config;
    config.deck_path = path_;
    config.packing_kind = packing_kind();
    config.title = valid("title") ? text("title") : "";
    const std::string kind = packing_kind();

    // scalar settings
    core::SceneInput in;
    in.spatial_order = true;  // neighbours near in memory (core/assemble.hpp)
    in.depth = real("depth");
    in.material.rho = real("material.rho");
    in.material.E = real("material.E");
    in.material.nu = real("material.nu");
    in.material.k_th = real("material.k_th");
    in.material.c = real("material.c");
    in.gravity_x = real("gravity.x");
    in.gravity_y = real("gravity.y");
    read_settings("time", time_step_settings, in);
    read_settings("time", time_settings, in);
    in.n_steps = present("time.steps") ? integer("time.steps") : std::llround(real("time.duration") / in.h);
    if (present("time.duration")) {
      const double steps = real("time.duration") / in.h;
      if (std::fabs(steps - static_cast<double>(in.n_steps)) > 1e-6 * steps) {
        warning(value("time.duration").mark, "time.duration",
                "not a whole number of steps: running " + std::to_string(in.n_steps) + " steps (" +
                    format_si(static_cast<double>(in.n_steps) * in.h, dim::time) + ")");
      }
    }
    read_settings("solver", solver_settings, in.solver);
    if (section_exists("thermal")) {
      core::ThermalSettings& t = in.thermal;
      t.enabled = true;
      read_settings("thermal", thermal_settings, t);
      if (present("thermal.hold_below") != present("thermal.hold_T")) {
        error(mark_of_section("thermal"), present("thermal.hold_below") ? "thermal.hold_T" : "thermal.hold_below",
              "thermal.hold_below and thermal.hold_T go together");
      }
      if (present("thermal.domains.height")) {
        t.domains = true;
        read_settings("thermal", thermal_domain_settings, t);
      }
    }

    // the sample's disks, and the reference radius r_ref of the derived defaults; the cell's width and the
    // distance between the wall rows (a prepared sample or a prepared-sample file fixes them)
    double r_ref = 0.0;
    double width = valid("packing.width") ? real("packing.width") : 0.0;
    double height = valid("packing.height") ? real("packing.height") : 0.0;
    bool file_is_prepared = false;  // a packing file with the cell it was prepared in (docs/model.md §6)
    PackingGeometry geometry;       // what a packing file says of its cell (a prepared sample: walls too)
    if (prepared_ != nullptr) {
      in.particles = prepared_->particles;
      double sum = 0.0;
      for (double r : in.particles.r) sum += r;
      r_ref = in.particles.size() > 0 ? sum / static_cast<double>(in.particles.size()) : 0.0;
      if (std::abs(prepared_->width - width) > 1e-12 * width) {
        error(mark_of_section("packing"), "packing.width", "the prepared sample's width differs from the deck's");
        return config;
      }
      height = prepared_->height;
    } else if (kind == "lattice") {
      const double r = real("packing.radius");
      if (!check_size(static_cast<std::size_t>(integer("packing.nx")) * static_cast<std::size_t>(integer("packing.ny")),
                      "packing.nx")) {
        return config;
      }
      in.particles = core::square_lattice(static_cast<int>(integer("packing.nx")),
                                          static_cast<int>(integer("packing.ny")), r, r, r);
      r_ref = r;
      config.area_fraction = std::numbers::pi / 4.0;
    } else if (kind == "file") {
      try {
        in.particles = read_disk_file(packing_file_path(), &geometry, max_file_disks());
        file_hashes_.emplace_back("packing.file", disks_hash(in.particles));
        input_files_.push_back(packing_file_path());
      } catch (const std::exception& e) {
        error(value("packing.file").mark, "packing.file", e.what());
        return config;
      }
      double sum = 0.0;
      for (double r : in.particles.r) sum += r;
      r_ref = in.particles.size() > 0 ? sum / static_cast<double>(in.particles.size()) : 0.0;
      // A prepared-sample file fixes the cell it was compacted in.
      for (auto [key, file_value, deck_value] :
           {std::tuple{"packing.width", geometry.width, &width}, std::tuple{"packing.height", geometry.height, &height}}) {
        if (file_value <= 0.0) continue;
        if (present(key) && std::abs(*deck_value - file_value) > 1e-9 * file_value) {
          warning(value(key).mark, key,
                  "ignored: the packing file fixes it at " + format_si(file_value, dim::length) + " (" +
                      (geometry.source.empty() ? std::string("a prepared sample") : printable(geometry.source)) + ")");
        }
        *deck_value = file_value;
      }
      // A prepared sample is not prepared again.
      file_is_prepared = geometry.height > 0.0;
      if (file_is_prepared && preparing()) {
        warning(key_mark_of("preparation"), "preparation",
                "skipped: the packing file is a prepared sample (" +
                    (geometry.source.empty() ? std::string("it carries its cell's height") : printable(geometry.source)) + ")");
      }
      if (wall_exists(core::wall_role_lower) || wall_exists(core::wall_role_upper)) {
        if (height <= 0.0) missing("packing.height", "a file packing with walls needs it");
        if (width <= 0.0) missing("packing.width", "a file packing with walls needs it");
        if (width <= 0.0 || height <= 0.0) return config;
      }
    } else {
      r_ref = real("packing.r_mean");
    }
    if (kind == "file" && in.particles.size() > 0 && !check_size(in.particles.size(), "packing.file")) return config;

    // walls (docs/model.md §2): a prepared sample's as compacted; else from a file or a generated row, on
    // the base lines y = 0 (lower) and y = height (upper)
    const bool periodic = kind == "random" ? value("packing.periodic").boolean
                                           : (kind == "file" && width > 0.0) || prepared_ != nullptr;
    in.period_x = periodic ? width : 0.0;
    const std::array<core::DiskSet, 2>& stored = prepared_ != nullptr ? prepared_->walls : geometry.walls;
    std::array<bool, 2> as_stored{};
    const double d_min = smallest_sample_diameter(in, kind, r_ref);
    if (kind != "lattice") {
      for (std::size_t role = 0; role < 2; ++role) {
        const std::string name = core::cell_walls[role];
        if (!wall_exists(name)) continue;
        as_stored[role] = stored[role].size() > 0;
        std::optional<core::DiskSet> disks =
            as_stored[role] ? std::optional<core::DiskSet>(stored[role])
                            : wall_disks(name, r_ref, width, height, periodic, d_min);
        if (!disks) return config;
        core::WallInput w = build_wall(name, std::move(*disks), width, in.depth);
        w.line_y = role == 0 ? 0.0 : height;
        in.walls.push_back(std::move(w));
      }
    }

    // the random sample fills the band between the walls' inner tangents
    if (kind == "random" && prepared_ == nullptr) {
      std::size_t wall_disks = 0;
      for (const auto& w : in.walls) wall_disks += w.disks.size();
      if (!check_size(static_cast<std::size_t>(integer("packing.count")) + wall_disks, "packing.count")) return config;
      core::RandomPackingParams p;
      p.count = static_cast<int>(integer("packing.count"));
      p.r_mean = r_ref;
      p.r_spread = real("packing.r_spread");
      p.width = width;
      p.y_min = band_edge(in, core::wall_role_lower, 0.0);
      p.y_max = band_edge(in, core::wall_role_upper, real("packing.height"));
      p.periodic_x = periodic;
      p.seed = static_cast<std::uint64_t>(integer("packing.seed"));
      p.relax = options_.relax_packing;
      config.packing_relaxed = p.relax;
      core::DiskSet obstacles;
      for (const auto& w : in.walls) {
        obstacles.x.insert(obstacles.x.end(), w.disks.x.begin(), w.disks.x.end());
        obstacles.y.insert(obstacles.y.end(), w.disks.y.begin(), w.disks.y.end());
        obstacles.r.insert(obstacles.r.end(), w.disks.r.begin(), w.disks.r.end());
      }
      core::PackingReport report;
      try {
        in.particles = memo_random_packing(p, obstacles, report);
      } catch (const core::Interrupted&) {
        throw;
      } catch (const std::exception& e) {
        error(value("packing.count").mark, "packing.count", std::string("the random packing failed: ") + e.what());
        return config;
      }
      config.area_fraction = report.area_fraction;
    } else if (kind == "file" && prepared_ == nullptr && !check_file_disks(in, width, height, periodic)) {
      return config;
    }
    if ((kind == "file" || prepared_ != nullptr) && !in.walls.empty()) {
      // the file's disks over the band between the walls' inner tangents
      const double y_min = band_edge(in, core::wall_role_lower, 0.0);
      const double y_max = band_edge(in, core::wall_role_upper, height);
      double area = 0.0;
      for (double r : in.particles.r) area += std::numbers::pi * r * r;
      config.area_fraction = (width > 0.0 && y_max > y_min) ? area / (width * (y_max - y_min)) : 0.0;
    }

    // rough walls cut from the packing (walls.<name>.cut_depth): the preparation cuts the compacted sample
    // (PreparationConfig::cut_depth); a sample that is not prepared is cut now; walls stored as prepared
    // were cut when they were prepared
    const bool will_prepare = preparing() && prepared_ == nullptr && !file_is_prepared && (kind == "random" || kind == "file");
    std::array<double, 2> cut_depth{};
    for (core::WallInput& w : in.walls) {
      const std::size_t role = w.name == core::wall_role_lower ? 0 : 1;
      const std::string key = "walls." + w.name + ".cut_depth";
      if (!valid(key) || as_stored[role]) continue;
      cut_depth[role] = real(key);
      if (!will_prepare) {
        core::glue_into_wall(in.particles, w.disks, w.line_y, cut_depth[role], role == 0 ? -1 : 1);
        if (in.particles.size() == 0) {
          error(value(key).mark, key, "the cut leaves no particle in the sample");
          return config;
        }
      }
    }

    // laws: the sample's (law 0) and each wall's (d_mean = 2 r_ref for eta)
    in.sample_law = build_law("laws.sample", r_ref, 2.0 * r_ref);
    for (auto& w : in.walls) w.law = build_law("walls." + w.name + ".law", r_ref, 2.0 * r_ref);

    // detection distances (derived from the reference radius unless given; 0 is a valid alert)
    const double alert = derived_length("detection.alert", r_ref);
    const double skin = derived_length("detection.skin", r_ref);
    in.alert = alert;
    in.skin = skin;

    // held walls (heat): thermal.fixed.<wall>
    if (in.thermal.enabled) {
      in.thermal.wall_T.assign(in.walls.size(), std::nan(""));
      for (const std::string name : core::cell_walls) {
        if (!present("thermal.fixed." + name)) continue;
        const auto it = std::find_if(in.walls.begin(), in.walls.end(), [&](const auto& w) { return w.name == name; });
        if (it == in.walls.end()) {
          error(value("thermal.fixed." + name).mark, "thermal.fixed." + name, "the deck has no wall " + name);
        } else {
          in.thermal.wall_T[static_cast<std::size_t>(it - in.walls.begin())] = real("thermal.fixed." + name);
        }
      }
    }

    // the contact detection's cell: a period must hold two cells of 2 r_max + alert + skin
    if (periodic) {
      double r_max = 0.0;
      for (double r : in.particles.r) r_max = std::max(r_max, r);
      for (const auto& w : in.walls)
        for (double r : w.disks.r) r_max = std::max(r_max, r);
      const double cell = 2.0 * r_max + alert + skin;
      if (width < 2.0 * cell) {
        error(present("packing.width") ? value("packing.width").mark : mark_of_section("packing"), "packing.width",
              "the periodic width " + format_si(width, dim::length) + " is less than twice the detection cell 2 r_max + alert + skin = " +
                  format_si(cell, dim::length) + " (r_max " + format_si(r_max, dim::length) + ")");
        return config;
      }
    }

    // bodies, masses, wall frames, initial state: core::assemble
    try {
      core::assemble(in, config.scene, config.state);
    } catch (const std::invalid_argument& e) {
      error(mark_of_section("packing"), "packing", e.what());
      return config;
    }
    for (const core::Wall& w : config.scene.walls) {
      const std::string key = "walls." + w.name + ".mass";
      resolved_[key] = {format_full(w.mass), "kg", !given(key)};
    }
    if (!check_finite_scene(config.scene)) return config;
    if (prepared_ != nullptr) config.packing_kind = "prepared";
    if (preparing() && prepared_ == nullptr && !file_is_prepared && (kind == "random" || kind == "file")) {
      config.preparation = build_preparation(in, width);
      if (!config.preparation) return config;
      config.preparation->cut_depth = cut_depth;
    }

    // outputs
    read_settings("output", output_settings, config.output);
    read_settings("checks", checks_settings, config.output);
    config.output.checkpoint = present("output.checkpoint");
    if (config.output.prepared && !config.preparation && prepared_ == nullptr) {
      warning(value("output.prepared").mark, "output.prepared", "ignored: nothing is prepared");
      config.output.prepared = false;
    }

    config.resolved = resolved_list();
    config.file_hashes = file_hashes_;
    config.input_files = input_files_;
    return config;
  }

  // The preparation stage (docs/model.md §6) from the shear stage's input `in`: the same disks and walls,
  // Coulomb laws with the stage's mu, walls held in x and rotation and driven in y as the stage says (else by
  // the shear stage's force or pressure, else at rest), its own time step, no bonds, no heat.
  std::optional<PreparationConfig> build_preparation(const core::SceneInput& in, double width) {
    core::SceneInput prep = in;
    core::PreparationSettings settings;
    read_settings("preparation", preparation_settings, settings);
    const auto coulomb = [&](double mu) {
      core::Law law;
      law.kind = core::LawKind::coulomb;
      law.mu = mu;
      return law;
    };
    prep.sample_law = coulomb(settings.mu_sample);
    double ramp_end = 0.0;
    for (core::WallInput& w : prep.walls) {
      w.law = coulomb(w.name == core::wall_role_lower ? settings.mu_lower : settings.mu_upper);
      const core::WallDof shear_y = w.dof[1];
      w.dof[0] = w.dof[2] = core::WallDof{};
      const std::string q = "preparation.walls." + w.name + ".y";
      if (const DriveKind* kind = given_drive(q, 1, true)) {
        w.dof[1] = read_drive(q, *kind, w.name, width, in.depth);
      } else {
        w.dof[1] = shear_y.free() ? core::WallDof{core::DofMode::force, shear_y.value} : core::WallDof{};
        read_drive_params(q, w.dof[1]);
      }
      ramp_end = std::max(ramp_end, w.dof[1].ramp);
    }
    prep.h = settings.h > 0.0 ? settings.h : in.h;
    resolved_["preparation.h"] = {format_full(prep.h), "s", !given("preparation.h")};
    const double max_time = settings.max_time;
    const double prep_steps = std::ceil(max_time / prep.h * (1.0 - 1e-12));
    if (!(prep_steps <= max_steps)) {
      error(key_mark_of("preparation.max_time"), "preparation.max_time",
            "max_time / h = " + format_g(prep_steps, 3) + " steps: more than a run can take (" + format_g(max_steps, 3) + ")");
      return std::nullopt;
    }
    prep.n_steps = static_cast<std::int64_t>(prep_steps);
    prep.thermal = core::ThermalSettings{};
    prep.mechanics = true;

    PreparationConfig out;
    out.settings = settings;
    core::assemble(prep, out.scene, out.state);
    out.rest.fraction = settings.rest;
    out.rest.not_before = ramp_end;
    out.rest.max_steps = prep.n_steps;
    out.lower = out.scene.lower_wall;
    out.upper = out.scene.upper_wall;
    if (core::load_energy_scale(out.scene) <= 0.0) {
      error(key_mark_of("preparation"), "preparation",
            "nothing compacts the sample: give a wall a y force or pressure (preparation.walls.<wall>.y)");
      return std::nullopt;
    }
    if (ramp_end > max_time) {
      error(key_mark_of("preparation.max_time"), "preparation.max_time", "shorter than the load ramp");
      return std::nullopt;
    }
    return out;
  }

  // A dof driven by `kind` under `q`, with its modifiers: a pressure P is the force P width depth towards the
  // sample.
  core::WallDof read_drive(const std::string& q, const DriveKind& kind, const std::string& wall, double width,
                           double depth) const {
    core::WallDof dof{kind.mode, real(q + "." + std::string(kind.key))};
    if (kind.pressure) dof.value *= (wall == core::wall_role_upper ? -1.0 : 1.0) * width * depth;
    read_drive_params(q, dof);
    return dof;
  }

  // The modifiers under `q` that the dof's mode reads.
  void read_drive_params(const std::string& q, core::WallDof& dof) const {
    for (const DriveParam& p : drive_params) {
      const std::string key = q + "." + std::string(p.key);
      if ((p.read_by & mode_bit(dof.mode)) && valid(key)) dof.*p.field = real(key);
    }
  }

  // One wall from its row of disks: mass (given, or the disks'; the inertia scales with it) and, per degree
  // of freedom, velocity (default 0), force, or (y) pressure P: force P width depth towards the sample.
  core::WallInput build_wall(const std::string& name, core::DiskSet disks, double width, double depth) {
    const std::string p = "walls." + name;
    core::WallInput w;
    w.name = name;
    w.disks = std::move(disks);
    // The mass: given, or the disks' (core::assemble computes it, and the inertia, once).
    w.mass = valid(p + ".mass") ? real(p + ".mass") : 0.0;
    for (std::size_t d = 0; d < dof_keys.size(); ++d) {
      const std::string q = p + "." + std::string(dof_keys[d]);
      const DriveKind* kind = given_drive(q, d, false);
      if (kind == nullptr) kind = &drive_kinds.front();  // held at its default velocity, 0
      if (kind != &drive_kinds.front()) resolved_[q + "." + std::string(drive_kinds.front().key)] = {};
      w.dof[d] = read_drive(q, *kind, name, width, depth);
    }
    return w;
  }

  std::filesystem::path packing_file_path() const { return deck_file_path("packing.file"); }

  // A path key's file: absolute, or relative to the deck's folder (the command line makes a --set's relative
  // path absolute first, app/cli.cpp).
  std::filesystem::path deck_file_path(const std::string& key) const {
    const std::filesystem::path file(text(key));
    if (file.is_absolute()) return file;
    return std::filesystem::path(path_).parent_path() / file;
  }

  // The sample's smallest diameter, m: a random packing's from its radii's range, else its particles'.
  double smallest_sample_diameter(const core::SceneInput& in, const std::string& kind, double r_ref) const {
    if (kind == "random" && prepared_ == nullptr) return 2.0 * r_ref * (1.0 - real("packing.r_spread"));
    double d = HUGE_VAL;
    for (const double r : in.particles.r) d = std::min(d, 2.0 * r);
    return d;
  }

  // The edge of the band the sample fills next to a wall (docs/model.md §2): the lowest top of the lower
  // wall's disks, the highest bottom of the upper wall's (a row's inner tangent); `line` without that wall.
  static double band_edge(const core::SceneInput& in, const std::string& role, double line) {
    for (const core::WallInput& w : in.walls) {
      if (w.name != role) continue;
      const bool lower = role == core::wall_role_lower;
      double e = lower ? HUGE_VAL : -HUGE_VAL;
      for (std::size_t k = 0; k < w.disks.size(); ++k) {
        e = lower ? std::min(e, w.disks.y[k] + w.disks.r[k]) : std::max(e, w.disks.y[k] - w.disks.r[k]);
      }
      return e;
    }
    return line;
  }

  // A wall's disks when no prepared sample holds them (docs/model.md §2): walls.<name>.file, or a generated
  // row on the base line (count, spacing or disk_radius; r_spread, y_spread and seed for an irregular one)
  // whose widest gap must not let the smallest sample disk (d_min) through. nullopt, with an error, when
  // they cannot be made.
  std::optional<core::DiskSet> wall_disks(const std::string& name, double r_ref, double width, double height,
                                          bool periodic, double d_min) {
    const std::string p = "walls." + name;
    const double y0 = name == core::wall_role_lower ? 0.0 : height;
    if (valid(p + ".file")) {
      const std::string key = p + ".file";
      core::DiskSet d;
      try {
        d = read_disk_file(deck_file_path(key), nullptr, max_file_disks());
        file_hashes_.emplace_back(key, disks_hash(d));
        input_files_.push_back(deck_file_path(key));
      } catch (const std::exception& e) {
        error(value(key).mark, key, e.what());
        return std::nullopt;
      }
      for (std::size_t k = 0; k < d.size(); ++k) {
        const double r = d.r[k];
        const std::string which = "disk " + std::to_string(k) + " (r = " + format_si(r, dim::length) + ")";
        if (!(r >= min_magnitude_si && r <= max_magnitude_si && std::abs(d.x[k]) <= max_magnitude_si &&
              std::abs(d.y[k]) <= max_magnitude_si)) {
          error(value(key).mark, key, which + ": outside what tribosim computes with");
          return std::nullopt;
        }
        if ((height > 0.0 && 2.0 * r > height) || (width > 0.0 && 2.0 * r > width)) {
          error(value(key).mark, key, which + " is larger than the cell");
          return std::nullopt;
        }
        if (periodic) d.x[k] -= width * std::floor(d.x[k] / width);  // into the period
      }
      return d;
    }
    const double r = wall_disk_radius(name, r_ref);
    int count = 0;
    std::string count_key = p + ".disk_radius";
    if (valid(p + ".count")) {
      count = static_cast<int>(integer(p + ".count"));
      count_key = p + ".count";
    } else if (valid(p + ".spacing")) {
      count_key = p + ".spacing";
      const double n = width / real(count_key);
      if (n > 1e8 || std::lround(n) < 1) {
        error(value(count_key).mark, count_key, n > 1e8 ? "too many wall disks (width / spacing > 1e8)" : "wider than the cell");
        return std::nullopt;
      }
      count = static_cast<int>(std::lround(n));
    } else {
      count = wall_disk_count(width, r, name);
    }
    if (count < 1) return std::nullopt;
    resolved_[p + ".disk_radius"] = {format_full(r), "m", !given(p + ".disk_radius")};
    resolved_[p + ".count"] = {std::to_string(count), "", !given(p + ".count")};
    core::WallRowParams row;
    row.count = count;
    row.r = r;
    row.length = width;
    row.y0 = y0;
    row.r_spread = real(p + ".r_spread");
    row.y_spread = real(p + ".y_spread");
    row.seed = static_cast<std::uint64_t>(integer(p + ".seed"));
    core::DiskSet disks = core::wall_row(row);
    const double gap = core::widest_row_gap(disks, periodic ? width : 0.0);
    if (gap > d_min) {
      const std::string key = present(p + ".spacing") ? p + ".spacing" : present(p + ".count") ? p + ".count" : count_key;
      error(value_or_section_mark(key), key,
            "the row's widest gap, " + format_si(gap, dim::length) + ", is wider than the smallest sample diameter " +
                format_si(d_min, dim::length) + ": particles would fall through the wall (more disks, or larger ones)");
      return std::nullopt;
    }
    return disks;
  }

  // The memory a scene of `n_disks` needs, against limits.memory (docs/deck.md): false, with an error at
  // `key`, when it is larger. Called before the disks are generated (random, lattice) or assembled (file).
  bool check_size(std::size_t n_disks, const std::string& key) {
    const double bytes = estimated_memory_bytes(static_cast<double>(n_disks), present("thermal"));
    const double limit_gib = memory_limit_gib();
    if (bytes <= limit_gib * 1073741824.0) return true;
    const Mark m = valid(key) ? value(key).mark : mark_of_section("packing");
    error(m, key, "the scene would have " + std::to_string(n_disks) + " disks and need about " +
                      format_g(bytes / 1073741824.0, 3) + " GiB, more than limits.memory = " +
                      format_g(limit_gib, 3) + " GiB" +
                      (given("limits.memory") ? std::string() : " (half of this machine's memory)") +
                      "; make the scene smaller or raise limits.memory");
    return false;
  }

  // The most disks limits.memory lets a packing or wall file declare (checked before its values are read).
  std::size_t max_file_disks() {
    const double per_disk = estimated_memory_bytes(1.0, present("thermal")) - estimated_memory_bytes(0.0, present("thermal"));
    const double n = memory_limit_gib() * 1073741824.0 / per_disk;
    return n >= 1e15 ? static_cast<std::size_t>(1e15) : static_cast<std::size_t>(n);
  }

  // limits.memory in GiB: given, or half the machine's physical memory (recorded in `resolved`).
  double memory_limit_gib() {
    double gib = 0.0;
    if (valid("limits.memory")) {
      gib = real("limits.memory");
    } else {
      const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES)), page = static_cast<double>(sysconf(_SC_PAGESIZE));
      gib = pages > 0 && page > 0 ? 0.5 * pages * page / 1073741824.0 : 4.0;
    }
    resolved_["limits.memory"] = {format_full(gib), "", !given("limits.memory")};
    return gib;
  }

  // A packing file's disks (packing.file): radii in range; with walls, inside the cell and not larger than
  // it; no two overlapping by more than max_file_overlap of the smaller radius (wall disks included). False
  // with an error at packing.file when not.
  bool check_file_disks(const core::SceneInput& in, double width, double height, bool periodic) {
    const Mark m = value("packing.file").mark;
    const core::DiskSet& d = in.particles;
    const std::size_t n = d.size();
    double r_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = d.r[i];
      if (!(r >= min_magnitude_si && r <= max_magnitude_si)) {
        error(m, "packing.file", "disk " + std::to_string(i) + ": r = " + format_si(r, dim::length) +
                                     " is outside what tribosim computes with (from " + format_g(min_magnitude_si) +
                                     " to " + format_g(max_magnitude_si) + " m)");
        return false;
      }
      if (height > 0.0 && (2.0 * r > height || (width > 0.0 && 2.0 * r > width))) {
        error(m, "packing.file", "disk " + std::to_string(i) + " (r = " + format_si(r, dim::length) +
                                     ") is larger than the cell (" + format_si(width, dim::length) + " x " +
                                     format_si(height, dim::length) + ")");
        return false;
      }
      const bool x_out = periodic ? !(d.x[i] >= 0.0 && d.x[i] < width) : !(d.x[i] >= 0.0 && d.x[i] <= width);
      if (!in.walls.empty() && (x_out || !(d.y[i] > 0.0 && d.y[i] < height))) {
        error(m, "packing.file", "disk " + std::to_string(i) + " at (" + format_si(d.x[i], dim::length) + ", " +
                                     format_si(d.y[i], dim::length) + ") is outside the cell [0, " +
                                     format_si(width, dim::length) + "] x [0, " + format_si(height, dim::length) + "]");
        return false;
      }
      r_max = std::max(r_max, r);
    }
    // Every disk, the walls' after the file's.
    std::vector<double> x(d.x), y(d.y), r(d.r);
    for (const auto& w : in.walls) {
      x.insert(x.end(), w.disks.x.begin(), w.disks.x.end());
      y.insert(y.end(), w.disks.y.begin(), w.disks.y.end());
      r.insert(r.end(), w.disks.r.begin(), w.disks.r.end());
      for (double rw : w.disks.r) r_max = std::max(r_max, rw);
    }
    // The close pairs through core's cell list (cells of 2 r_max); of the pairs that overlap too much, the one
    // of the lowest sample disk (then the lowest other disk) is named.
    const double L = periodic ? width : 0.0;
    core::CellGrid grid;
    const core::CellShape shape = core::bin_disks(x, y, 2.0 * r_max, L, grid);
    const auto distance = [&](std::size_t i, std::size_t j) {
      const double dx = core::min_image(x[j] - x[i], L), dy = y[j] - y[i];
      return std::sqrt(dx * dx + dy * dy);
    };
    std::size_t bad_i = SIZE_MAX, bad_j = SIZE_MAX;
    core::for_each_cell_pair(shape, grid, [&](core::Index a, core::Index b) {
      const auto i = static_cast<std::size_t>(std::min(a, b)), j = static_cast<std::size_t>(std::max(a, b));
      if (i >= n) return;  // two wall disks
      if (r[i] + r[j] - distance(i, j) > max_file_overlap * std::min(r[i], r[j]) &&
          std::pair(i, j) < std::pair(bad_i, bad_j)) {
        bad_i = i;
        bad_j = j;
      }
    });
    if (bad_i != SIZE_MAX) {
      const std::size_t i = bad_i, j = bad_j;
      const double dist = distance(i, j);
      const double overlap = r[i] + r[j] - dist;
      const std::string other = j < n ? "disk " + std::to_string(j) : "a wall disk";
      error(m, "packing.file",
            dist < 1e-9 * std::min(r[i], r[j])
                ? "disk " + std::to_string(i) + " and " + other + " coincide"
                : "disk " + std::to_string(i) + " and " + other + " overlap by " +
                      format_g(100.0 * overlap / std::min(r[i], r[j]), 3) + " % of the smaller radius (at most " +
                      format_g(100.0 * max_file_overlap, 3) + " %)");
      return false;
    }
    return true;
  }

  // The assembled scene's derived numbers are finite: the masses and inertias of the bodies. A deck can
  // pass every key's range and still overflow a product (r^2 rho L_z).
  bool check_finite_scene(const core::Scene& s) {
    for (core::Index b = 0; b < s.n_bodies(); ++b) {
      const auto k = static_cast<std::size_t>(b);
      const double m = s.mass[k], inv_I = s.inv_I[k];
      if (!(std::isfinite(m) && m > 0.0 && std::isfinite(inv_I) && std::isfinite(s.inv_mx[k]) && std::isfinite(s.inv_my[k]) &&
            (inv_I > 0.0 || b >= s.n_particles))) {
        error(mark_of_section("material"), "material.rho",
              std::string(b < s.n_particles ? "particle " : "wall ") + std::to_string(b) + ": mass " + format_g(m) +
                  " kg, inverse inertia " + format_g(inv_I) +
                  " 1/(kg m^2): not finite positive numbers (from material.rho, depth and the radii)");
        return false;
      }
    }
    return true;
  }

  // A length key whose default is its schema's fraction of the reference radius; recorded in `resolved`.
  double derived_length(const std::string& p, double r_ref) {
    const KeySpec* spec = find_key(p);
    if (spec == nullptr || !(spec->per_r_mean > 0.0)) throw std::logic_error(p + " has no default per r_mean");
    const double v = valid(p) ? real(p) : spec->per_r_mean * r_ref;
    resolved_[p] = {format_full(v), "m", !given(p)};
    return v;
  }

  // One law from its keys; gamma may come from eta = gamma / (P d_mean L_z) (docs/model.md §4.2).
  core::Law build_law(const std::string& p, double r_ref, double d_mean) {
    core::Law law;
    law.kind = law_kind_of(text(p + ".kind"));
    // Every parameter but the cohesion from its declaration (io/law_params.hpp), whatever the kind reads.
    for (const LawParam& q : law_params) {
      if (q.field == nullptr || q.cohesion) continue;
      const std::string key = p + "." + std::string(q.key);
      law.*q.field = q.per_r_mean > 0.0 ? derived_length(key, r_ref) : valid(key) ? real(key) : q.absent;
    }
    // The cohesion section, when given, is every cohesive and czm law's gamma (check_laws refuses both).
    const bool shared = law.kind != core::LawKind::coulomb && (present("cohesion.gamma") || present("cohesion.eta"));
    const std::string source = shared ? std::string("cohesion") : p;
    const std::string wall = pressure_wall();  // (check_laws: an eta needs one)
    const double P = wall.empty() ? 0.0 : real("walls." + wall + ".y.pressure");
    if (present(source + ".eta")) {
      law.gamma = real(source + ".eta") * P * d_mean * real("depth");
      resolved_[p + ".gamma"] = {format_full(law.gamma), "N", false};
    } else {
      law.gamma = real(source + ".gamma");
      if (shared) resolved_[p + ".gamma"] = {format_full(law.gamma), "N", false};
    }
    // eta, the paper's axis (§5.3), reported for every law with a cohesion when a wall has a pressure
    if (law.kind != core::LawKind::coulomb && P > 0.0) {
      resolved_[p + ".eta"] = {format_full(law.gamma / (P * d_mean * real("depth"))), "", false};
    }
    return law;
  }

  // Shortest text that reads back to the same double.
  static std::string format_full(double v) {
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
  }

  // Every schema key with its SI value (or "" when absent or not used).
  std::vector<ResolvedEntry> resolved_list() const {
    std::vector<ResolvedEntry> out;
    const std::string kind = packing_kind();
    const std::vector<std::string> laws = law_prefixes();
    for (const auto& spec : schema()) {
      ResolvedEntry e;
      e.path = spec.path;
      const bool used_by_kind = spec.kinds.empty() || contains(spec.kinds, kind);
      bool in_use = used_by_kind;
      if (spec.path.rfind("walls.", 0) == 0) {
        const std::string name = split_path(spec.path)[1];
        in_use = in_use && wall_exists(name);
      }
      if (const auto it = resolved_.find(spec.path); it != resolved_.end()) {
        if (!in_use || it->second.value_si.empty()) {
          out.push_back(e);
          continue;
        }
        e.value_si = it->second.value_si;
        e.unit_si = it->second.unit_si;
        e.defaulted = it->second.defaulted;
      } else if (in_use && valid(spec.path)) {
        const Value& v = value(spec.path);
        e.defaulted = v.defaulted;
        switch (spec.type) {
          case Type::real:
            e.value_si = format_full(v.real);
            if (!spec.dim.dimensionless()) e.unit_si = si_unit(spec.dim);
            break;
          case Type::integer: e.value_si = std::to_string(v.integer); break;
          case Type::boolean: e.value_si = v.boolean ? "true" : "false"; break;
          case Type::path: e.value_si = deck_file_path(spec.path).string(); break;
          case Type::string:
          case Type::choice: e.value_si = v.text; break;
        }
      }
      out.push_back(e);
    }
    return out;
  }

  struct Resolved {
    std::string value_si, unit_si;
    bool defaulted = false;
  };
  std::map<std::string, Resolved> resolved_;  // derived values computed while building
};

}  // namespace

RunConfig load_deck_text(const std::string& text, const std::string& path, const std::vector<std::string>& overrides,
                         const core::PreparedSample* prepared, const LoadOptions& options) {
  check_deck_text(text, path);
  RunConfig config = SceneBuilder(check_deck(text, path, overrides, prepared), options).run();
  config.deck_text = text;
  config.overrides = overrides;
  return config;
}

std::int64_t random_packings_generated() {
  PackingMemo& m = packing_memo();
  const std::lock_guard<std::mutex> guard(m.lock);
  return m.generated;
}

double estimated_memory_bytes(double n_disks, bool heat) {
  return base_bytes + n_disks * (per_disk_bytes + (heat ? per_disk_heat_bytes : 0.0));
}

std::int64_t output_every_steps(double interval, double h) {
  if (!(interval > 0.0) || !(h > 0.0)) return 0;
  return static_cast<std::int64_t>(std::clamp(std::round(interval / h), 1.0, 4.0 * max_steps));
}

std::int64_t output_count(std::int64_t every, std::int64_t n_steps) {
  if (every <= 0) return 0;
  return n_steps / every + 1 + (n_steps % every != 0 ? 1 : 0);
}

RunConfig load_deck(const std::string& path, const std::vector<std::string>& overrides, const LoadOptions& options) {
  return load_deck_text(read_deck_file(path), path, overrides, nullptr, options);
}

}  // namespace tribo::io
