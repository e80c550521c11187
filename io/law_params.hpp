// The interaction laws and their parameters, each declared once (docs/model.md §4): the kinds a law section
// (laws.sample, walls.<name>.law) may name, and for each parameter its key, the field of core::Law it sets,
// its unit, range, default and doc, and the kinds that read it or need it. The schema (so docs/deck.md and
// `tribosim schema`), the deck's reading of a law, `check`'s rules (required by a kind, ignored by a kind) and
// `check`'s description of a law are all made from these tables: a new law parameter is one row here, its
// field in core::Law and its use in core.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "core/scene.hpp"
#include "io/units.hpp"

namespace tribo::io {

// A set of law kinds.
using LawKinds = std::uint8_t;
constexpr LawKinds kind_bit(core::LawKind k) { return static_cast<LawKinds>(1u << static_cast<unsigned>(k)); }
inline constexpr LawKinds coulomb_only = kind_bit(core::LawKind::coulomb);
inline constexpr LawKinds with_cohesion = kind_bit(core::LawKind::cohesive) | kind_bit(core::LawKind::czm);
inline constexpr LawKinds czm_only = kind_bit(core::LawKind::czm);
inline constexpr LawKinds every_law = coulomb_only | with_cohesion;

struct LawKindSpec {
  std::string_view name;  // the deck's `kind`
  core::LawKind kind;
};
// In the schema's order of choices; the first is the default.
inline constexpr std::array<LawKindSpec, 3> law_kinds{{
    {"coulomb", core::LawKind::coulomb},   // §4.1 unilateral contact with Coulomb friction
    {"cohesive", core::LawKind::cohesive}, // §4.2 cohesive unilateral law
    {"czm", core::LawKind::czm},           // §4.3 cohesive zone model with damage, cohesive law once broken
}};

// The deck name of a kind.
constexpr std::string_view law_kind_name(core::LawKind k) {
  for (const LawKindSpec& s : law_kinds)
    if (s.kind == k) return s.name;
  return "?";
}

// The kind a deck names (`name` one of law_kinds' names: the schema has checked it); coulomb otherwise.
constexpr core::LawKind law_kind_of(std::string_view name) {
  for (const LawKindSpec& s : law_kinds)
    if (s.name == name) return s.kind;
  return core::LawKind::coulomb;
}

struct LawParam {
  std::string_view key;               // under the law's section
  double core::Law::*field;           // the field it sets; nullptr: another form of a field (eta for gamma)
  Dimension dim;
  std::string_view unit_hint;         // the unit docs and messages show
  std::string_view doc;
  std::string_view default_text;      // in deck units; empty: none (per_r_mean > 0: that rule)
  double per_r_mean = 0.0;            // > 0: the default is this fraction of the mean particle radius
  double min = 0.0;                   // the range (every law parameter has a lower bound)
  bool min_exclusive = false;
  double max = HUGE_VAL;
  bool max_exclusive = false;
  LawKinds read_by = every_law;       // the kinds that read it (given to another kind: a warning, ignored)
  LawKinds required_by = 0;           // the kinds that need it given
  double absent = 0.0;                // the field's value when the key is absent and has no default
  bool cohesion = false;              // the third body's cohesion (gamma, eta): the cohesion section gives it
                                      // to every law that reads it
};

// Every parameter of a law, in the schema's (and docs/deck.md's) order.
inline constexpr std::array<LawParam, 12> law_params{{
    {"mu", &core::Law::mu, dim::none, "", "Coulomb friction coefficient", "0"},
    {"e", &core::Law::e, dim::none, "",
     "Newton's normal restitution: a contact whose predicted gap is closed leaves at -e times its normal velocity "
     "at the step's start (LMGC90's RST_CLB); 0: the inelastic quasi-shock (IQS)",
     "0", 0.0, 0.0, false, 1.0, false, coulomb_only},
    {"gamma", &core::Law::gamma, dim::force, "N", "cohesion force on the slice (cohesive, czm once broken); not with eta",
     "0 N", 0.0, 0.0, false, HUGE_VAL, false, with_cohesion, 0, 0.0, true},
    {"eta", nullptr, dim::none, "",
     "dimensionless cohesion: gamma = eta P d_mean depth (needs a wall with pressure); not with gamma", "", 0.0, 0.0,
     false, HUGE_VAL, false, with_cohesion, 0, 0.0, true},
    {"d_w", &core::Law::d_w, dim::length, "mm", "attraction distance of the cohesion", "", core::d_w_per_r_mean, 0.0,
     false, HUGE_VAL, false, with_cohesion},
    {"C_n", &core::Law::C_n, dim::stiffness_per_area, "MPa/mm", "CZM normal stiffness (required for czm)", "", 0.0, 0.0,
     true, HUGE_VAL, false, czm_only, czm_only},
    {"C_t", &core::Law::C_t, dim::stiffness_per_area, "MPa/mm", "CZM tangential stiffness (required for czm)", "", 0.0,
     0.0, true, HUGE_VAL, false, czm_only, czm_only},
    {"w", &core::Law::w, dim::energy_per_area, "mJ/mm^2", "CZM decohesion energy (required for czm)", "", 0.0, 0.0, true,
     HUGE_VAL, false, czm_only, czm_only},
    {"b", &core::Law::b, dim::damage_viscosity, "N ms/mm", "CZM damage viscosity b of b dbeta/dt = -(w - beta Y)_-",
     "0 N ms/mm", 0.0, 0.0, false, HUGE_VAL, false, czm_only},
    {"beta_break", &core::Law::beta_break, dim::none, "", "a CZM bond with beta below this is broken", "0.01", 0.0, 0.0,
     true, 1.0, true, czm_only},
    {"bond_distance", &core::Law::bond_distance, dim::length, "mm",
     "pairs with a gap below this are bonded at t = 0 (czm)", "", core::bond_distance_per_r_mean, 0.0, false, HUGE_VAL,
     false, czm_only},
    {"loss_gap", &core::Law::loss_gap, dim::length, "mm",
     "czm, LMGC90's behaviour: a bond whose gap exceeds this is lost (broken), as LMGC90 drops a bond whose pair "
     "leaves its alert distance (absent: bonds persist until beta_break)",
     "", 0.0, 0.0, false, HUGE_VAL, false, czm_only, 0, HUGE_VAL},
}};

}  // namespace tribo::io
