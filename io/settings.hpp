// Settings sections that declare themselves: one table per section, each row a key bound to a field of the
// typed core record it sets (its type, unit, range, default and doc). The schema's keys of the section (so
// docs/deck.md and `tribosim schema`), the deck's reading of it and `check`'s description of it are all made
// from the table: a new setting is one row here, its field in the core record and its use in core.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/assemble.hpp"
#include "core/prepare.hpp"
#include "core/scene.hpp"
#include "io/deck.hpp"
#include "io/schema.hpp"
#include "io/units.hpp"

namespace tribo::io {

// One key of a section bound to a field of the record R.
template <class R>
struct Setting {
  std::string_view key;                         // under the section
  Type type = Type::real;
  double R::*real = nullptr;                    // Type::real
  int R::*integer = nullptr;                    // Type::integer
  bool R::*boolean = nullptr;                   // Type::boolean
  std::span<const std::string_view> choices{};  // Type::choice: the names, the field set and read by index
  void (*set_choice)(R&, std::size_t) = nullptr;
  std::size_t (*get_choice)(const R&) = nullptr;
  Dimension dim{};                              // Type::real
  std::string_view unit_hint{};
  std::string_view doc{};
  std::string_view default_text{};              // in deck units; empty: none
  double min = -no_limit;
  bool min_exclusive = false;
  double max = no_limit;
  bool max_exclusive = false;
  bool required = false;                        // the deck must give it
  bool derived = false;                         // default_text is a rule from other keys ("time.h")
};

// The schema's keys of a section, in the table's order; `kinds`: the packing kinds that use them (empty: all).
template <class R, std::size_t N>
void declare_settings(std::vector<KeySpec>& keys, std::string_view section, const std::array<Setting<R>, N>& table,
                      const std::vector<std::string>& kinds = {}) {
  for (const Setting<R>& s : table) {
    KeySpec k;
    k.path = std::string(section) + "." + std::string(s.key);
    k.type = s.type;
    k.dim = s.dim;
    k.unit_hint = std::string(s.unit_hint);
    k.doc = std::string(s.doc);
    if (!s.default_text.empty()) k.default_text = std::string(s.default_text);
    k.min = s.min;
    k.min_exclusive = s.min_exclusive;
    k.max = s.max;
    k.max_exclusive = s.max_exclusive;
    k.required = s.required;
    k.derived = s.derived;
    k.kinds = kinds;
    for (const std::string_view c : s.choices) k.choices.emplace_back(c);
    keys.push_back(std::move(k));
  }
}

// A record's settings as `check` prints them: "key value, key value, ..." in the table's order (reals in SI).
template <class R, std::size_t N>
std::string describe_settings(const R& record, const std::array<Setting<R>, N>& table) {
  std::string out;
  for (const Setting<R>& s : table) {
    if (!out.empty()) out += ", ";
    out += s.key;
    out += " ";
    switch (s.type) {
      case Type::real: out += format_si(record.*s.real, s.dim); break;
      case Type::integer: out += std::to_string(record.*s.integer); break;
      case Type::boolean: out += record.*s.boolean ? "true" : "false"; break;
      case Type::choice: out += s.choices[s.get_choice(record)]; break;
      default: break;
    }
  }
  return out;
}

// --- the NLGS solver (docs/model.md §3): core::SolverSettings ---
inline constexpr std::array<std::string_view, 3> acceleration_names{"none", "anderson", "nncg"};  // core::Acceleration
inline constexpr std::array<std::string_view, 2> on_cap_names{"warn", "error"};
inline constexpr std::array<std::string_view, 2> damage_scheme_names{"recheck", "fixed_point"};  // core::DamageScheme
inline constexpr std::array<Setting<core::SolverSettings>, 12> solver_settings{{
    {.key = "tol", .real = &core::SolverSettings::tol, .doc = "Quad convergence tolerance", .default_text = "1.666e-4",
     .min = 0.0, .min_exclusive = true},
    {.key = "max_sweeps", .type = Type::integer, .integer = &core::SolverSettings::max_sweeps,
     .doc = "sweep cap per step", .default_text = "1000", .min = 1.0},
    {.key = "check_every", .type = Type::integer, .integer = &core::SolverSettings::check_every,
     .doc = "sweeps between convergence checks", .default_text = "10", .min = 1.0},
    {.key = "relaxation", .real = &core::SolverSettings::relaxation,
     .doc = "relaxation omega of the Gauss-Seidel sweep (LMGC90's RELAX): each impulse moves omega of the way to its "
            "local solution; 1 < omega < 2 over-relaxes, which needs fewer sweeps on bonded samples; the converged "
            "solution and the Quad check do not depend on it",
     .default_text = "1", .min = 0.0, .min_exclusive = true, .max = 2.0},
    {.key = "damage_tol", .real = &core::SolverSettings::damage_tol,
     .doc = "implicit damage (docs/model.md §4.3): at a converged check each bond's beta is re-evaluated at that "
            "iterate, and a move of beta larger than damage_tol of itself is applied (a smaller one is not, so beta "
            "lags by at most this); the step ends when Quad holds on the latest beta (solver.damage_scheme)",
     .default_text = "1e-6", .min = 0.0, .min_exclusive = true},
    {.key = "damage_scheme", .type = Type::choice, .choices = damage_scheme_names,
     .set_choice = [](core::SolverSettings& s, std::size_t k) { s.damage_scheme = static_cast<core::DamageScheme>(k); },
     .get_choice = [](const core::SolverSettings& s) { return static_cast<std::size_t>(s.damage_scheme); },
     .doc = "what follows a damage re-evaluation that moved a beta (docs/model.md §4.3): recheck, the Quad residual "
            "taken again at once on the new operators, the step done if it is still below tol, else the sweeps go "
            "on; fixed_point, the sweeps go on until a converged check moves no beta (the earlier default, kept "
            "for comparison)",
     .default_text = "recheck"},
    {.key = "acceleration", .type = Type::choice, .choices = acceleration_names,
     .set_choice = [](core::SolverSettings& s, std::size_t k) { s.acceleration = static_cast<core::Acceleration>(k); },
     .get_choice = [](const core::SolverSettings& s) { return static_cast<std::size_t>(s.acceleration); },
     .doc = "how the sweeps are accelerated (docs/model.md §3): none; anderson, each sweep started from the "
            "least-squares extrapolation of the last `depth` sweeps; nncg, the nonsmooth nonlinear conjugate "
            "gradient. Every iterate checked or kept is a sweep's output, and the Quad check is the same",
     .default_text = "anderson"},
    {.key = "depth", .type = Type::integer, .integer = &core::SolverSettings::depth,
     .doc = "acceleration anderson: sweeps its extrapolation remembers", .default_text = "3", .min = 1.0, .max = 8.0},
    {.key = "predict_checks", .type = Type::boolean, .boolean = &core::SolverSettings::predict_checks,
     .doc = "accelerated: once a step has made its first check, check also when the residual predicted from the "
            "sweep's own Quad measure of its changes (anderson; nncg: from the change) is below tol, not only every "
            "check_every sweeps",
     .default_text = "true"},
    {.key = "stall_after", .type = Type::integer, .integer = &core::SolverSettings::stall_after,
     .doc = "acceleration anderson: past this many sweeps, a step whose sweeps' change has not fallen by a tenth in "
            "the last 50 has stalled (a cycle the history does not break) and goes on with plain sweeps "
            "over-relaxed at stall_relaxation to its end (0: never; 400 halves the capped steps of cell-small at 1 MPa, "
            "10 m/s, gamma 0.38 N and caps 2 steps of the paper's cell that converge without it)",
     .default_text = "0", .min = 0.0},
    {.key = "stall_relaxation", .real = &core::SolverSettings::stall_relaxation,
     .doc = "the relaxation omega of the sweeps past stall_after", .default_text = "1.5", .min = 0.0,
     .min_exclusive = true, .max = 2.0},
    {.key = "on_cap", .type = Type::choice, .choices = on_cap_names,
     .set_choice = [](core::SolverSettings& s, std::size_t k) { s.cap_is_error = k == 1; },
     .get_choice = [](const core::SolverSettings& s) -> std::size_t { return s.cap_is_error ? 1 : 0; },
     .doc = "what a step reaching the cap does", .default_text = "warn"},
}};
static_assert(static_cast<std::size_t>(core::DamageScheme::recheck) == 0 &&
              static_cast<std::size_t>(core::DamageScheme::fixed_point) == 1);
static_assert(static_cast<std::size_t>(core::Acceleration::none) == 0 &&
              static_cast<std::size_t>(core::Acceleration::anderson) == 1 &&
              static_cast<std::size_t>(core::Acceleration::nncg) == 2);

// --- heat (docs/model.md §5): core::ThermalSettings; the section's presence switches it on. Between the two
// tables the schema has thermal.fixed.<wall> (a wall's disks held: per wall, io/deck.cpp); the boundary
// domains are on when domains.height is given ---
inline constexpr std::array<std::string_view, 3> integrator_names{"auto", "explicit", "implicit"};
inline constexpr std::array<std::string_view, 2> coordination_names{"mean", "pair"};
inline constexpr std::array<Setting<core::ThermalSettings>, 9> thermal_settings{{
    {.key = "T0", .real = &core::ThermalSettings::T0, .dim = dim::temperature, .unit_hint = "K",
     .doc = "initial and reference temperature", .default_text = "300 K", .min = 0.0, .min_exclusive = true,
     .max = 1e5},
    {.key = "psi", .real = &core::ThermalSettings::psi, .doc = "share of the dissipated energy that becomes heat",
     .default_text = "1", .min = 0.0, .max = 1.0},
    {.key = "integrator", .type = Type::choice, .choices = integrator_names,
     .set_choice =
         [](core::ThermalSettings& t, std::size_t k) {
           t.integrator_auto = k == 0;
           t.integrator = k == 2 ? core::ThermalIntegrator::implicit_euler : core::ThermalIntegrator::explicit_euler;
         },
     .get_choice =
         [](const core::ThermalSettings& t) -> std::size_t {
           return t.integrator_auto ? 0 : t.integrator == core::ThermalIntegrator::explicit_euler ? 1 : 2;
         },
     .doc = "explicit Euler (the paper's), implicit backward Euler, or auto: explicit when the thermal step is within "
            "the stability bound at t = 0, else implicit",
     .default_text = "auto"},
    {.key = "every", .type = Type::integer, .integer = &core::ThermalSettings::every,
     .doc = "mechanical steps per thermal step (dt_th = every h)", .default_text = "100", .min = 1.0},
    {.key = "nu", .real = &core::ThermalSettings::nu,
     .doc = "coordination of H^c = pi k L_z / nu (absent: thermal.coordination)", .min = 0.0, .min_exclusive = true},
    {.key = "coordination", .type = Type::choice, .choices = coordination_names,
     .set_choice = [](core::ThermalSettings& t, std::size_t k) { t.nu_pair = k == 1; },
     .get_choice = [](const core::ThermalSettings& t) -> std::size_t { return t.nu_pair ? 1 : 0; },
     .doc = "nu of H^c: mean (the sample's mean bond count at t = 0, LMGC90's) or pair (the mean of the two "
            "particles' own counts)",
     .default_text = "mean"},
    {.key = "max_substeps", .type = Type::integer, .integer = &core::ThermalSettings::max_substeps,
     .doc = "explicit: a thermal step needing more sub-steps than this stops the run", .default_text = "1000",
     .min = 1.0},
    {.key = "hold_below", .real = &core::ThermalSettings::hold_below, .dim = dim::length, .unit_hint = "mm",
     .doc = "disks whose centre is below this height are held at hold_T"},
    {.key = "hold_T", .real = &core::ThermalSettings::hold_T, .dim = dim::temperature, .unit_hint = "K",
     .doc = "temperature of the held disks", .min = 0.0, .min_exclusive = true},
}};
inline constexpr std::array<Setting<core::ThermalSettings>, 4> thermal_domain_settings{{
    {.key = "domains.height", .real = &core::ThermalSettings::domain_height, .dim = dim::length, .unit_hint = "mm",
     .doc = "boundary domains (paper §4.4): continuum grids below wall lower and above wall upper, this high from "
            "the wall's outer disks' centres to a far edge held at T0 (the paper: 10 h); absent: none",
     .min = 0.0, .min_exclusive = true},
    {.key = "domains.cells_x", .type = Type::integer, .integer = &core::ThermalSettings::domain_cells_x,
     .doc = "grid cells across the period (absent: one per outer-disk diameter, whatever the wall's disk count)",
     .min = 1.0},
    {.key = "domains.first_dy", .real = &core::ThermalSettings::domain_first_dy, .dim = dim::length,
     .unit_hint = "mm",
     .doc = "height of the grid row next to the wall (absent: the mean diameter of the wall's outer disks)",
     .min = 0.0, .min_exclusive = true},
    {.key = "domains.growth", .real = &core::ThermalSettings::domain_growth,
     .doc = "each grid row this much taller than the one before it", .default_text = "1.1", .min = 1.0},
}};

// --- outputs and the run's checks (docs/outputs.md, docs/model.md §8): io::OutputConfig. A key absent leaves its
// field off (0: no series, no snapshots, no checkpoints by interval); output.checkpoint's presence also asks
// for a checkpoint at the end (io/deck.cpp) ---
inline constexpr std::array<Setting<OutputConfig>, 6> output_settings{{
    {.key = "series.interval", .real = &OutputConfig::series_interval, .dim = dim::time, .unit_hint = "s",
     .doc = "time between time-series rows (absent: no series)", .min = 0.0, .min_exclusive = true},
    {.key = "snapshots.interval", .real = &OutputConfig::snapshot_interval, .dim = dim::time, .unit_hint = "s",
     .doc = "time between snapshots (absent: no snapshots)", .min = 0.0, .min_exclusive = true},
    {.key = "contacts", .type = Type::boolean, .boolean = &OutputConfig::contacts,
     .doc = "write the contact network in snapshots", .default_text = "false"},
    {.key = "prepared", .type = Type::boolean, .boolean = &OutputConfig::prepared,
     .doc = "write the prepared sample (after the preparation, before bonding) to prepared.h5, a packing file that "
            "other runs can start from",
     .default_text = "false"},
    {.key = "checkpoint.interval", .real = &OutputConfig::checkpoint_interval, .dim = dim::time, .unit_hint = "s",
     .doc = "simulated time between checkpoints (OUT/checkpoint.h5, for tribosim run --restart); the section's "
            "presence also writes one at the end of the run",
     .min = 0.0, .min_exclusive = true},
    {.key = "checkpoint.wall_interval", .real = &OutputConfig::checkpoint_wall_interval, .dim = dim::time,
     .unit_hint = "s", .doc = "wall-clock time between checkpoints (e.g. 10 min)", .min = 0.0, .min_exclusive = true},
}};
inline constexpr std::array<std::string_view, 2> on_energy_error_names{"warn", "stop"};
inline constexpr std::array<Setting<OutputConfig>, 2> checks_settings{{
    {.key = "energy_error", .real = &OutputConfig::max_energy_error,
     .doc = "the largest energy_error (the numerical share of the energy balance, a series column) the run may "
            "reach; measured at each series row, so it needs output.series (absent: not checked)",
     .min = 0.0, .min_exclusive = true, .max = 1.0},
    {.key = "on_energy_error", .type = Type::choice, .choices = on_energy_error_names,
     .set_choice = [](OutputConfig& o, std::size_t k) { o.stop_on_energy_error = k == 1; },
     .get_choice = [](const OutputConfig& o) -> std::size_t { return o.stop_on_energy_error ? 1 : 0; },
     .doc = "what a series row above checks.energy_error does: warn (once; the warning is also in run.json), or "
            "stop (exit 3, the last good state saved: the state of the row before)",
     .default_text = "warn"},
}};

// --- the preparation (docs/model.md §6): core::PreparationSettings, for random and file packings; the section's
// presence switches it on. After the table the schema has preparation.walls.<wall>.y, the drives of the
// compaction (io/drive_params.hpp) ---
inline constexpr std::array<Setting<core::PreparationSettings>, 7> preparation_settings{{
    {.key = "enabled", .type = Type::boolean, .boolean = &core::PreparationSettings::enabled,
     .doc = "false: the section is ignored and the shear starts from the packing as generated (--set "
            "preparation.enabled=false compares the two)",
     .default_text = "true"},
    {.key = "h", .real = &core::PreparationSettings::h, .dim = dim::time, .unit_hint = "s",
     .doc = "time step of the compaction", .default_text = "time.h", .min = 0.0, .min_exclusive = true,
     .derived = true},
    {.key = "max_time", .real = &core::PreparationSettings::max_time, .dim = dim::time, .unit_hint = "ms",
     .doc = "the compaction must come to rest within this simulated time, else the run stops (exit 3)",
     .default_text = "1 ms", .min = 0.0, .min_exclusive = true},
    {.key = "rest", .real = &core::PreparationSettings::rest,
     .doc = "at rest when the kinetic energy of the moving bodies is below rest x E_ref, E_ref = the walls' applied "
            "load x the mean particle diameter",
     .default_text = "1e-10", .min = 0.0, .min_exclusive = true},
    {.key = "laws.sample.mu", .real = &core::PreparationSettings::mu_sample,
     .doc = "Coulomb friction of the sample-sample contacts while compacting (bonds off)", .default_text = "0",
     .min = 0.0},
    {.key = "laws.lower.mu", .real = &core::PreparationSettings::mu_lower,
     .doc = "Coulomb friction of the sample-lower wall contacts while compacting (bonds off)", .default_text = "0",
     .min = 0.0},
    {.key = "laws.upper.mu", .real = &core::PreparationSettings::mu_upper,
     .doc = "Coulomb friction of the sample-upper wall contacts while compacting (bonds off)", .default_text = "0",
     .min = 0.0},
}};

// --- time stepping (docs/model.md §3): core::SceneInput. Between the two tables the schema has time.duration
// and time.steps, which give the number of steps (io/deck.cpp) ---
inline constexpr std::array<Setting<core::SceneInput>, 1> time_step_settings{{
    {.key = "h", .real = &core::SceneInput::h, .dim = dim::time, .unit_hint = "s", .doc = "time step", .min = 0.0,
     .min_exclusive = true, .required = true},
}};
inline constexpr std::array<Setting<core::SceneInput>, 3> time_settings{{
    {.key = "theta", .real = &core::SceneInput::theta, .doc = "Moreau-Jean theta", .default_text = "0.5", .min = 0.5,
     .max = 1.0},
    {.key = "bond_theta", .real = &core::SceneInput::bond_theta,
     .doc = "theta of the CZM bond springs: 0.5 conserves their energy (the budget closes), 1 is implicit Euler, "
            "which damps bond vibrations numerically and converges faster",
     .default_text = "0.5", .min = 0.5, .max = 1.0},
    {.key = "mechanics", .type = Type::boolean, .boolean = &core::SceneInput::mechanics,
     .doc = "false: the bodies stay put and each step is one thermal step of time.h (a static thermal study pays "
            "nothing for the mechanics)",
     .default_text = "true"},
}};

}  // namespace tribo::io
