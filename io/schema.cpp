// The deck schema table (see docs/deck.md, generated from it) and its lookup helpers.
#include "io/schema.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "core/assemble.hpp"
#include "io/drive_params.hpp"
#include "io/law_params.hpp"
#include "io/settings.hpp"

namespace tribo::io {

namespace {

// Small builders so each key reads as one line of the table.
struct Builder {
  std::vector<KeySpec> keys;

  KeySpec& add(std::string path, Type type, std::string doc) {
    KeySpec k;
    k.path = std::move(path);
    k.type = type;
    k.doc = std::move(doc);
    keys.push_back(std::move(k));
    return keys.back();
  }
  KeySpec& real(std::string path, Dimension d, std::string unit_hint, std::string doc) {
    KeySpec& k = add(std::move(path), Type::real, std::move(doc));
    k.dim = d;
    k.unit_hint = std::move(unit_hint);
    return k;
  }
};

KeySpec& with_default(KeySpec& k, std::string text) {
  k.default_text = std::move(text);
  return k;
}
KeySpec& derived_default(KeySpec& k, std::string rule) {
  k.default_text = std::move(rule);
  k.derived = true;
  return k;
}
// A length whose default is `fraction` r_mean (the core's constant: one home for the number).
KeySpec& per_r_mean(KeySpec& k, double fraction) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, fraction).ptr;
  derived_default(k, std::string(text, end) + " r_mean");
  k.per_r_mean = fraction;
  return k;
}
KeySpec& above(KeySpec& k, double min) {  // > min
  k.min = min;
  k.min_exclusive = true;
  return k;
}
KeySpec& at_least(KeySpec& k, double min) {  // >= min
  k.min = min;
  return k;
}
KeySpec& kinds(KeySpec& k, std::vector<std::string> packing_kinds) {
  k.kinds = std::move(packing_kinds);
  return k;
}

// The keys of an interaction law under `prefix` (laws.sample, walls.<name>.law): io/law_params.hpp's tables.
void add_law(Builder& b, const std::string& prefix, const std::string& what) {
  KeySpec& kind = b.add(prefix + ".kind", Type::choice, "interaction law for " + what + " (docs/model.md §4)");
  for (const LawKindSpec& k : law_kinds) kind.choices.emplace_back(k.name);
  with_default(kind, std::string(law_kinds.front().name));
  for (const LawParam& p : law_params) {
    KeySpec& k = b.real(prefix + "." + std::string(p.key), p.dim, std::string(p.unit_hint), std::string(p.doc));
    if (p.per_r_mean > 0.0) per_r_mean(k, p.per_r_mean);
    if (!p.default_text.empty()) with_default(k, std::string(p.default_text));
    k.min = p.min;
    k.min_exclusive = p.min_exclusive;
    k.max = p.max;
    k.max_exclusive = p.max_exclusive;
  }
}

// The drive keys of the wall dof d under `q` ("walls.upper.y"; a preparation's y drives only): io/drive_params.hpp's
// tables. A shear dof that names no drive is held at velocity 0.
void add_drives(Builder& b, const std::string& q, std::size_t d, const std::vector<std::string>& wall_kinds,
                bool preparation) {
  DriveModes modes = 0;
  const std::vector<std::string> keys = drive_keys(d, preparation);
  for (const DriveKind& k : drive_kinds) {
    if (!(k.dofs & dof_bit(d)) || (preparation && !k.preparation)) continue;
    modes |= mode_bit(k.mode);
    std::string doc(k.doc);
    std::string others;
    for (const std::string& o : keys) {
      if (o != k.key) others += (others.empty() ? "" : ", ") + o;
    }
    if (!others.empty()) doc += "; not with " + others;
    KeySpec& spec = b.real(q + "." + std::string(k.key), k.unit.of(d), std::string(k.unit.hint_of(d)), doc);
    if (std::isfinite(k.min)) spec.min = k.min;
    if (!preparation && &k == &drive_kinds.front()) with_default(spec, "0 " + std::string(k.unit.hint_of(d)));
    kinds(spec, wall_kinds);
  }
  for (const DriveParam& p : drive_params) {
    if (!(p.read_by & modes)) continue;
    KeySpec& spec = b.real(q + "." + std::string(p.key), p.unit.of(d), std::string(p.unit.hint_of(d)), std::string(p.doc));
    spec.min = p.min;
    spec.min_exclusive = p.min_exclusive;
    kinds(spec, wall_kinds);
  }
}

// One rough wall: its disks, mass, law and how each degree of freedom is driven (docs/model.md §2).
void add_wall(Builder& b, const std::string& name) {
  const std::string p = "walls." + name;
  const std::vector<std::string> wall_kinds{"random", "file"};
  kinds(above(derived_default(b.real(p + ".disk_radius", dim::length, "mm", "radius of the wall's disks"),
                              "packing.r_mean"),
              0),
        wall_kinds);
  // Rough walls (docs/model.md §2): the disks of a generated row, from a file, or cut from the packing.
  kinds(b.add(p + ".file", Type::path,
              "the wall's disks from a packing file (CSV or HDF5, as packing.file; centres in the cell frame: the "
              "lower wall's base line is y = 0, the upper's y = packing.height); not with the row keys"),
        wall_kinds);
  kinds(at_least(b.add(p + ".count", Type::integer,
                       "disks in the generated row (absent: from spacing, else round(width / (2 disk_radius)))"),
                 1),
        wall_kinds);
  kinds(above(b.real(p + ".spacing", dim::length, "mm",
                     "centre-to-centre distance of the row's disks: count = round(width / spacing); a gap wider "
                     "than the smallest sample diameter is refused; not with count"),
              0),
        wall_kinds);
  KeySpec& r_spread = at_least(with_default(b.real(p + ".r_spread", dim::none, "",
                                                   "irregular row: radii uniform in disk_radius (1 +- r_spread)"),
                                            "0"),
                               0);
  r_spread.max = 1;
  r_spread.max_exclusive = true;
  kinds(r_spread, wall_kinds);
  kinds(at_least(with_default(b.real(p + ".y_spread", dim::length, "mm",
                                     "irregular row: centres uniform in the base line +- y_spread"),
                              "0 mm"),
                 0),
        wall_kinds);
  kinds(at_least(with_default(b.add(p + ".seed", Type::integer, "irregular row: same seed, same row"),
                              name == core::wall_role_lower ? "1" : "2"),
                 0),
        wall_kinds);
  kinds(at_least(b.real(p + ".cut_depth", dim::length, "mm",
                        "a wall cut from the packing: after the preparation (before bonding) the particles whose "
                        "centre lies within this distance of the wall's base line are glued into the wall "
                        "(absent: none)"),
                 0),
        wall_kinds);
  kinds(above(derived_default(b.real(p + ".mass", dim::mass, "kg", "mass of the wall"),
                              "sum of its disks' masses"),
              0),
        wall_kinds);
  for (std::size_t d = 0; d < dof_keys.size(); ++d) add_drives(b, p + "." + std::string(dof_keys[d]), d, wall_kinds, false);
  const std::size_t first_law_key = b.keys.size();
  add_law(b, p + ".law", "sample-" + name + " wall contacts");
  for (std::size_t k = first_law_key; k < b.keys.size(); ++k) b.keys[k].kinds = wall_kinds;
}

std::vector<KeySpec> build_schema() {
  Builder b;

  // --- top level ---
  b.add("title", Type::string, "free text describing the deck");
  above(with_default(b.real("depth", dim::length, "mm", "L_z, thickness of the 2D slice (docs/model.md §1)"), "1 mm"),
        0);

  // --- material (docs/model.md §1, Table 1) ---
  above(with_default(b.real("material.rho", dim::density, "kg/m^3", "density"), "1750 kg/m^3"), 0);
  above(with_default(b.real("material.E", dim::pressure, "MPa", "Young's modulus"), "3000 MPa"), 0);
  KeySpec& nu = at_least(with_default(b.real("material.nu", dim::none, "", "Poisson's ratio"), "0.25"), 0);
  nu.max = 0.5;
  nu.max_exclusive = true;
  above(with_default(b.real("material.k_th", dim::conductivity, "W/(m K)", "thermal conductivity"),
                     "10 W/(m K)"),
        0);
  above(with_default(b.real("material.c", dim::specific_heat, "J/(kg K)", "specific heat"), "1500 J/(kg K)"), 0);

  // --- gravity ---
  with_default(b.real("gravity.x", dim::acceleration, "m/s^2", "gravity, x component"), "0 m/s^2");
  with_default(b.real("gravity.y", dim::acceleration, "m/s^2", "gravity, y component"), "0 m/s^2");

  // --- packing ---
  KeySpec& kind = b.add("packing.kind", Type::choice,
                        "random: dense random packing between two rough walls; lattice: square stack; file: "
                        "disks read from a CSV or HDF5 file");
  kind.choices = {"random", "lattice", "file"};
  kind.required = true;
  KeySpec& count = at_least(b.add("packing.count", Type::integer, "number of disks of the sample"), 1);
  count.required_for = {"random"};
  kinds(count, {"random"});
  KeySpec& r_mean = above(b.real("packing.r_mean", dim::length, "mm", "mean disk radius"), 0);
  r_mean.required_for = {"random"};
  kinds(r_mean, {"random"});
  KeySpec& spread = at_least(with_default(b.real("packing.r_spread", dim::none, "",
                                                 "radii uniform in [r_mean (1 - s), r_mean (1 + s)]"),
                                          "0.2"),
                             0);
  spread.max = 0.9;
  kinds(spread, {"random"});
  KeySpec& width = above(b.real("packing.width", dim::length, "mm",
                                "L, the cell width and x period (file: optional, absent = not periodic)"),
                         0);
  width.required_for = {"random"};
  kinds(width, {"random", "file"});
  KeySpec& height = above(b.real("packing.height", dim::length, "mm",
                                 "distance between the centre lines of the two wall rows (file: with walls)"),
                          0);
  height.required_for = {"random"};
  kinds(height, {"random", "file"});
  kinds(at_least(with_default(b.add("packing.seed", Type::integer, "seed of the random packing"), "1"), 0),
        {"random"});
  kinds(with_default(b.add("packing.periodic", Type::boolean, "periodic in x with period width"), "true"),
        {"random"});
  KeySpec& nx = at_least(b.add("packing.nx", Type::integer, "disks per row of the lattice"), 1);
  nx.required_for = {"lattice"};
  kinds(nx, {"lattice"});
  KeySpec& ny = at_least(b.add("packing.ny", Type::integer, "rows of the lattice"), 1);
  ny.required_for = {"lattice"};
  kinds(ny, {"lattice"});
  KeySpec& radius = above(b.real("packing.radius", dim::length, "mm", "disk radius of the lattice"), 0);
  radius.required_for = {"lattice"};
  kinds(radius, {"lattice"});
  KeySpec& file = b.add("packing.file", Type::path,
                        "CSV (header x[mm],y[mm],r[mm] or [m]) or HDF5 (datasets x, y, r in m); a relative path "
                        "is taken from the deck's folder when the deck gives it, from the working directory when "
                        "a --set on the command line does");
  file.required_for = {"file"};
  kinds(file, {"file"});

  // --- walls (random: both required; file: optional; lattice: none) ---
  for (const char* wall : core::cell_walls) add_wall(b, wall);

  // --- the sample-sample law ---
  add_law(b, "laws.sample", "sample-sample contacts");

  // --- the third body's cohesion, one key for every law that has one (docs/model.md §4.2) ---
  at_least(b.real("cohesion.gamma", dim::force, "N",
                  "the third body's cohesion: gamma of every cohesive or czm law (sample, walls); those laws "
                  "then give none of their own; not with eta"),
           0);
  at_least(b.real("cohesion.eta", dim::none, "",
                  "the third body's cohesion as the paper's eta: gamma = eta P d_mean depth for every cohesive "
                  "or czm law (needs a wall with pressure); not with gamma"),
           0);

  // --- preparation (docs/model.md §6): io/settings.hpp, then the compaction's drives ---
  {
    const std::vector<std::string> prep_kinds{"random", "file"};
    declare_settings(b.keys, "preparation", preparation_settings, prep_kinds);
    for (const char* wall : core::cell_walls) {
      // y only: x and rotation are held while compacting; absent: the shear's force or pressure, else at rest
      add_drives(b, std::string("preparation.walls.") + wall + ".y", 1, prep_kinds, true);
    }
  }

  // --- time stepping (docs/model.md §3): io/settings.hpp, and the run's length ---
  declare_settings(b.keys, "time", time_step_settings);
  above(b.real("time.duration", dim::time, "s", "simulated time, n_steps = round(duration / h); not with steps"),
        0);
  at_least(b.add("time.steps", Type::integer, "number of steps; not with duration"), 1);
  declare_settings(b.keys, "time", time_settings);

  // --- heat (docs/model.md §5); the section's presence switches it on ---
  declare_settings(b.keys, "thermal", thermal_settings);
  for (const char* wall : core::cell_walls) {
    above(b.real(std::string("thermal.fixed.") + wall, dim::temperature, "K",
                 std::string("hold the ") + wall + " wall's disks at this temperature (absent: free)"),
          0);
  }
  declare_settings(b.keys, "thermal", thermal_domain_settings);

  // --- NLGS solver (docs/model.md §3): io/settings.hpp ---
  declare_settings(b.keys, "solver", solver_settings);

  // --- contact detection ---
  at_least(per_r_mean(b.real("detection.alert", dim::length, "mm", "a pair with predicted gap below this is a contact"),
                      core::alert_per_r_mean),
           0);
  above(per_r_mean(b.real("detection.skin", dim::length, "mm",
                          "extra distance of the Verlet list (rebuilt after skin/2 of motion)"),
                   core::skin_per_r_mean),
        0);

  // --- outputs, and the checks on the run (docs/model.md §8): io/settings.hpp ---
  declare_settings(b.keys, "output", output_settings);
  declare_settings(b.keys, "checks", checks_settings);

  // --- limits ---
  above(derived_default(b.real("limits.memory", dim::none, "",
                               "memory a run may use, in GiB; a scene whose estimate (check prints it) is larger is "
                               "refused before anything is allocated"),
                        "half the machine's physical memory"),
        0);

  return std::move(b.keys);
}

}  // namespace

const char* type_name(Type t) {
  switch (t) {
    case Type::real: return "real";
    case Type::integer: return "integer";
    case Type::boolean: return "boolean";
    case Type::string: return "string";
    case Type::choice: return "choice";
    case Type::path: return "path";
  }
  return "?";
}

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> table = build_schema();
  return table;
}

const KeySpec* find_key(std::string_view path) {
  for (const auto& k : schema()) {
    if (k.path == path) return &k;
  }
  return nullptr;
}

bool is_section(std::string_view path) {
  if (path.empty()) return true;
  for (const auto& k : schema()) {
    if (k.path.size() > path.size() && k.path.compare(0, path.size(), path) == 0 && k.path[path.size()] == '.') {
      return true;
    }
  }
  return false;
}

std::vector<std::string> children_of(std::string_view section) {
  std::vector<std::string> out;
  const std::size_t skip = section.empty() ? 0 : section.size() + 1;
  for (const auto& k : schema()) {
    if (!section.empty() &&
        !(k.path.size() > section.size() && k.path.compare(0, section.size(), section) == 0 &&
          k.path[section.size()] == '.')) {
      continue;
    }
    const std::string rest = k.path.substr(skip);
    const std::string name = rest.substr(0, rest.find('.'));
    bool seen = false;
    for (const auto& n : out) seen = seen || n == name;
    if (!seen) out.push_back(name);
  }
  return out;
}

std::string format_g(double value, int precision) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, value);
  return buf;
}

std::string format_si(double value, Dimension d) {
  if (d.dimensionless()) return format_g(value);
  return format_g(value) + " " + si_unit(d);
}

std::string range_text(const KeySpec& spec) {
  const bool has_min = std::isfinite(spec.min);
  const bool has_max = std::isfinite(spec.max);
  auto bound = [&](double v) { return v == 0.0 ? std::string("0") : format_si(v, spec.dim); };
  if (has_min && has_max) {
    return std::string(spec.min_exclusive ? "(" : "[") + bound(spec.min) + ", " + bound(spec.max) +
           (spec.max_exclusive ? ")" : "]");
  }
  if (has_min) return std::string(spec.min_exclusive ? "> " : ">= ") + bound(spec.min);
  if (has_max) return std::string(spec.max_exclusive ? "< " : "<= ") + bound(spec.max);
  return "";
}

}  // namespace tribo::io
