// The drives of a wall's degree of freedom and their keys, each declared once (docs/model.md §2). A dof of
// walls.<name> (x, y or rotation) takes at most one drive key, which chooses its core::DofMode and gives its
// value; a drive's modifiers (a force's ramp, an oscillation's frequency) are keys read by the modes that use
// them. The schema (so docs/deck.md and `tribosim schema`), the deck's reading of a dof, `check`'s rules (one
// drive per dof, a modifier needed by a mode, a modifier ignored by a mode) and `check`'s description of a dof
// are made from these tables. A new drive is a row here and its mode's hooks in core::WallDof (core/scene.hpp).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/scene.hpp"
#include "io/units.hpp"

namespace tribo::io {

// A set of a wall's degrees of freedom, and one of them by its index (0 x, 1 y, 2 rotation).
using Dofs = std::uint8_t;
inline constexpr Dofs every_dof = 0b111;
constexpr Dofs dof_bit(std::size_t d) { return static_cast<Dofs>(1u << d); }
inline constexpr std::array<std::string_view, 3> dof_keys{"x", "y", "rotation"};

// A set of drive modes.
using DriveModes = std::uint8_t;
constexpr DriveModes mode_bit(core::DofMode m) { return static_cast<DriveModes>(1u << static_cast<unsigned>(m)); }

// A quantity's dimension and unit on a translation dof (x, y) and on the rotation.
struct DofUnit {
  Dimension dim;
  std::string_view unit_hint;
  Dimension rot_dim;
  std::string_view rot_unit_hint;

  Dimension of(std::size_t d) const { return d == 2 ? rot_dim : dim; }
  std::string_view hint_of(std::size_t d) const { return d == 2 ? rot_unit_hint : unit_hint; }
};

// A key that chooses a dof's drive and gives its value (core::WallDof::value).
struct DriveKind {
  std::string_view key;   // under walls.<name>.<dof>
  core::DofMode mode;
  std::string_view what;  // `check`'s description names the mode by the first kind's `what`
  DofUnit unit;
  std::string_view doc;
  Dofs dofs = every_dof;  // the dofs it drives
  double min = -HUGE_VAL; // its range (a pressure is >= 0)
  bool pressure = false;  // a pressure P on y: the force P width depth towards the sample
  bool preparation = false;  // also a drive of the preparation's y (preparation.walls.<name>.y)
};

// In the schema's order; on a shear dof that names none, the first (velocity 0).
inline constexpr std::array<DriveKind, 4> drive_kinds{{
    {"velocity", core::DofMode::velocity, "velocity", {dim::velocity, "m/s", dim::angular_velocity, "rad/s"},
     "imposed velocity", every_dof, -HUGE_VAL, false, true},
    {"force", core::DofMode::force, "force", {dim::force, "N", dim::torque, "N m"},
     "applied force (a torque on the rotation): the dof is free under it, the contacts and gravity", every_dof,
     -HUGE_VAL, false, true},
    {"pressure", core::DofMode::force, "force", {dim::pressure, "MPa", dim::pressure, "MPa"},
     "pressure on the sample, y free: the force P width depth towards the sample", dof_bit(1), 0.0, true, true},
    {"amplitude", core::DofMode::oscillation, "oscillation of amplitude", {dim::length, "um", dim::none, "rad"},
     "reciprocating motion (fretting), imposed: the displacement amplitude sin(2 pi frequency t) from the start",
     every_dof},
}};

// A key that modifies the modes that read it.
struct DriveParam {
  std::string_view key;
  double core::WallDof::*field;
  DofUnit unit;
  std::string_view doc;
  DriveModes read_by;       // the modes that read it (given with another drive: a warning, ignored)
  DriveModes required_by;   // the modes that need it given
  double min = 0.0;         // its range
  bool min_exclusive = false;
  std::string_view symbol;  // the unit `check` shows its SI value in, when its dimension's would mislead
                            // (Hz, not the rad/s of 1/s); empty: the dimension's
};

inline constexpr std::array<DriveParam, 2> drive_params{{
    {"ramp", &core::WallDof::ramp, {dim::time, "ms", dim::time, "ms"},
     "the force or pressure rises linearly from 0 over this time (absent: applied at once)",
     mode_bit(core::DofMode::force), 0, 0.0, false, ""},
    {"frequency", &core::WallDof::frequency, {dim::angular_velocity, "Hz", dim::angular_velocity, "Hz"},
     "frequency of the oscillation, in cycles per second (required with amplitude; a value in rad/s is refused)",
     mode_bit(core::DofMode::oscillation), mode_bit(core::DofMode::oscillation), 0.0, true, "Hz"},
}};

// The first kind of a mode: its name in `check`'s description.
constexpr const DriveKind& drive_kind_of(core::DofMode m) {
  for (const DriveKind& k : drive_kinds)
    if (k.mode == m) return k;
  return drive_kinds.front();
}

// The keys of the kinds that drive dof d (a preparation's only), whose mode is in `modes`, in the table's order.
inline std::vector<std::string> drive_keys(std::size_t d, bool preparation, DriveModes modes = 0xff) {
  std::vector<std::string> out;
  for (const DriveKind& k : drive_kinds) {
    if ((k.dofs & dof_bit(d)) && (!preparation || k.preparation) && (modes & mode_bit(k.mode))) out.emplace_back(k.key);
  }
  return out;
}

}  // namespace tribo::io
