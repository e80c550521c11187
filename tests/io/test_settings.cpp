// Settings sections that declare themselves (io/settings.hpp): each row of a table is a key of the schema, is
// read by the deck into its field, and is shown by check, tested through the deck rather than against itself.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "io/deck.hpp"
#include "io/describe.hpp"
#include "io/schema.hpp"
#include "io/settings.hpp"

using namespace tribo;

namespace {

const std::string lattice = std::string(TRIBO_SOURCE_DIR) + "/tests/io/lattice_good.yaml";

// A value other than the default for each solver setting, as --set text, and what the field must then hold.
struct Case {
  std::string set;
  double expect;  // the field's value (a choice: its index; a boolean: 0 or 1)
};
Case case_for(const io::Setting<core::SolverSettings>& s) {
  const std::string key = "solver." + std::string(s.key) + "=";
  switch (s.type) {
    case io::Type::real: {
      const double v = s.max < io::no_limit ? 0.5 * s.max + 0.25 : 3.5e-5;  // (relaxation 1.25)
      return {key + io::format_g(v, 17), v};
    }
    case io::Type::integer: return {key + "7", 7.0};
    case io::Type::boolean: return {key + "false", 0.0};
    case io::Type::choice: return {key + std::string(s.choices.back()), static_cast<double>(s.choices.size() - 1)};
    default: return {key, 0.0};
  }
}
double field_of(const core::SolverSettings& r, const io::Setting<core::SolverSettings>& s) {
  switch (s.type) {
    case io::Type::real: return r.*s.real;
    case io::Type::integer: return r.*s.integer;
    case io::Type::boolean: return r.*s.boolean ? 1.0 : 0.0;
    case io::Type::choice: return static_cast<double>(s.get_choice(r));
    default: return 0.0;
  }
}

}  // namespace

TEST_CASE("settings: every solver setting is a key, read into its field, its default the core's", "[deck][settings]") {
  const io::RunConfig plain = io::load_deck(lattice, {"time.steps=1"});
  const core::SolverSettings core_defaults{};
  for (const auto& s : io::solver_settings) {
    INFO(s.key);
    const io::KeySpec* spec = io::find_key("solver." + std::string(s.key));
    REQUIRE(spec != nullptr);
    CHECK(spec->type == s.type);
    CHECK(spec->doc == s.doc);
    // the deck's default is the core record's default (one value, said twice only here)
    CHECK(field_of(plain.scene.solver, s) == Approx(field_of(core_defaults, s)).epsilon(1e-15));
    // each alone, set to another value: that field changes and no other
    const Case c = case_for(s);
    const io::RunConfig set = io::load_deck(lattice, {"time.steps=1", c.set});
    CHECK(field_of(set.scene.solver, s) == Approx(c.expect).epsilon(1e-15));
    for (const auto& other : io::solver_settings) {
      if (other.key == s.key) continue;
      CHECK(field_of(set.scene.solver, other) == field_of(plain.scene.solver, other));
    }
  }
}

TEST_CASE("settings: check prints every solver setting as its key and value", "[deck][settings]") {
  const std::string text = io::describe_scene(io::load_deck(lattice, {"time.steps=1", "solver.on_cap=error",
                                                                     "solver.acceleration=nncg", "solver.depth=5"}));
  CHECK(text.find("\nsolver: tol 0.0001666, max_sweeps 1000, check_every 10, relaxation 1, damage_tol 1e-06, "
                  "acceleration nncg, depth 5, predict_checks true, on_cap error\n") != std::string::npos);
}
